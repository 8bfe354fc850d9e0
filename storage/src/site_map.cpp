#include "vantage/storage/site_map.hpp"

#include <cmath>

#include "vantage/engine/error.hpp"

namespace vantage {

const char* to_string(FeatureKind kind) noexcept {
  switch (kind) {
    case FeatureKind::building: return "building";
    case FeatureKind::obstacle: return "obstacle";
    case FeatureKind::site: return "site";
    case FeatureKind::keepout: return "keepout";
    case FeatureKind::region: return "region";
  }
  return "unknown";
}

const char* to_string(MapFrame::Crs crs) noexcept {
  return crs == MapFrame::Crs::wgs84 ? "wgs84" : "local";
}

MapFrame::Crs crs_from_string(const std::string& text) {
  if (text == "local") return MapFrame::Crs::local_metres;
  if (text == "wgs84") return MapFrame::Crs::wgs84;
  throw bad_input("unknown CRS '" + text + "' (expected local or wgs84)");
}

std::vector<const MapFeature*> SiteMap::obstacles() const {
  std::vector<const MapFeature*> out;
  for (const MapFeature& f : features)
    if (f.kind == FeatureKind::building || f.kind == FeatureKind::obstacle) out.push_back(&f);
  return out;
}

std::vector<const MapFeature*> SiteMap::of_kind(FeatureKind kind) const {
  std::vector<const MapFeature*> out;
  for (const MapFeature& f : features)
    if (f.kind == kind) out.push_back(&f);
  return out;
}

namespace {
// Shoelace formula, relative to the first vertex so that large coordinates (UTM
// metres) keep their precision; positive for a counter-clockwise ring.
double signed_area(const Ring2& ring) noexcept {
  double twice = 0;
  for (std::size_t i = 1, n = ring.size(); i + 1 < n; ++i) {
    const Point2 a = ring[i] - ring[0];
    const Point2 b = ring[i + 1] - ring[0];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return twice / 2;
}
}  // namespace

double area(const Polygon2& polygon) noexcept {
  double a = std::abs(signed_area(polygon.outer));
  for (const Ring2& hole : polygon.holes) a -= std::abs(signed_area(hole));
  return a;
}

}  // namespace vantage
