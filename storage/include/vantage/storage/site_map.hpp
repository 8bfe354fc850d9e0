#pragma once
// SiteMap: the approximate 2-D map of a site (seed section 3), polygons in metres in a
// local planar frame (x east, y north). Read from GeoJSON or OpenStreetMap XML by
// read_site_map() (site_map_io.hpp). Rings are stored without the repeated closing
// vertex; outer rings counter-clockwise, holes clockwise.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vantage {

using Point2 = Eigen::Vector2d;
using Ring2 = std::vector<Point2>;

struct Polygon2 {
  Ring2 outer;
  std::vector<Ring2> holes;
};

enum class FeatureKind {
  building,  ///< blocks sight and motion; may carry a height
  obstacle,  ///< walls, fences: blocks sight and motion
  site,      ///< the region the robot may operate in
  keepout,   ///< not drivable, but does not block sight
  region,    ///< a named region for topological localization
};
const char* to_string(FeatureKind kind) noexcept;

/// One of the footprints a building or obstacle was dissolved from (dissolve_footprints,
/// or the reader's merge of overlapping ones): what the simulated scene extrudes, each
/// to its own height.
struct FootprintPart {
  Polygon2 polygon;
  std::optional<double> height;  ///< metres
  std::string id;
};

struct MapFeature {
  FeatureKind kind = FeatureKind::building;
  Polygon2 polygon;               ///< a MultiPolygon becomes one feature per polygon
  std::optional<double> height;   ///< metres, for buildings and obstacles
  std::string id;                 ///< the feature's id in the source file, if any
  std::string name;               ///< its name property (regions), if any
  /// 0-based index of the feature in the source file (OSM: among its ways and
  /// relations); what errors and warnings name as "feature N".
  std::int64_t source_index = 0;
  /// True for a feature the reader made rather than read: the automatic site
  /// (id "auto-site", source_index -1) when the map has no `site` feature.
  bool generated = false;
  /// The footprints merged into this one, in file order; empty when it is one footprint.
  /// Their union lies inside `polygon` (equal to it unless gaps were closed).
  std::vector<FootprintPart> parts;
};

/// How the map's local metric frame relates to the input's coordinates.
struct MapFrame {
  enum class Crs { local_metres, wgs84 };
  Crs crs = Crs::local_metres;
  /// For wgs84: the longitude/latitude (degrees) of the local frame's origin; the
  /// projection is PROJ's transverse Mercator centred there (MapProjection,
  /// site_projection.hpp, converts both ways).
  double origin_lon = 0, origin_lat = 0;
};
/// "local" or "wgs84", the spelling of the CLI's --crs flag.
const char* to_string(MapFrame::Crs crs) noexcept;
/// Parses "local" or "wgs84"; BadInput naming the accepted values otherwise.
MapFrame::Crs crs_from_string(const std::string& text);

struct SiteMap {
  std::vector<MapFeature> features;
  MapFrame frame;
  std::vector<std::string> warnings;  ///< e.g. overlapping buildings that were merged
  std::string source_path;

  /// Building and obstacle polygons (they block sight and motion).
  std::vector<const MapFeature*> obstacles() const;
  std::vector<const MapFeature*> of_kind(FeatureKind kind) const;
};

/// Area (m²) of a polygon: its outer ring less its holes.
double area(const Polygon2& polygon) noexcept;
/// Free space: the union of the site features less every building, obstacle and
/// keep-out (outer rings counter-clockwise, holes clockwise, like the map's).
std::vector<Polygon2> free_space(const SiteMap& map);
/// Adds an obstacle found on site (e.g. by a robot whose path it blocked): the polygon
/// is checked and oriented like the reader's, and merged with the buildings and
/// obstacles it overlaps (a warning in map.warnings). BadInput for an invalid polygon or
/// a feature that is not a building or obstacle.
void add_obstacle(SiteMap& map, MapFeature feature);
/// The one geometry that the planner and the simulated scene share (issue 14): buildings
/// and obstacles that overlap, touch or stand closer than `min_gap` metres (the robot's
/// width) are dissolved into one block, a morphological closing of their union by
/// min_gap / 2, so that shared walls and gaps no robot enters are neither free space nor
/// boundary to cover. A block keeps its members as `parts` (with their heights), the
/// first member's id and kind (building when any member is), the largest height. Isolated
/// footprints are left exactly as they are. Returns the number of blocks made from more
/// than one footprint; adds one warning saying how many footprints went into them.
/// BadInput when min_gap is not a finite distance >= 0.
std::size_t dissolve_footprints(SiteMap& map, double min_gap);
/// Total area (m²) of free_space(map).
double free_area(const SiteMap& map);

}  // namespace vantage
