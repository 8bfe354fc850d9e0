// vantage path: the shortest safe path between two points of a site map along its
// generalized Voronoi roadmap (seed sections 4.2.1-4.2.3).
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "run_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/path_job.hpp"
#include "vantage/storage/pose.hpp"

namespace vantage::cli {

namespace {

struct PathArgs {
  std::string map, crs, from, to, output, svg;
  std::string method = "segments";
  double robot_radius = planning::RoadmapConfig{}.robot_radius;
  double spacing = planning::RoadmapConfig{}.spacing;
  double arc_step = planning::RoadmapConfig{}.arc_step;
  double site_margin = SiteMapReadOptions{}.site_margin;
  bool smooth = false, json = false;
};

// "X,Y" -> point; BadInput naming the flag otherwise.
Point2 parse_point(const std::string& text, const char* flag) {
  const auto v = parse_numbers(text, flag, 2, 2, "X,Y (two numbers)");
  return Point2(v[0], v[1]);
}

int run_path(const PathArgs& a, const GlobalOptions& globals) {
  jobs::PathRequest req;
  req.map_path = a.map;
  if (!a.crs.empty()) req.read.crs = crs_from_string(a.crs);
  req.read.site_margin = a.site_margin;
  req.roadmap.robot_radius = a.robot_radius;
  req.roadmap.method = planning::roadmap_method_from_string(a.method);
  req.roadmap.spacing = a.spacing;
  req.roadmap.arc_step = a.arc_step;
  req.from = parse_point(a.from, "--from");
  req.to = parse_point(a.to, "--to");
  req.smooth = a.smooth;
  req.geojson_path = a.output;
  req.svg_path = a.svg;

  jobs::PathResult res;
  {
    JobRunner runner(globals, "path");
    res = jobs::plan_path(runner.engine(), req, runner.options());
  }
  for (const std::string& w : res.map.warnings) warn(w);
  const planning::Path& p = res.path;
  std::fprintf(stderr,
               "path: %.2f m, min clearance %.2f m, %zu points; roadmap %zu vertices, %zu edges "
               "(%s) in %.3f s, query %.6f s\n",
               p.length_m, p.min_clearance_m, p.points.size(), res.roadmap->vertices().size(),
               res.roadmap->edges().size(), a.method.c_str(), res.build_s, res.query_s);
  if (!a.output.empty()) std::fprintf(stderr, "path: wrote %s\n", a.output.c_str());
  if (!a.svg.empty()) std::fprintf(stderr, "path: wrote %s\n", a.svg.c_str());
  if (a.json) {
    nlohmann::json points = nlohmann::json::array();
    for (const Point2& q : res.input_points) points.push_back({q.x(), q.y()});
    const nlohmann::json j{{"length_m", p.length_m},
                           {"min_clearance_m", p.min_clearance_m},
                           {"vertices", p.points.size()},
                           {"time_s", res.build_s + res.query_s},
                           {"build_s", res.build_s},
                           {"query_s", res.query_s},
                           {"wall_time_s", res.report.wall_time_s},
                           {"method", a.method},
                           {"smooth", a.smooth},
                           {"roadmap_vertices", res.roadmap->vertices().size()},
                           {"roadmap_edges", res.roadmap->edges().size()},
                           {"crs", to_string(res.map.frame.crs)},
                           {"points", points}};
    std::cout << j.dump() << "\n";
  }
  return 0;
}

}  // namespace

void register_path_command(CLI::App& app, const GlobalOptions& globals) {
  auto a = std::make_shared<PathArgs>();
  CLI::App* cmd = app.add_subcommand(
      "path",
      "Shortest safe path between two points along the site's generalized Voronoi roadmap");
  cmd->add_option("MAP", a->map, "Site map: .geojson/.json FeatureCollection or .osm XML")
      ->required();
  cmd->add_option("--from", a->from,
                  "Start X,Y in the map's input CRS (metres, or lon,lat degrees for a WGS84 map)")
      ->required();
  cmd->add_option("--to", a->to,
                  "Goal X,Y in the map's input CRS (metres, or lon,lat degrees for a WGS84 map)")
      ->required();
  cmd->add_option("--robot-radius", a->robot_radius,
                  "Robot radius: clearance every roadmap edge and the path keep (metres)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--method", a->method,
                  "Roadmap construction: segments (exact segment Voronoi) or points (the seed's "
                  "sampled boundary)")
      ->check(CLI::IsMember({"segments", "points"}))
      ->capture_default_str();
  cmd->add_option("--spacing", a->spacing,
                  "Boundary sampling distance of the points method (metres)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--arc-step", a->arc_step,
                  "Longest piece of a discretised parabolic arc, segments method (metres)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--smooth", a->smooth,
                "Shorten the path by straight shortcuts that keep the clearance (default: off)");
  cmd->add_option("-o,--output", a->output,
                  "Write the path as a GeoJSON LineString in the input CRS (file; default: none)");
  cmd->add_option("--svg", a->svg,
                  "Write an SVG figure of the map, the roadmap and the path (file; default: none)");
  cmd->add_option("--crs", a->crs,
                  "Coordinates of the map: local (metres) or wgs84 (lon/lat degrees); "
                  "default: detected from the values")
      ->check(CLI::IsMember({"local", "wgs84"}));
  cmd->add_option("--site-margin", a->site_margin,
                  "When the map has no site feature, grow the features' bounding box by this "
                  "much to make one (metres)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--json", a->json,
                "Print one JSON summary object on stdout (length_m, min_clearance_m, vertices, "
                "time_s, ...)");
  add_command(cmd, [a, &globals] { return run_path(*a, globals); });
}

}  // namespace vantage::cli
