// read_site_map(): read the file, parse it (GeoJSON or OSM XML), decide the CRS,
// project to local metres, check and orient every polygon, merge overlaps, and add
// the automatic site when the map has none.
#include "vantage/storage/site_map_io.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "site_map_internal.hpp"
#include "vantage/storage/site_projection.hpp"

namespace vantage {

namespace site_map_detail {

ErrorLocation feature_location(const std::string& path, const MapFeature& feature) {
  return {.file = path, .feature = feature.source_index, .feature_id = feature.id};
}

std::string located(const ErrorLocation& where, const std::string& what) {
  const std::string prefix = where.to_string();
  return prefix.empty() ? what : prefix + ": " + what;
}

TextPosition text_position(std::string_view text, std::size_t offset) {
  offset = std::min(offset, text.size());
  TextPosition pos;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < offset; ++i)
    if (text[i] == '\n') {
      ++pos.line;
      line_start = i + 1;
    }
  pos.column = static_cast<std::int64_t>(offset - line_start) + 1;
  return pos;
}

namespace {
std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}
}  // namespace

std::optional<double> parse_number(std::string_view text) {
  text = trim(text);
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v))
    return std::nullopt;
  return v;
}

std::optional<double> parse_height(std::string_view text) {
  text = trim(text);
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || !std::isfinite(v) || v < 0) return std::nullopt;
  const std::string_view unit = trim(text.substr(static_cast<std::size_t>(end - text.data())));
  if (unit.empty() || unit == "m" || unit == "metres" || unit == "meters") return v;
  return std::nullopt;
}

std::size_t clean_ring(Ring2& ring) {
  ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
  while (ring.size() > 1 && ring.front() == ring.back()) ring.pop_back();
  std::vector<std::pair<double, double>> sorted;
  for (const Point2& p : ring) sorted.emplace_back(p.x(), p.y());
  std::sort(sorted.begin(), sorted.end());
  return static_cast<std::size_t>(std::unique(sorted.begin(), sorted.end()) - sorted.begin());
}

std::string format_point(const Point2& p) {
  char text[64];
  std::snprintf(text, sizeof text, "(%.10g, %.10g)", p.x(), p.y());
  return text;
}

}  // namespace site_map_detail

using namespace site_map_detail;

void SiteMapReadOptions::validate() const {
  if (!std::isfinite(site_margin) || site_margin < 0)
    throw bad_input("SiteMapReadOptions::site_margin must be a finite number of metres >= 0, "
                    "got " + std::to_string(site_margin));
}

std::string site_map_detail::read_map_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw bad_input("cannot read site map: it is a directory", {.file = path});
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw bad_input(std::string("cannot open site map: ") + std::strerror(errno), {.file = path});
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw bad_input("cannot read site map: read error", {.file = path});
  return text.str();
}

bool site_map_detail::looks_like_xml(const std::string& text) {
  std::size_t i = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;  // UTF-8 BOM
  while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  return i < text.size() && text[i] == '<';
}

namespace {

struct Bounds {
  Point2 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  Point2 hi = -lo;
  void add(const Point2& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
};

template <typename F>
void for_each_vertex(std::vector<MapFeature>& features, F&& f) {
  for (MapFeature& feature : features) {
    for (Point2& p : feature.polygon.outer) f(feature, p);
    for (Ring2& hole : feature.polygon.holes)
      for (Point2& p : hole) f(feature, p);
  }
}

// The detection rule of site_map_io.hpp: lon/lat when every value is in range and
// the map spans less than a degree; a local map that small would be under a metre.
MapFrame::Crs detect_crs(const Bounds& b) {
  const bool in_range = b.lo.x() >= -180 && b.hi.x() <= 180 && b.lo.y() >= -90 && b.hi.y() <= 90;
  const Point2 span = b.hi - b.lo;
  return in_range && span.x() < 1 && span.y() < 1 ? MapFrame::Crs::wgs84
                                                   : MapFrame::Crs::local_metres;
}

// Before the projection is built: its origin is the centre of these values, and PROJ
// refuses a latitude beyond 90 degrees (a Runtime error, found by fuzzing).
void check_wgs84(std::vector<MapFeature>& features, const std::string& path) {
  for_each_vertex(features, [&](const MapFeature& feature, Point2& p) {
    if (std::abs(p.x()) > 180 || std::abs(p.y()) > 90)
      throw bad_input("coordinate " + format_point(p) +
                          " is not a WGS84 longitude/latitude in degrees (the map is read as "
                          "wgs84; use --crs local for metres)",
                      feature_location(path, feature));
  });
}

void project_to_local(std::vector<MapFeature>& features, const MapProjection& projection,
                      const std::string& path) {
  for_each_vertex(features, [&](const MapFeature& feature, Point2& p) {
    const Point2 local = projection.to_local(p);
    if (!std::isfinite(local.x()) || !std::isfinite(local.y()))
      throw bad_input("coordinate " + format_point(p) +
                          " is too far from the map's centre to project to a local frame",
                      feature_location(path, feature));
    p = local;
  });
}

// Local coordinates so large that voxel and grid indices would overflow int.
void check_local_bound(std::vector<MapFeature>& features, const MapProjection& projection,
                       const std::string& path) {
  for_each_vertex(features, [&](const MapFeature& feature, Point2& p) {
    if (std::abs(p.x()) > kMaxLocalCoordinate || std::abs(p.y()) > kMaxLocalCoordinate)
      throw bad_input("coordinate " + format_point(projection.to_input(p)) +
                          " lies more than 10,000 km (1e7 m) from the local frame's origin, the "
                          "bound of map coordinates",
                      feature_location(path, feature));
  });
}

// Checks and orients every polygon: a fault is an error, or for lenient input (OSM)
// a warning that drops the feature.
void check_features(ParsedMap& parsed, const MapProjection& projection, const std::string& path) {
  std::vector<MapFeature> kept;
  kept.reserve(parsed.features.size());
  for (std::size_t i = 0; i < parsed.features.size(); ++i) {
    MapFeature& feature = parsed.features[i];
    const std::optional<PolygonFault> fault = check_and_orient(feature.polygon);
    if (!fault) {
      kept.push_back(std::move(feature));
      continue;
    }
    std::string what = parsed.parts[i] + fault->what;
    if (fault->at) what += " near " + format_point(projection.to_input(*fault->at));
    if (!parsed.lenient_geometry) throw bad_input(what, feature_location(path, feature));
    parsed.warnings.push_back(located(feature_location(path, feature), what + "; skipped"));
  }
  parsed.features = std::move(kept);
}

MapFeature auto_site(const std::vector<MapFeature>& features, double margin) {
  Bounds b;
  for (const MapFeature& f : features)
    for (const Point2& p : f.polygon.outer) b.add(p);
  const Point2 lo = b.lo.array() - margin, hi = b.hi.array() + margin;
  MapFeature site;
  site.kind = FeatureKind::site;
  site.id = "auto-site";
  site.source_index = -1;
  site.generated = true;
  site.polygon.outer = {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}};
  return site;
}

}  // namespace

SiteMap read_site_map(const std::string& path, const SiteMapReadOptions& options) {
  options.validate();
  return read_site_map_text(read_map_file(path), path, options);
}

SiteMap parse_site_map(const std::string& text, const std::string& path,
                       const SiteMapReadOptions& options) {
  return read_site_map_text(text, path, options);
}

namespace site_map_detail {

SiteMap read_site_map_text(const std::string& text, const std::string& path,
                           const SiteMapReadOptions& options) {
  options.validate();
  ParsedMap parsed = looks_like_xml(text) ? parse_osm(text, path) : parse_geojson(text, path);
  if (parsed.features.empty())
    throw bad_input("the map has no Polygon or MultiPolygon features (in OSM XML: no closed "
                    "building or barrier ways, no building multipolygons)",
                    {.file = path});

  Bounds input_bounds;
  for_each_vertex(parsed.features, [&](const MapFeature&, Point2& p) { input_bounds.add(p); });
  MapFrame frame;
  if (parsed.always_wgs84) {
    if (options.crs == MapFrame::Crs::local_metres)
      throw bad_input("OSM XML is always WGS84 longitude/latitude; --crs local does not apply",
                      {.file = path});
    frame.crs = MapFrame::Crs::wgs84;
  } else {
    frame.crs = options.crs ? *options.crs : detect_crs(input_bounds);
  }
  if (frame.crs == MapFrame::Crs::wgs84) {
    check_wgs84(parsed.features, path);
    const Point2 span = input_bounds.hi - input_bounds.lo;
    if (span.maxCoeff() > 1)
      parsed.warnings.push_back(located(
          {.file = path}, "the map spans " + format_point(span) +
                              " degrees; its local frame is accurate only near the centre"));
    const Point2 centre = (input_bounds.lo + input_bounds.hi) / 2;
    frame.origin_lon = centre.x();
    frame.origin_lat = centre.y();
  }
  const MapProjection projection(frame);
  if (!projection.is_identity()) project_to_local(parsed.features, projection, path);
  check_local_bound(parsed.features, projection, path);

  check_features(parsed, projection, path);
  if (parsed.features.empty())
    throw bad_input("the map has no valid polygon features", {.file = path});
  merge_overlaps(parsed.features, path, parsed.warnings);

  SiteMap map;
  map.features = std::move(parsed.features);
  map.frame = frame;
  map.warnings = std::move(parsed.warnings);
  map.source_path = path;
  if (map.of_kind(FeatureKind::site).empty())
    map.features.push_back(auto_site(map.features, options.site_margin));
  return map;
}

}  // namespace site_map_detail

}  // namespace vantage
