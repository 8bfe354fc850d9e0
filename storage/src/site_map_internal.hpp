#pragma once
// Private to the site-map reader: the stages of read_site_map() (site_map_io.cpp).
// Parsers (site_map_geojson.cpp, site_map_osm.cpp) return features in input
// coordinates; the geometry stage (site_map_geometry.cpp, the one translation unit
// with Boost.Geometry) checks, orients and merges them in local metres.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vantage/engine/error.hpp"
#include "vantage/storage/site_map.hpp"
#include "vantage/storage/site_map_io.hpp"

namespace vantage::site_map_detail {

struct ParsedMap {
  /// Rings without the closing vertex and without consecutive duplicates, each
  /// with at least three distinct vertices; coordinates as in the file.
  std::vector<MapFeature> features;
  /// Parallel to features: "polygon 2 of the MultiPolygon: " for a part of a
  /// multi-polygon feature, "" otherwise; prefixes its geometry faults.
  std::vector<std::string> parts;
  std::vector<std::string> warnings;
  /// OSM: coordinates are always lon/lat, and a feature whose geometry is invalid
  /// is skipped with a warning rather than failing the read.
  bool always_wgs84 = false;
  bool lenient_geometry = false;
};

/// The whole file; BadInput naming it when it cannot be read (or is a folder).
std::string read_map_file(const std::string& path);
/// OSM XML (the first non-blank character is '<') rather than GeoJSON.
bool looks_like_xml(const std::string& text);
/// read_site_map() on a text already in memory; `path` names it in errors.
SiteMap read_site_map_text(const std::string& text, const std::string& path,
                           const SiteMapReadOptions& options);

ParsedMap parse_geojson(const std::string& text, const std::string& path);
ParsedMap parse_osm(const std::string& text, const std::string& path);

/// Where a feature is, for errors and warnings.
ErrorLocation feature_location(const std::string& path, const MapFeature& feature);
/// "file, feature 3 (id a): what", the form of a warning.
std::string located(const ErrorLocation& where, const std::string& what);

/// 1-based line and column of a 0-based byte offset in text.
struct TextPosition {
  std::int64_t line = 1, column = 1;
};
TextPosition text_position(std::string_view text, std::size_t offset);

/// A height in metres from "12", "12 m", "12.5m", "12 metres"; nullopt when the text
/// is not a finite non-negative number of metres.
std::optional<double> parse_height(std::string_view text);
/// A plain number ("3", "2.5"); nullopt otherwise.
std::optional<double> parse_number(std::string_view text);

/// Drops consecutive duplicate vertices (also across the wrap); returns the count
/// of distinct vertices left.
std::size_t clean_ring(Ring2& ring);
/// "(x, y)" with enough digits for degrees or metres.
std::string format_point(const Point2& p);

struct PolygonFault {
  std::string what;         ///< e.g. "outer ring intersects itself"
  std::optional<Point2> at; ///< where, in local metres, when known
};
/// Checks a polygon in local metres and orients it (outer counter-clockwise, holes
/// clockwise); the fault when it is not a valid simple polygon with holes inside.
std::optional<PolygonFault> check_and_orient(Polygon2& polygon);

/// Merges buildings and obstacles whose interiors overlap; one warning per group.
void merge_overlaps(std::vector<MapFeature>& features, const std::string& path,
                    std::vector<std::string>& warnings);

}  // namespace vantage::site_map_detail
