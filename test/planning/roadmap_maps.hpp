#pragma once
// Maps and brute-force references for the roadmap and path tests: a concave U-shaped
// building, a building around a closed courtyard, exact clearance against every boundary
// segment, and free-space connectivity by flood fill on a grid.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "planning_maps.hpp"
#include "vantage/planning/roadmap.hpp"
#include "vantage/storage/site_map.hpp"

namespace vantage::test {

/// A 60 m x 50 m walled site with a U-shaped building (open to the north: 24 m wide,
/// 20 m deep, arms 6 m, recess 12 m x 14 m) and a building around a closed courtyard
/// (12 m x 8 m, so the roadmap has an edge inside it) in the east, and a keep-out lawn.
inline SiteMap u_and_courtyard() {
  SiteMap map;
  map.features.push_back(polygon_feature(FeatureKind::site, rect(0, 0, 60, 50)));
  map.features.push_back(polygon_feature(
      FeatureKind::building,
      {{8, 10}, {32, 10}, {32, 30}, {26, 30}, {26, 16}, {14, 16}, {14, 30}, {8, 30}}));
  Ring2 hole = rect(41, 18, 53, 26);
  std::reverse(hole.begin(), hole.end());
  map.features.push_back(polygon_feature(FeatureKind::building, rect(37, 14, 57, 30), {hole}));
  map.features.push_back(polygon_feature(FeatureKind::keepout, rect(10, 38, 20, 44)));
  for (std::size_t i = 0; i < map.features.size(); ++i) {
    map.features[i].source_index = static_cast<std::int64_t>(i);
    map.features[i].id = i == 1 ? "U" : i == 2 ? "court" : i == 3 ? "lawn" : "site";
  }
  return map;
}

/// Every boundary segment that blocks driving (all rings of all non-region features).
inline std::vector<std::pair<Point2, Point2>> driving_boundary(const SiteMap& map) {
  std::vector<std::pair<Point2, Point2>> segs;
  for (const MapFeature& f : map.features) {
    if (f.kind == FeatureKind::region) continue;
    auto ring = [&](const Ring2& r) {
      for (std::size_t i = 0; i < r.size(); ++i) segs.emplace_back(r[i], r[(i + 1) % r.size()]);
    };
    ring(f.polygon.outer);
    for (const Ring2& h : f.polygon.holes) ring(h);
  }
  return segs;
}

inline double brute_clearance(const std::vector<std::pair<Point2, Point2>>& segs, const Point2& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [a, b] : segs) {
    const Point2 d = b - a;
    const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * d - p).norm());
  }
  return best;
}

inline bool inside_ring(const Ring2& ring, const Point2& p) {
  bool in = false;
  for (std::size_t i = 0, n = ring.size(), j = n - 1; i < n; j = i++)
    if ((ring[i].y() > p.y()) != (ring[j].y() > p.y()) &&
        p.x() < (ring[j].x() - ring[i].x()) * (p.y() - ring[i].y()) / (ring[j].y() - ring[i].y()) +
                    ring[i].x())
      in = !in;
  return in;
}

inline bool inside_polygon(const Polygon2& poly, const Point2& p) {
  if (!inside_ring(poly.outer, p)) return false;
  for (const Ring2& h : poly.holes)
    if (inside_ring(h, p)) return false;
  return true;
}

/// Free space by brute force: inside a site, outside every obstacle and keep-out.
inline bool brute_free(const SiteMap& map, const Point2& p) {
  bool site = false;
  for (const MapFeature& f : map.features) {
    if (f.kind == FeatureKind::site) site = site || inside_polygon(f.polygon, p);
    else if (f.kind != FeatureKind::region && inside_polygon(f.polygon, p)) return false;
  }
  return site;
}

/// Connected components of the grid cells (cell size `h`, 8-neighbours) that are free
/// with clearance >= `min_clearance`; -1 for other cells. Clearance is 1-Lipschitz, so
/// two cells of one component are joined by a polyline whose clearance is at least
/// min_clearance - h / sqrt(2).
struct FreeGrid {
  Point2 lo;
  double h = 0.1;
  int nx = 0, ny = 0;
  std::vector<int> label;
  int at(const Point2& p) const {
    const int i = static_cast<int>((p.x() - lo.x()) / h), j = static_cast<int>((p.y() - lo.y()) / h);
    return i < 0 || j < 0 || i >= nx || j >= ny ? -1 : label[static_cast<std::size_t>(j * nx + i)];
  }
  Point2 centre(int i, int j) const { return lo + Point2((i + 0.5) * h, (j + 0.5) * h); }
};

inline FreeGrid free_grid(const SiteMap& map, const planning::Roadmap& rm, Point2 lo, Point2 hi,
                          double h, double min_clearance) {
  FreeGrid g;
  g.lo = lo;
  g.h = h;
  g.nx = static_cast<int>((hi.x() - lo.x()) / h);
  g.ny = static_cast<int>((hi.y() - lo.y()) / h);
  g.label.assign(static_cast<std::size_t>(g.nx * g.ny), -2);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const Point2 c = g.centre(i, j);
      if (!brute_free(map, c) || rm.clearance(c) < min_clearance)
        g.label[static_cast<std::size_t>(j * g.nx + i)] = -1;
    }
  int next = 0;
  std::vector<int> stack;
  for (int s = 0; s < g.nx * g.ny; ++s) {
    if (g.label[static_cast<std::size_t>(s)] != -2) continue;
    g.label[static_cast<std::size_t>(s)] = next;
    stack.assign(1, s);
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const int i = c % g.nx + di, j = c / g.nx + dj;
          if (i < 0 || j < 0 || i >= g.nx || j >= g.ny) continue;
          auto& l = g.label[static_cast<std::size_t>(j * g.nx + i)];
          if (l == -2) {
            l = next;
            stack.push_back(j * g.nx + i);
          }
        }
    }
    ++next;
  }
  return g;
}

/// Smallest brute-force clearance along a polyline, sampled every `step` metres.
inline double sampled_clearance(const std::vector<std::pair<Point2, Point2>>& segs,
                                const std::vector<Point2>& line, double step = 0.05) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < line.size(); ++k) {
    const int n = std::max(1, static_cast<int>(std::ceil((line[k + 1] - line[k]).norm() / step)));
    for (int i = 0; i <= n; ++i)
      best = std::min(best, brute_clearance(segs, line[k] + (line[k + 1] - line[k]) * (double(i) / n)));
  }
  return best;
}

}  // namespace vantage::test
