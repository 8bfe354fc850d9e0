#pragma once
// A procedural campus for the planning benchmark and tests: a grid of blocks, most of
// them holding one building (rectangular, L- or U-shaped, or around a closed
// courtyard), some rotated, with small recesses cut into long facades (the seed's
// "small, recessed areas", section 4.1), plus a few lawns that are keep-outs. With the
// defaults: several hundred buildings and about 5,000 vertices on 0.8 km x 0.8 km.
// The site is the bounding box grown by 15 m, marked generated (not a wall), as the
// map reader makes it for a map without a site feature.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "vantage/storage/site_map.hpp"

namespace vantage::fixtures {

struct CampusOptions {
  int cols = 20, rows = 20;
  double cell = 40.0;       ///< metres per block, streets included
  double occupancy = 0.92;  ///< fraction of blocks with a building
  std::uint64_t seed = 7;
};

namespace detail {

inline Ring2 box_ring(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

// Cuts up to `count` recesses into edges of at least 8 m of a counter-clockwise
// orthogonal ring: width 0.8-3 m, depth 0.5-1.5 m, at least 2 m from the corners.
inline Ring2 add_recesses(const Ring2& ring, int count, std::mt19937_64& rng) {
  std::vector<int> order(ring.size());
  for (std::size_t i = 0; i < ring.size(); ++i) order[i] = static_cast<int>(i);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<char> pick(ring.size(), 0);
  for (int i : order) {
    if (count == 0) break;
    const Point2 a = ring[static_cast<std::size_t>(i)],
                 b = ring[(static_cast<std::size_t>(i) + 1) % ring.size()];
    if ((b - a).norm() >= 8.0) {
      pick[static_cast<std::size_t>(i)] = 1;
      --count;
    }
  }
  std::uniform_real_distribution<double> uw(0.8, 3.0), ud(0.5, 1.5), u01(0.0, 1.0);
  Ring2 out;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const Point2 a = ring[i], b = ring[(i + 1) % ring.size()];
    out.push_back(a);
    if (!pick[i]) continue;
    const double len = (b - a).norm(), w = uw(rng), d = ud(rng);
    const double o = 2.0 + u01(rng) * (len - 4.0 - w);
    const Point2 e = (b - a) / len, inward(-e.y(), e.x());
    out.push_back(a + o * e);
    out.push_back(a + o * e + d * inward);
    out.push_back(a + (o + w) * e + d * inward);
    out.push_back(a + (o + w) * e);
  }
  return out;
}

}  // namespace detail

/// The campus; deterministic for a given options.seed.
inline SiteMap make_campus(const CampusOptions& opt = {}) {
  using detail::box_ring;
  std::mt19937_64 rng(opt.seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
  SiteMap map;
  std::int64_t index = 0;
  for (int r = 0; r < opt.rows; ++r)
    for (int c = 0; c < opt.cols; ++c) {
      const double cx = (c + 0.5) * opt.cell, cy = (r + 0.5) * opt.cell;
      if (u01(rng) > opt.occupancy) {
        if (u01(rng) < 0.5) {  // a lawn: keep-out
          MapFeature lawn;
          lawn.kind = FeatureKind::keepout;
          lawn.polygon.outer = box_ring(cx - 10, cy - 10, cx + 10, cy + 10);
          lawn.id = "lawn-" + std::to_string(index);
          lawn.source_index = index++;
          map.features.push_back(std::move(lawn));
        }
        continue;
      }
      const double w = uni(14, 28), h = uni(14, 28);
      const double x0 = -w / 2, y0 = -h / 2, x1 = w / 2, y1 = h / 2;
      Polygon2 poly;
      const double kind = u01(rng);
      if (kind < 0.3) {
        poly.outer = box_ring(x0, y0, x1, y1);
      } else if (kind < 0.55) {  // L: cut the top-right corner
        const double ax = uni(6, w - 6), ay = uni(6, h - 6);
        poly.outer = {{x0, y0},           {x1, y0},      {x1, y0 + ay},
                      {x0 + ax, y0 + ay}, {x0 + ax, y1}, {x0, y1}};
      } else if (kind < 0.8) {  // U: open to the top
        const double arm = uni(6, std::min(8.0, (w - 4) / 2)), base = uni(6, h - 6);
        poly.outer = {{x0, y0},
                      {x1, y0},
                      {x1, y1},
                      {x1 - arm, y1},
                      {x1 - arm, y0 + base},
                      {x0 + arm, y0 + base},
                      {x0 + arm, y1},
                      {x0, y1}};
      } else {  // closed courtyard (a hole)
        poly.outer = box_ring(x0, y0, x1, y1);
        const double t = uni(5, std::min(7.0, std::min(w, h) / 2 - 2));
        Ring2 hole = box_ring(x0 + t, y0 + t, x1 - t, y1 - t);
        std::reverse(hole.begin(), hole.end());
        poly.holes.push_back(hole);
      }
      poly.outer = detail::add_recesses(poly.outer, static_cast<int>(uni(0, 4)), rng);
      // Some buildings are turned; keep the turned footprint inside its block.
      double angle = u01(rng) < 0.3 ? uni(-0.35, 0.35) : 0.0;
      const double half = 0.5 * (std::abs(w * std::cos(angle)) + std::abs(h * std::sin(angle)));
      const double halfy = 0.5 * (std::abs(w * std::sin(angle)) + std::abs(h * std::cos(angle)));
      if (std::max(half, halfy) > opt.cell / 2 - 4) angle = 0;
      const double ca = std::cos(angle), sa = std::sin(angle);
      auto place = [&](Ring2& ring) {
        for (Point2& p : ring)
          p = Point2(cx + ca * p.x() - sa * p.y(), cy + sa * p.x() + ca * p.y());
      };
      place(poly.outer);
      for (Ring2& hole : poly.holes) place(hole);
      MapFeature b;
      b.kind = FeatureKind::building;
      b.polygon = std::move(poly);
      b.height = uni(8, 30);
      b.id = "b-" + std::to_string(index);
      b.source_index = index++;
      map.features.push_back(std::move(b));
    }
  const double m = 15.0;
  MapFeature site;
  site.kind = FeatureKind::site;
  site.polygon.outer = box_ring(-m, -m, opt.cols * opt.cell + m, opt.rows * opt.cell + m);
  site.id = "auto-site";
  site.generated = true;
  site.source_index = -1;
  map.features.push_back(std::move(site));
  return map;
}

/// Total vertex count of the map's buildings and obstacles (holes included).
inline std::size_t obstacle_vertices(const SiteMap& map) {
  std::size_t n = 0;
  for (const MapFeature& f : map.features) {
    if (f.kind != FeatureKind::building && f.kind != FeatureKind::obstacle) continue;
    n += f.polygon.outer.size();
    for (const Ring2& h : f.polygon.holes) n += h.size();
  }
  return n;
}

}  // namespace vantage::fixtures
