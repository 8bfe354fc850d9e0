#pragma once
// The path job graph (seed sections 4.2.1-4.2.3): read the site map [io] -> build the
// Voronoi roadmap [cpu] -> shortest path from start to goal [cpu] -> write the path as
// GeoJSON and the SVG figure [io]. Start and goal are in the map's input CRS (lon/lat
// degrees for a WGS84 map), converted with MapProjection::to_local; the GeoJSON is
// written back in the input CRS. Output files are written atomically (a temporary beside
// the target, then rename), so a failed run leaves none behind.
#include <memory>
#include <string>
#include <vector>

#include "vantage/engine/engine.hpp"
#include "vantage/planning/roadmap.hpp"
#include "vantage/storage/site_map.hpp"
#include "vantage/storage/site_map_io.hpp"

namespace vantage::jobs {

struct PathRequest {
  std::string map_path;
  SiteMapReadOptions read;
  planning::RoadmapConfig roadmap;
  Point2 from = Point2::Zero(), to = Point2::Zero();  ///< input CRS
  bool smooth = false;
  std::string geojson_path;  ///< path.geojson to write; empty: none
  std::string svg_path;      ///< SVG figure (map, roadmap, path) to write; empty: none
};

struct PathResult {
  SiteMap map;
  std::shared_ptr<const planning::Roadmap> roadmap;
  planning::Path path;               ///< local frame, metres
  std::vector<Point2> input_points;  ///< the path in the input CRS
  double build_s = 0, query_s = 0;   ///< roadmap build and path query, seconds
  RunReport report;
};

/// Runs the graph on `engine`; throws the first job's error (BadInput for a bad map,
/// config, start or goal, naming it) after the graph has finished.
PathResult plan_path(Engine& engine, const PathRequest& request, const RunOptions& options = {});

/// The path as a GeoJSON FeatureCollection with one LineString feature (input CRS) and
/// properties length_m, min_clearance_m.
std::string path_geojson(const std::vector<Point2>& input_points, const planning::Path& path);
/// The map (features), the roadmap (thin) and the path (bold) in the local frame, as
/// the seed's Figs. 9-10.
std::string path_svg(const SiteMap& map, const planning::Roadmap& roadmap,
                     const planning::Path* path);

}  // namespace vantage::jobs
