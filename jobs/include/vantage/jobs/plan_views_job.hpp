#pragma once
// The plan-views job graph (DESIGN.md stage 1, seed section 4.1): read the site map
// [io] -> plan the initial views [cpu, parallel loops in the engine's arena] -> write
// views.geojson and the SVG figure [io]. Output files are written atomically (a
// temporary beside the target, then rename), so a failed run leaves none behind.
#include <string>

#include "vantage/engine/engine.hpp"
#include "vantage/planning/view_planner.hpp"
#include "vantage/storage/site_map.hpp"
#include "vantage/storage/site_map_io.hpp"

namespace vantage::jobs {

struct PlanViewsRequest {
  std::string map_path;
  /// How to read the map; its site_margin (for maps without a site) is taken from
  /// the planner's maximum range when left unset.
  SiteMapReadOptions read;
  bool site_margin_from_range = true;
  planning::InitialViewConfig planner;
  /// Views only where a robot can drive on the site's street network (the roadmap's main
  /// component at the robot radius, as the mission does), and boundary only they can see
  /// counted as reachable; false: anywhere in free space (closed courtyards included).
  bool reachable_only = true;
  std::string views_path;  ///< views.geojson to write; empty: none
  std::string svg_path;    ///< SVG figure to write; empty: none
};

struct PlanViewsResult {
  planning::InitialViewResult plan;
  SiteMap map;
  RunReport report;
};

/// Runs the graph on `engine`; throws the first job's error (BadInput for a bad map or
/// config, naming it) after the graph has finished.
PlanViewsResult plan_views(Engine& engine, const PlanViewsRequest& request,
                           const RunOptions& options = {});

}  // namespace vantage::jobs
