#pragma once
// Private to storage: the site map's polygons as Boost.Geometry types, for the two
// translation units that do polygon geometry (site_map_geometry.cpp: validity, merging,
// free space; site_map_dissolve.cpp: the robot's footprints). Include nowhere else:
// Boost.Geometry compiles slowly.
// Without rescaling to integers, as newer Boost.Geometry releases do by default (and
// its 1.74 rescaler trips -Wmaybe-uninitialized).
#define BOOST_GEOMETRY_NO_ROBUSTNESS
#include <boost/geometry.hpp>
#include <boost/geometry/index/rtree.hpp>

#include <numeric>
#include <vector>

#include "vantage/storage/site_map.hpp"

namespace vantage::site_map_detail {

namespace bg = boost::geometry;
using BPoint = bg::model::d2::point_xy<double>;
using BPolygon = bg::model::polygon<BPoint, /*ClockWise=*/false, /*Closed=*/true>;
using BRing = BPolygon::ring_type;
using BMulti = bg::model::multi_polygon<BPolygon>;
using BBox = bg::model::box<BPoint>;

inline BRing to_bg(const Ring2& ring) {
  BRing out;
  for (const Point2& p : ring) out.emplace_back(p.x(), p.y());
  if (!ring.empty()) out.emplace_back(ring.front().x(), ring.front().y());
  return out;
}

inline Ring2 from_bg(const BRing& ring) {
  Ring2 out;
  for (const BPoint& p : ring) out.emplace_back(p.x(), p.y());
  if (out.size() > 1 && out.front() == out.back()) out.pop_back();
  return out;
}

inline BPolygon to_bg(const Polygon2& polygon) {
  BPolygon out;
  out.outer() = to_bg(polygon.outer);
  for (const Ring2& hole : polygon.holes) out.inners().push_back(to_bg(hole));
  bg::correct(out);  // orientation: outer counter-clockwise, holes clockwise
  return out;
}

inline Polygon2 from_bg(const BPolygon& polygon) {
  Polygon2 out;
  out.outer = from_bg(polygon.outer());
  for (const BRing& hole : polygon.inners()) out.holes.push_back(from_bg(hole));
  return out;
}

/// Union of many polygons, pairwise so that each step joins pieces of similar size.
inline BMulti union_all(std::vector<BMulti> parts) {
  if (parts.empty()) return {};
  while (parts.size() > 1) {
    std::vector<BMulti> next;
    for (std::size_t i = 0; i + 1 < parts.size(); i += 2) {
      BMulti u;
      bg::union_(parts[i], parts[i + 1], u);
      next.push_back(std::move(u));
    }
    if (parts.size() % 2) next.push_back(std::move(parts.back()));
    parts = std::move(next);
  }
  return std::move(parts.front());
}

/// The footprints `feature` stands for: its parts, or itself when it has none.
inline std::vector<FootprintPart> parts_of(const MapFeature& feature) {
  if (!feature.parts.empty()) return feature.parts;
  return {FootprintPart{feature.polygon, feature.height, feature.id}};
}

/// Buildings and obstacles grouped by `linked(shape_i, shape_j)`, transitively (union-find
/// over the pairs whose boxes, grown by `reach` metres, meet). Fills `shapes` (empty for
/// the other kinds). groups[i] lists a group's members in index order at its first
/// member i; it is empty for every other index.
template <typename Linked>
std::vector<std::vector<std::size_t>> group_blockers(const std::vector<MapFeature>& features,
                                                     std::vector<BPolygon>& shapes, double reach, Linked linked) {
  namespace bgi = bg::index;
  shapes.assign(features.size(), BPolygon{});
  std::vector<std::pair<BBox, std::size_t>> boxes;
  for (std::size_t i = 0; i < features.size(); ++i) {
    if (features[i].kind != FeatureKind::building && features[i].kind != FeatureKind::obstacle) continue;
    shapes[i] = to_bg(features[i].polygon);
    boxes.emplace_back(bg::return_envelope<BBox>(shapes[i]), i);
  }
  const bgi::rtree<std::pair<BBox, std::size_t>, bgi::rstar<16>> tree(boxes.begin(), boxes.end());
  std::vector<std::size_t> parent(features.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (const auto& [box, i] : boxes) {
    const BBox grown(BPoint(box.min_corner().x() - reach, box.min_corner().y() - reach),
                     BPoint(box.max_corner().x() + reach, box.max_corner().y() + reach));
    for (auto it = tree.qbegin(bgi::intersects(grown)); it != tree.qend(); ++it) {
      const std::size_t j = it->second;
      if (j <= i || root(i) == root(j)) continue;
      if (linked(shapes[i], shapes[j])) parent[std::max(root(i), root(j))] = std::min(root(i), root(j));
    }
  }
  std::vector<std::vector<std::size_t>> groups(features.size());
  for (const auto& [box, i] : boxes) groups[root(i)].push_back(i);
  return groups;
}

}  // namespace vantage::site_map_detail
