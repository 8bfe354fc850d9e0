#include "vantage/storage/polygon2.hpp"

#include <algorithm>

namespace vantage {

bool in_ring(const Ring2& ring, const Point2& p) noexcept {
  bool in = false;
  for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    const Point2 &a = ring[i], &b = ring[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

bool in_polygon(const Polygon2& polygon, const Point2& p) noexcept {
  if (polygon.outer.size() < 3 || !in_ring(polygon.outer, p)) return false;
  for (const Ring2& h : polygon.holes)
    if (h.size() >= 3 && in_ring(h, p)) return false;
  return true;
}

double ring_distance(const Ring2& ring, const Point2& p) noexcept {
  double best = 1e300;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const Point2& a = ring[i];
    const Point2 ab = ring[(i + 1) % ring.size()] - a;
    const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
    best = std::min(best, (a + t * ab - p).norm());
  }
  return best;
}

}  // namespace vantage
