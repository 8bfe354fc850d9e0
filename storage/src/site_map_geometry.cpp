// The site map's polygon geometry on Boost.Geometry: validity with a reason and a
// location, orientation, merging of overlapping obstacles, free space. With
// site_map_dissolve.cpp the only storage translation units that include Boost.Geometry
// (site_map_bg.hpp; it compiles slowly).
#include <algorithm>
#include <cmath>
#include <numeric>

#include "site_map_bg.hpp"
#include "site_map_internal.hpp"

namespace vantage {

namespace {

using namespace site_map_detail;

double cross(const Point2& a, const Point2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Where segments pq and rs meet, if they do (an endpoint when they overlap).
std::optional<Point2> segment_meet(const Point2& p, const Point2& q, const Point2& r,
                                   const Point2& s) {
  const Point2 d1 = q - p, d2 = s - r;
  const double denom = cross(d1, d2);
  if (denom != 0) {
    const double t = cross(r - p, d2) / denom, u = cross(r - p, d1) / denom;
    if (t >= 0 && t <= 1 && u >= 0 && u <= 1) return Point2(p + t * d1);
    return std::nullopt;
  }
  if (cross(r - p, d1) != 0) return std::nullopt;  // parallel, not collinear
  auto on = [](const Point2& a, const Point2& b, const Point2& x) {
    return (x - a).dot(x - b) <= 0;
  };
  for (const Point2* x : {&r, &s})
    if (on(p, q, *x)) return *x;
  if (on(r, s, p)) return p;
  return std::nullopt;
}

// The first place where ring a meets ring b (a itself when same, skipping the
// shared vertices of neighbouring edges). Brute force: only run on invalid input.
std::optional<Point2> find_meet(const Ring2& a, const Ring2& b, bool same) {
  const std::size_t n = a.size(), m = b.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = same ? i + 1 : 0; j < m; ++j) {
      if (same && (j == i + 1 || (i == 0 && j == n - 1))) continue;
      if (auto at = segment_meet(a[i], a[(i + 1) % n], b[j], b[(j + 1) % m])) return at;
    }
  return std::nullopt;
}

bool collinear(const Ring2& r) {
  Point2 far = r[0];
  for (const Point2& p : r)
    if ((p - r[0]).squaredNorm() > (far - r[0]).squaredNorm()) far = p;
  const Point2 d = far - r[0];
  for (const Point2& p : r)
    if (std::abs(cross(d, p - r[0])) > 1e-12 * d.squaredNorm()) return false;
  return true;
}

std::optional<Point2> find_spike(const Ring2& r) {
  for (std::size_t i = 0, n = r.size(); i < n; ++i) {
    const Point2 in = r[i] - r[(i + n - 1) % n], out = r[(i + 1) % n] - r[i];
    if (cross(in, out) == 0 && in.dot(out) < 0) return r[i];
  }
  return std::nullopt;
}

std::optional<site_map_detail::PolygonFault> ring_fault(const Ring2& ring,
                                                        const std::string& name) {
  BPolygon alone;
  alone.outer() = to_bg(ring);
  bg::correct(alone);
  bg::validity_failure_type failure = bg::no_failure;
  if (bg::is_valid(alone, failure)) return std::nullopt;
  if (collinear(ring))
    return site_map_detail::PolygonFault{name + " has zero area (its vertices are collinear)", {}};
  // A bow-tie has zero signed area, so correct() cannot orient it and is_valid()
  // blames the orientation: look for the crossing first.
  if (failure == bg::failure_self_intersections || failure == bg::failure_wrong_orientation) {
    if (auto at = find_meet(ring, ring, true))
      return site_map_detail::PolygonFault{name + " intersects itself (self-intersection)", at};
  }
  switch (failure) {
    case bg::failure_few_points:
      return site_map_detail::PolygonFault{name + " has fewer than 3 distinct vertices", {}};
    case bg::failure_spikes:
      return site_map_detail::PolygonFault{
          name + " has a spike (an edge doubles back along the one before it)", find_spike(ring)};
    case bg::failure_self_intersections:
      return site_map_detail::PolygonFault{name + " intersects itself (self-intersection)", {}};
    default: {
      std::string reason;
      bg::is_valid(alone, reason);
      return site_map_detail::PolygonFault{name + " is not a valid ring: " + reason, {}};
    }
  }
}

std::string hole_name(std::size_t i) { return "hole " + std::to_string(i + 1); }

}  // namespace

namespace site_map_detail {

std::optional<PolygonFault> check_and_orient(Polygon2& polygon) {
  if (auto fault = ring_fault(polygon.outer, "outer ring")) return fault;
  for (std::size_t i = 0; i < polygon.holes.size(); ++i)
    if (auto fault = ring_fault(polygon.holes[i], hole_name(i))) return fault;

  BPolygon outer;
  outer.outer() = to_bg(polygon.outer);
  bg::correct(outer);
  for (std::size_t i = 0; i < polygon.holes.size(); ++i) {
    BPolygon hole;
    hole.outer() = to_bg(polygon.holes[i]);
    bg::correct(hole);
    if (bg::covered_by(hole, outer)) continue;
    if (bg::disjoint(hole, outer))
      return PolygonFault{hole_name(i) + " lies outside the outer ring", polygon.holes[i][0]};
    return PolygonFault{hole_name(i) + " crosses the outer ring",
                        find_meet(polygon.holes[i], polygon.outer, false)};
  }

  const BPolygon full = to_bg(polygon);
  bg::validity_failure_type failure = bg::no_failure;
  if (bg::is_valid(full, failure)) {
    polygon = from_bg(full);
    return std::nullopt;
  }
  // Faults between holes, or between a hole and the outer ring.
  auto meet_between_rings = [&]() -> std::optional<Point2> {
    for (std::size_t i = 0; i < polygon.holes.size(); ++i) {
      if (auto at = find_meet(polygon.holes[i], polygon.outer, false)) return at;
      for (std::size_t j = i + 1; j < polygon.holes.size(); ++j)
        if (auto at = find_meet(polygon.holes[i], polygon.holes[j], false)) return at;
    }
    return std::nullopt;
  };
  switch (failure) {
    case bg::failure_nested_interior_rings:
      return PolygonFault{"a hole lies inside another hole", {}};
    case bg::failure_self_intersections:
      return PolygonFault{"its rings intersect each other", meet_between_rings()};
    case bg::failure_disconnected_interior:
      return PolygonFault{"its holes cut the interior into disconnected pieces",
                          meet_between_rings()};
    default: {
      std::string reason;
      bg::is_valid(full, reason);
      return PolygonFault{"is not a valid polygon: " + reason, {}};
    }
  }
}

void merge_overlaps(std::vector<MapFeature>& features, const std::string& path,
                    std::vector<std::string>& warnings) {
  std::vector<BPolygon> shapes;
  // Pairs whose interiors share area (not just touching walls).
  const std::vector<std::vector<std::size_t>> groups =
      group_blockers(features, shapes, 0.0, [](const BPolygon& a, const BPolygon& b) {
        BMulti common;
        bg::intersection(a, b, common);
        return bg::area(common) > 1e-4;
      });
  std::vector<MapFeature> out;
  for (std::size_t i = 0; i < features.size(); ++i) {
    const std::vector<std::size_t>& group = groups[i];
    const bool blocker = !shapes[i].outer().empty();
    if (blocker && group.empty()) continue;  // merged into its group's first feature
    if (!blocker || group.size() == 1) {
      out.push_back(std::move(features[i]));
      continue;
    }
    MapFeature merged = features[i];
    merged.parts = parts_of(features[i]);
    BMulti shape{shapes[i]};
    std::string others;
    for (std::size_t k = 1; k < group.size(); ++k) {
      const MapFeature& f = features[group[k]];
      for (FootprintPart& part : parts_of(f)) merged.parts.push_back(std::move(part));
      if (f.kind == FeatureKind::building) merged.kind = FeatureKind::building;
      if (f.height && (!merged.height || *f.height > *merged.height)) merged.height = f.height;
      BMulti next;
      bg::union_(shape, shapes[group[k]], next);
      shape = std::move(next);
      if (f.source_index == merged.source_index) continue;  // a MultiPolygon's own parts
      if (!others.empty()) others += ", ";
      others += "feature " + std::to_string(f.source_index);
      if (!f.id.empty()) others += " (id " + f.id + ")";
    }
    char height[48] = "";
    if (merged.height) std::snprintf(height, sizeof height, " (height %.3g m)", *merged.height);
    warnings.push_back(located(feature_location(path, merged),
                               (others.empty() ? "its polygons overlap" : "overlaps " + others) +
                                   "; merged into one " + to_string(merged.kind) + height));
    for (const BPolygon& piece : shape) {
      MapFeature part = merged;
      part.polygon = from_bg(piece);
      if (shape.size() > 1)  // each piece keeps the footprints it is made of
        std::erase_if(part.parts, [&](const FootprintPart& p) { return !bg::intersects(to_bg(p.polygon), piece); });
      out.push_back(std::move(part));
    }
  }
  features = std::move(out);
}

}  // namespace site_map_detail


std::vector<Polygon2> free_space(const SiteMap& map) {
  std::vector<BMulti> sites, blocked;
  for (const MapFeature& f : map.features) {
    if (f.kind == FeatureKind::site) sites.push_back(BMulti{to_bg(f.polygon)});
    if (f.kind == FeatureKind::building || f.kind == FeatureKind::obstacle ||
        f.kind == FeatureKind::keepout)
      blocked.push_back(BMulti{to_bg(f.polygon)});
  }
  BMulti free;
  bg::difference(union_all(std::move(sites)), union_all(std::move(blocked)), free);
  std::vector<Polygon2> out;
  for (const BPolygon& p : free) out.push_back(from_bg(p));
  return out;
}

void add_obstacle(SiteMap& map, MapFeature feature) {
  if (feature.kind != FeatureKind::building && feature.kind != FeatureKind::obstacle) {
    throw bad_input("add_obstacle: feature '" + feature.id + "' is a " + to_string(feature.kind) +
                    ", not a building or obstacle");
  }
  if (auto fault = site_map_detail::check_and_orient(feature.polygon)) {
    throw bad_input("add_obstacle: feature '" + feature.id + "' " + fault->what);
  }
  feature.source_index = static_cast<std::int64_t>(map.features.size());
  map.features.push_back(std::move(feature));
  site_map_detail::merge_overlaps(map.features, map.source_path, map.warnings);
}

double free_area(const SiteMap& map) {
  double total = 0;
  for (const Polygon2& p : free_space(map)) total += area(p);
  return total;
}

}  // namespace vantage
