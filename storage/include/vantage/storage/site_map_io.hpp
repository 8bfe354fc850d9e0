#pragma once
// Reading site maps: GeoJSON FeatureCollections and OpenStreetMap XML (.osm).
// See site_map.hpp for the model. Throws a BadInput Error naming the file, the
// feature (index and id) and the fault.
//
// GeoJSON: Polygon and MultiPolygon features with a property `kind` (building,
// obstacle, site, keepout, region); optional `height` (metres) and `name`; the id is
// the feature's `id` member or else properties.id. Other geometries (Point,
// LineString, ...) are skipped with a warning. A missing or unknown kind, a ring that
// is not closed, has fewer than three distinct vertices or intersects itself, a hole
// outside its outer ring, a coordinate that is not a finite number and coordinate
// arrays nested wrongly are errors. Orientation is normalised, not checked.
//
// OSM XML: closed ways and multipolygon relations (rings assembled from their outer
// and inner member ways) tagged building=* become buildings, closed barrier=wall or
// fence ways obstacles; height from `height` ("12", "12 m", "12.5m") or else
// `building:levels` x 3 m. Because OSM data is not the user's to fix, a way or
// relation that is incomplete (missing nodes or members, as bounding-box exports
// have) or geometrically invalid is skipped with a warning instead of an error.
//
// CRS: unless SiteMapReadOptions::crs forces it, coordinates are WGS84 lon/lat when
// every |x| <= 180 and |y| <= 90 and the map spans less than one degree on both
// axes, and metres in a local frame otherwise. OSM is always WGS84. Lon/lat is
// projected (MapProjection, site_projection.hpp) to a transverse Mercator frame
// centred on the centre of the map's bounding box, recorded in SiteMap::frame.
//
// Local coordinates (read as metres, or projected from lon/lat) beyond
// kMaxLocalCoordinate of the frame's origin are an error naming the feature: voxel and
// grid indices downstream are ints, and 10,000 km at 5 mm per voxel still fits one.
//
// Overlapping buildings and obstacles (interiors sharing area) are merged into one
// feature, the lowest-indexed one's id and kind (building when either is) and the
// larger height, with a warning naming them.
#include <optional>
#include <string>

#include "vantage/storage/site_map.hpp"

namespace vantage {

/// The largest |x| or |y| of a map vertex in its local frame, metres (UTM northings fit).
inline constexpr double kMaxLocalCoordinate = 1e7;

struct SiteMapReadOptions {
  /// Force the input CRS instead of detecting it from the coordinate values.
  std::optional<MapFrame::Crs> crs = std::nullopt;
  /// When the map has no `site` feature, the site is the bounding box of all
  /// features grown by this margin (metres): the scanner's maximum range.
  double site_margin = 100.0;

  /// BadInput naming the field when a value is out of range (site_margin must be
  /// finite and >= 0).
  void validate() const;
};

SiteMap read_site_map(const std::string& path, const SiteMapReadOptions& options = {});
/// read_site_map() on the file's text already in memory; `path` names it in errors.
SiteMap parse_site_map(const std::string& text, const std::string& path,
                       const SiteMapReadOptions& options = {});

}  // namespace vantage
