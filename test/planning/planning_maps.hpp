#pragma once
// Maps for the planning tests: the seed's hallway (the same geometry as
// examples/hallway/site.geojson), random obstacle fields, and a brute-force reference
// for what a scanner images (ray casting against every edge, 5 cm boundary samples).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "vantage/planning/constraints.hpp"
#include "vantage/planning/planning_scene.hpp"
#include "vantage/storage/site_map.hpp"

namespace vantage::test {

inline MapFeature polygon_feature(FeatureKind kind, Ring2 outer, std::vector<Ring2> holes = {}) {
  MapFeature f;
  f.kind = kind;
  f.polygon.outer = std::move(outer);
  f.polygon.holes = std::move(holes);
  return f;
}

inline Ring2 rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

inline Ring2 hexagon(double cx, double cy, double r) {
  Ring2 ring;
  for (int k = 0; k < 6; ++k) {
    const double a = k * std::numbers::pi / 3;
    ring.emplace_back(cx + r * std::cos(a), cy + r * std::sin(a));
  }
  return ring;
}

/// The seed's test region (section 4.1, Fig. 4): a 60 m x 12 m hallway whose walls are
/// the site outline, with eight hexagonal pillars (1 m circumradius) in two rows of
/// four, 2.5 m from the long walls.
inline SiteMap hallway() {
  SiteMap map;
  map.features.push_back(polygon_feature(FeatureKind::site, rect(0, 0, 60, 12)));
  map.features.back().id = "hallway";
  for (double y : {2.5, 9.5})
    for (double x : {7.5, 22.5, 37.5, 52.5})
      map.features.push_back(polygon_feature(FeatureKind::obstacle, hexagon(x, y, 1.0)));
  for (std::size_t i = 0; i < map.features.size(); ++i)
    map.features[i].source_index = static_cast<std::int64_t>(i);
  return map;
}

inline Ring2 convex_hull(std::vector<Point2> pts) {
  std::sort(pts.begin(), pts.end(), [](const Point2& a, const Point2& b) {
    return a.x() != b.x() ? a.x() < b.x() : a.y() < b.y();
  });
  auto turn = [](const Point2& o, const Point2& a, const Point2& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  Ring2 h(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && turn(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && turn(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  return h;
}

/// A walled 40 m x 30 m site with `count` random obstacles, convex (hulls of random
/// points) and non-convex (star-shaped), that keep 0.6 m apart.
inline SiteMap random_map(std::uint64_t seed, int count = 10) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  SiteMap map;
  map.features.push_back(polygon_feature(FeatureKind::site, rect(0, 0, 40, 30)));
  std::vector<std::pair<Point2, double>> placed;
  for (int attempt = 0; attempt < 1000 && static_cast<int>(placed.size()) < count; ++attempt) {
    const double r = 1.5 + 3.0 * u01(rng);
    const Point2 c(1 + r + (38 - 2 * r) * u01(rng), 1 + r + (28 - 2 * r) * u01(rng));
    bool clear = true;
    for (const auto& [pc, pr] : placed) clear = clear && (pc - c).norm() > pr + r + 0.6;
    if (!clear) continue;
    placed.emplace_back(c, r);
    Ring2 ring;
    const int n = 5 + static_cast<int>(8 * u01(rng));
    if (placed.size() % 2 == 0) {
      std::vector<Point2> pts;
      for (int i = 0; i < 3 * n; ++i) {
        const double a = 2 * std::numbers::pi * u01(rng), rr = r * std::sqrt(u01(rng));
        pts.push_back(c + rr * Point2(std::cos(a), std::sin(a)));
      }
      ring = convex_hull(pts);
    } else {
      for (int i = 0; i < n; ++i) {
        const double a = 2 * std::numbers::pi * (i + 0.8 * u01(rng)) / n;
        const double rr = r * (0.35 + 0.65 * u01(rng));
        ring.push_back(c + rr * Point2(std::cos(a), std::sin(a)));
      }
    }
    map.features.push_back(polygon_feature(FeatureKind::obstacle, ring));
  }
  return map;
}

inline double cross2(const Point2& a, const Point2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// Whether the open segments p-q and a-b cross.
inline bool crosses(const Point2& p, const Point2& q, const Point2& a, const Point2& b) {
  const double d1 = cross2(q - p, a - p), d2 = cross2(q - p, b - p);
  const double d3 = cross2(b - a, p - a), d4 = cross2(b - a, q - a);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0)) && d1 != 0 && d2 != 0 && d3 != 0 &&
         d4 != 0;
}

/// Brute-force reference: the length of boundary a scanner at p images, by testing
/// boundary samples every `step` metres (cell midpoints) with direct formulas and a ray
/// cast against every edge.
inline double brute_force_scanned(const planning::PlanningScene& scene, const Point2& p,
                                  const planning::ScannerModel& m, double step = 0.05) {
  double sum = 0;
  const auto& edges = scene.edges();
  for (const planning::BoundaryEdge& e : edges) {
    const int n = std::max(1, static_cast<int>(std::ceil(e.length / step)));
    const double ds = e.length / n;
    if ((p - e.a).dot(e.normal) <= 0) continue;  // back face
    for (int i = 0; i < n; ++i) {
      const Point2 q = e.a + (i + 0.5) * ds * e.dir;
      const Point2 ray = q - p;
      const double r = ray.norm();
      if (r < m.min_range || r > m.max_range) continue;
      if (std::acos(std::min(1.0, -ray.dot(e.normal) / r)) > m.max_grazing) continue;
      if (m.fov < 2 * std::numbers::pi) {
        const double off =
            std::remainder(std::atan2(ray.y(), ray.x()) - m.heading, 2 * std::numbers::pi);
        if (std::abs(off) > m.fov / 2) continue;
      }
      const Point2 q_near = q - 1e-7 * ray / r;
      bool blocked = false;
      for (const planning::BoundaryEdge& o : edges)
        if (crosses(p, q_near, o.a, o.b)) {
          blocked = true;
          break;
        }
      if (!blocked) sum += ds;
    }
  }
  return sum;
}

}  // namespace vantage::test
