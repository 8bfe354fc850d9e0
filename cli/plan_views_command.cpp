// vantage plan-views: stage 1 of the method (seed section 4.1, DESIGN.md): initial
// scanning positions from the 2-D site map by randomized art-gallery planning with the
// scanner's constraints. Writes views.geojson and an SVG figure; --json prints one
// summary object on stdout, the human summary goes to stderr.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <numbers>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "run_support.hpp"
#include "vantage/jobs/plan_views_job.hpp"
#include "vantage/storage/site_projection.hpp"

namespace vantage::cli {

namespace {

constexpr double kDeg = std::numbers::pi / 180;

struct PlanViewsArgs {
  std::string map, crs, output, svg;
  std::size_t samples = planning::InitialViewConfig{}.samples;
  std::uint64_t seed = planning::InitialViewConfig{}.seed;
  double min_range = planning::ScannerModel{}.min_range;
  double max_range = planning::ScannerModel{}.max_range;
  double max_grazing_deg = 70, fov_deg = 360, heading_deg = 0;
  double overlap = 0, min_gain = planning::InitialViewConfig{}.min_gain;
  double robot_radius = planning::InitialViewConfig{}.robot_radius;
  bool json = false, all_free_space = false;
  std::string cover = "smallest";
};

nlohmann::json smallest_cover_json(const planning::SmallestCoverStats& e) {
  if (e.views_before == 0) return nullptr;  // not run
  return {{"views_before", e.views_before}, {"views", e.views_after}, {"lower_bound", e.lower_bound},
          {"atoms", e.atoms}, {"rows", e.rows}, {"columns", e.columns}, {"swaps", e.swaps}, {"time_s", e.time_s}};
}

// A number in [lo, hi], or (lo, hi] when lo_open; the message names the unit.
CLI::Validator within(double lo, double hi, bool lo_open, const std::string& unit) {
  const std::string range = (lo_open ? "(" : "[") + CLI::detail::to_string(lo) + ", " +
                            CLI::detail::to_string(hi) + "] " + unit;
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(text, v) || !std::isfinite(v))
          return text + " is not a number";
        if (v < lo || v > hi || (lo_open && v == lo)) return text + " is outside " + range;
        return {};
      },
      range);
}

int run_plan_views(const PlanViewsArgs& a, const GlobalOptions& globals) {
  jobs::PlanViewsRequest req;
  req.map_path = a.map;
  if (!a.crs.empty()) req.read.crs = crs_from_string(a.crs);
  planning::InitialViewConfig& c = req.planner;
  c.samples = a.samples;
  c.seed = a.seed;
  c.scanner.min_range = a.min_range;
  c.scanner.max_range = a.max_range;
  c.scanner.max_grazing = a.max_grazing_deg * kDeg;
  c.scanner.fov = a.fov_deg * kDeg;
  c.scanner.heading = a.heading_deg * kDeg;
  c.overlap = a.overlap;
  c.min_gain = a.min_gain;
  c.robot_radius = a.robot_radius;
  c.smallest_cover = a.cover == "smallest";
  req.reachable_only = !a.all_free_space;
  req.views_path = a.output;
  req.svg_path = a.svg;

  jobs::PlanViewsResult res;
  {
    JobRunner runner(globals, "plan-views");
    res = jobs::plan_views(runner.engine(), req, runner.options());
  }
  for (const std::string& w : res.map.warnings) warn(w);
  const planning::InitialViewResult& r = res.plan;
  std::fprintf(stderr, "plan-views: %s\n", r.brief_report().c_str());
  if (!a.output.empty()) std::fprintf(stderr, "plan-views: wrote %s\n", a.output.c_str());
  if (!a.svg.empty()) std::fprintf(stderr, "plan-views: wrote %s\n", a.svg.c_str());
  if (a.json) {
    const MapProjection projection(res.map.frame);
    nlohmann::json positions = nlohmann::json::array();
    for (const planning::PlannedView& v : r.views) {
      const Point2 p = projection.to_input(v.position);
      positions.push_back({p.x(), p.y()});
    }
    const nlohmann::json j{{"views", r.views.size()},
                           {"boundary_length_m", r.boundary_length},
                           {"covered_length_m", r.covered_length},
                           {"unreachable_length_m", r.unreachable_length},
                           {"coverage", r.coverage},
                           {"reachable_coverage", r.reachable_coverage},
                           {"candidates", r.candidates},
                           {"targeted_candidates", r.targeted_candidates},
                           {"smallest_cover", smallest_cover_json(r.smallest)},
                           {"time_s", r.time_s},
                           {"wall_time_s", res.report.wall_time_s},
                           {"seed", a.seed},
                           {"crs", to_string(res.map.frame.crs)},
                           {"positions", positions}};
    std::cout << j.dump() << "\n";
  }
  return 0;
}

}  // namespace

void register_plan_views_command(CLI::App& app, const GlobalOptions& globals) {
  auto a = std::make_shared<PlanViewsArgs>();
  CLI::App* cmd = app.add_subcommand(
      "plan-views",
      "Plan the initial scanning positions from a 2-D site map (randomized art gallery with "
      "range, grazing-angle and field-of-view constraints, greedy set cover, then the fewest views that image the same)");
  cmd->add_option("MAP", a->map, "Site map: .geojson/.json FeatureCollection or .osm XML")
      ->required();
  cmd->add_option("--samples", a->samples,
                  "Candidate positions drawn uniformly in free space (count)")
      ->check(within(1, 1e7, false, "candidates"))
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "Seed of every random choice (integer)")
      ->capture_default_str();
  cmd->add_option("--min-range", a->min_range, "Scanner minimum range (metres)")
      ->check(within(0, 1e6, false, "m"))
      ->capture_default_str();
  cmd->add_option("--max-range", a->max_range,
                  "Scanner maximum range (metres); also the margin of the site made for a map "
                  "without a site feature")
      ->check(within(0, 1e6, true, "m"))
      ->capture_default_str();
  cmd->add_option("--max-grazing", a->max_grazing_deg,
                  "Largest angle between a ray and the wall's normal that still returns a "
                  "sample (degrees)")
      ->check(within(0, 90, true, "degrees"))
      ->capture_default_str();
  cmd->add_option("--fov", a->fov_deg, "Horizontal field of view (degrees)")
      ->check(within(0, 360, true, "degrees"))
      ->capture_default_str();
  cmd->add_option("--heading", a->heading_deg,
                  "Centre of the field of view, counter-clockwise from east / +x (degrees)")
      ->check(within(-360, 360, false, "degrees"))
      ->capture_default_str();
  cmd->add_option("--overlap", a->overlap,
                  "Boundary already covered that every later view must also see, for ICP "
                  "registration (metres; 0 = off)")
      ->check(within(0, 1e6, false, "m"))
      ->capture_default_str();
  cmd->add_option("--min-gain", a->min_gain,
                  "Stop adding views when none adds more new boundary than this (metres)")
      ->check(within(0, 1e6, false, "m"))
      ->capture_default_str();
  cmd->add_option("--cover", a->cover,
                  "smallest: after the greedy cover, the fewest views found that image the same "
                  "boundary (a local search); greedy: the greedy cover and its improvement only")
      ->check(CLI::IsMember({"smallest", "greedy"}))
      ->capture_default_str();
  cmd->add_option("--robot-radius", a->robot_radius,
                  "Robot radius: free space is shrunk by it (metres)")
      ->check(within(0, 1e3, false, "m"))
      ->capture_default_str();
  cmd->add_option("--crs", a->crs,
                  "Coordinates of the map: local (metres) or wgs84 (lon/lat degrees); "
                  "default: detected from the values")
      ->check(CLI::IsMember({"local", "wgs84"}));
  cmd->add_option("-o,--output", a->output,
                  "Write the views as GeoJSON Points in selection order, in the map's CRS "
                  "(file; default: none)");
  cmd->add_option(
      "--svg", a->svg,
      "Write a figure of the map, views and covered boundary (SVG file; default: none)");
  cmd->add_flag("--all-free-space", a->all_free_space,
                "Place views anywhere in free space, closed courtyards included (default: only where the robot "
                "can drive on the site's street network, the roadmap's main component)");
  cmd->add_flag("--json", a->json, "Print one JSON summary object on stdout");
  add_command(cmd, [a, &globals] { return run_plan_views(*a, globals); });
}

}  // namespace vantage::cli
