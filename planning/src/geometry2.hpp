#pragma once
// Small 2-D helpers shared by the planning sources (private header).
#include <algorithm>

#include "vantage/storage/site_map.hpp"

namespace vantage::planning {

inline double cross(const Point2& a, const Point2& b) noexcept {
  return a.x() * b.y() - a.y() * b.x();
}

inline double point_segment_dist2(const Point2& p, const Point2& a, const Point2& b) noexcept {
  const Point2 d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).squaredNorm();
}

/// A monotone stand-in for the polar angle of d, in [0, 4) ("diamond angle"): sorting
/// by it sorts by angle, without atan2.
inline double pseudo_angle(const Point2& d) noexcept {
  const double x = d.x(), y = d.y();
  if (y >= 0) return x >= 0 ? y / (x + y) : 1 - x / (-x + y);
  return x < 0 ? 2 - y / (-x - y) : 3 + x / (x - y);
}

/// Whether p is inside the polygon: the even-odd rule over all its rings (outer and holes).
inline bool inside(const Polygon2& poly, const Point2& p) noexcept {
  bool in = false;
  auto scan = [&](const Ring2& ring) {
    for (std::size_t i = 0, n = ring.size(), j = n - 1; i < n; j = i++) {
      const Point2& u = ring[i];
      const Point2& v = ring[j];
      if ((u.y() > p.y()) != (v.y() > p.y()) &&
          p.x() < (v.x() - u.x()) * (p.y() - u.y()) / (v.y() - u.y()) + u.x())
        in = !in;
    }
  };
  scan(poly.outer);
  for (const Ring2& h : poly.holes) scan(h);
  return in;
}

}  // namespace vantage::planning
