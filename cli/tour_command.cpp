// vantage tour: order the planned views into a tour of drivable paths (seed section
// 4.2.3, issue 4 "Tour"), or, with --tsplib, solve a TSPLIB EUC_2D instance so the
// heuristic can be checked against published optima. --json prints one summary object
// on stdout; the human summary goes to stderr.
#include <algorithm>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "run_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/tour_job.hpp"
#include "vantage/storage/site_projection.hpp"
#include "vantage/storage/pose.hpp"

namespace vantage::cli {

namespace {

struct TourArgs {
  std::string map, views, start, output, svg, roadmap_svg, tsplib;
  bool closed = false, json = false, smooth = false;
  double robot_radius = planning::RoadmapConfig{}.robot_radius;
  double time_limit = 0;
  std::size_t iterations = planning::TspConfig{}.kicks;
  int restarts = planning::TspConfig{}.restarts;
  std::uint64_t seed = planning::TspConfig{}.seed;
};

Point2 parse_xy(const std::string& text) {
  const auto v = parse_numbers(text, "--start", 2, 2, "X,Y (two numbers in the map's coordinates)");
  return {v[0], v[1]};
}

planning::TspConfig tsp_config(const TourArgs& a, bool closed) {
  planning::TspConfig c;
  c.closed = closed;
  c.seed = a.seed;
  c.kicks = a.iterations;
  c.restarts = a.restarts;
  c.time_limit_s = a.time_limit;
  return c;
}

int run_tsplib(const TourArgs& a, const GlobalOptions& globals) {
  jobs::TsplibRequest req;
  req.path = a.tsplib;
  req.tsp = tsp_config(a, true);
  jobs::TsplibJobResult res;
  {
    JobRunner runner(globals, "tour");
    res = jobs::solve_tsplib_job(runner.engine(), req, runner.options());
  }
  std::fprintf(stderr, "tour: %s (%zu nodes): %s\n", res.instance.name.c_str(),
               res.instance.x.size(), res.tsp.brief_report().c_str());
  if (a.json) {
    const nlohmann::json j{{"name", res.instance.name},
                           {"nodes", res.instance.x.size()},
                           {"length", std::llround(res.tsp.length)},
                           {"nearest_neighbour_length", std::llround(res.tsp.construction_length)},
                           {"kicks", res.tsp.kicks},
                           {"exact", res.tsp.exact},
                           {"time_limited", res.tsp.time_limited},
                           {"time_s", res.tsp.time_s},
                           {"seed", a.seed},
                           {"order", res.tsp.order}};
    std::cout << j.dump() << "\n";
  }
  return 0;
}

int run_tour(const TourArgs& a, const GlobalOptions& globals) {
  if (!a.tsplib.empty()) {
    if (!a.map.empty()) throw bad_input("give either MAP VIEWS.geojson or --tsplib FILE, not both");
    return run_tsplib(a, globals);
  }
  if (a.map.empty() || a.views.empty())
    throw bad_input("vantage tour needs MAP and VIEWS.geojson (or --tsplib FILE)");
  jobs::TourRequest req;
  req.map_path = a.map;
  req.views_path = a.views;
  if (!a.start.empty()) req.start = parse_xy(a.start);
  req.roadmap.robot_radius = a.robot_radius;
  req.tour.closed = a.closed;
  req.tour.smooth = a.smooth;
  req.tour.tsp = tsp_config(a, a.closed);
  req.geojson_path = a.output;
  req.svg_path = a.svg;
  req.roadmap_svg_path = a.roadmap_svg;
  jobs::TourJobResult res;
  {
    JobRunner runner(globals, "tour");
    res = jobs::plan_tour_job(runner.engine(), req, runner.options());
  }
  for (const std::string& w : res.map.warnings) warn(w);
  const planning::TourResult& t = res.tour;
  const std::size_t shown = std::min<std::size_t>(t.skipped.size(), 5);
  for (std::size_t k = 0; k < shown; ++k) warn("skipped " + t.skipped[k].second);
  if (t.skipped.size() > shown)
    warn("skipped " + std::to_string(t.skipped.size() - shown) +
         " more views the start cannot reach (listed in --json as skipped_views)");
  std::fprintf(stderr, "tour: roadmap %zu vertices, %zu edges in %.3f s; %s\n",
               res.roadmap_vertices, res.roadmap_edges, res.roadmap_time_s, t.brief_report().c_str());
  for (const std::string& f : {a.output, a.svg, a.roadmap_svg})
    if (!f.empty()) std::fprintf(stderr, "tour: wrote %s\n", f.c_str());
  if (a.json) {
    const MapProjection projection(res.map.frame);
    const Point2 s = projection.to_input(res.start);
    nlohmann::json skipped = nlohmann::json::array();
    for (const auto& [view, why] : t.skipped) skipped.push_back(view);
    const nlohmann::json j{{"views", t.order.size()},
                           {"order", t.order},
                           {"skipped_views", skipped},
                           {"length_m", t.length_m},
                           {"nearest_neighbour_length_m", t.nearest_neighbour_length_m},
                           {"min_clearance_m", t.path.min_clearance_m},
                           {"closed", a.closed},
                           {"start", {s.x(), s.y()}},
                           {"path_points", t.path.points.size()},
                           {"kicks", t.tsp.kicks},
                           {"exact", t.tsp.exact},
                           {"time_limited", t.tsp.time_limited},
                           {"roadmap_time_s", res.roadmap_time_s},
                           {"matrix_time_s", t.matrix_time_s},
                           {"solve_time_s", t.solve_time_s},
                           {"time_s", t.time_s + res.roadmap_time_s},
                           {"wall_time_s", res.report.wall_time_s},
                           {"seed", a.seed}};
    std::cout << j.dump() << "\n";
  }
  return 0;
}

}  // namespace

void register_tour_command(CLI::App& app, const GlobalOptions& globals) {
  auto a = std::make_shared<TourArgs>();
  CLI::App* cmd = app.add_subcommand(
      "tour",
      "Order the planned views into a tour along the Voronoi roadmap (TSP: nearest "
      "neighbour, 2-opt/Or-opt, double-bridge iterated local search), or solve a TSPLIB file");
  cmd->add_option("MAP", a->map, "Site map: .geojson/.json FeatureCollection or .osm XML");
  cmd->add_option("VIEWS", a->views,
                  "Views: the Point FeatureCollection `vantage plan-views` writes, in the map's CRS");
  cmd->add_option("--tsplib", a->tsplib,
                  "Solve this TSPLIB EUC_2D file (closed tour, TSPLIB's integer distances) "
                  "instead of a tour of views (file; default: none)");
  cmd->add_option("--start", a->start,
                  "Robot start X,Y in the map's coordinates (metres or lon,lat degrees; "
                  "default: the first view)");
  cmd->add_flag("--closed", a->closed,
                "Return to the start at the end (default: open tour, ends at the last view; "
                "--tsplib tours are always closed)");
  cmd->add_flag("--smooth", a->smooth,
                "Shorten the roadmap paths by shortcuts that keep the clearance (default: off)");
  cmd->add_option("--robot-radius", a->robot_radius,
                  "Robot radius: paths keep at least this clearance (metres)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--time-limit", a->time_limit,
                  "Upper bound on the TSP search (seconds; default 0 = none). The search is "
                  "deterministic unless this cuts its --iterations short")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--iterations", a->iterations,
                  "Double-bridge kicks per restart (count; default 0 = automatic, max(1000, 20 per node))")
      ->capture_default_str();
  cmd->add_option("--restarts", a->restarts,
                  "Independent seeded searches run in parallel; the best wins (count)")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "Seed of every random choice (integer)")->capture_default_str();
  cmd->add_option("-o,--output", a->output,
                  "Write the tour as GeoJSON: Points in tour order with an `order` property and a "
                  "LineString of the full path, in the map's CRS (file; default: none)");
  cmd->add_option("--svg", a->svg,
                  "Write a figure of the numbered tour and its paths (SVG file; default: none)");
  cmd->add_option("--roadmap-svg", a->roadmap_svg,
                  "Write a figure of the roadmap coloured by clearance (SVG file; default: none)");
  cmd->add_flag("--json", a->json, "Print one JSON summary object on stdout");
  add_command(cmd, [a, &globals] { return run_tour(*a, globals); });
}

}  // namespace vantage::cli
