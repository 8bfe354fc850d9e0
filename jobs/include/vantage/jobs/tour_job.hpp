#pragma once
// The tour job graphs (issue 4 "Tour", seed section 4.2.3).
//
// plan_tour_job: read the site map and read the views [io, in parallel] -> build the
// roadmap [cpu] -> path-length matrix and TSP [cpu, parallel loops in the engine's
// arena] -> write tour.geojson and the SVG figures [io]. Outputs are written
// atomically (a temporary beside the target, then rename); a failed run leaves none.
//
// solve_tsplib_job: read a TSPLIB EUC_2D file [io] -> solve it [cpu].
#include <optional>
#include <string>

#include "vantage/engine/engine.hpp"
#include "vantage/planning/roadmap.hpp"
#include "vantage/planning/tour.hpp"
#include "vantage/planning/tsp.hpp"
#include "vantage/storage/site_map.hpp"
#include "vantage/storage/site_map_io.hpp"

namespace vantage::jobs {

struct TourRequest {
  std::string map_path;
  std::string views_path;          ///< Point FeatureCollection, the map's input CRS
  SiteMapReadOptions read;
  std::optional<Point2> start;     ///< input CRS; unset: the first view
  planning::RoadmapConfig roadmap;
  planning::TourConfig tour;       ///< tour.tsp.cancel is replaced by the run's token
  std::string geojson_path;        ///< tour.geojson to write; empty: none
  std::string svg_path;            ///< tour figure (seed Fig. 6); empty: none
  std::string roadmap_svg_path;    ///< roadmap figure (Figs. 9-10); empty: none
};

struct TourJobResult {
  SiteMap map;
  std::vector<Point2> views;       ///< local frame, in file order
  Point2 start = Point2::Zero();   ///< local frame
  std::size_t roadmap_vertices = 0, roadmap_edges = 0;
  double roadmap_time_s = 0;
  planning::TourResult tour;
  RunReport report;
};

/// Runs the tour graph; throws the first job's error (BadInput for a bad map, views
/// file, start or an unreachable view, naming it) after the graph has finished.
TourJobResult plan_tour_job(Engine& engine, const TourRequest& request,
                            const RunOptions& options = {});

struct TsplibRequest {
  std::string path;
  planning::TspConfig tsp;  ///< its cancel is replaced by the run's token
};

struct TsplibJobResult {
  planning::TsplibInstance instance;
  planning::TspResult tsp;
  RunReport report;
};

TsplibJobResult solve_tsplib_job(Engine& engine, const TsplibRequest& request,
                                 const RunOptions& options = {});

}  // namespace vantage::jobs
