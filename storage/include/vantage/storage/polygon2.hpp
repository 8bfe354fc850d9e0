#pragma once
// Point-in-polygon and distance tests on the site map's rings (metres or lon/lat alike).
#include "vantage/storage/site_map.hpp"

namespace vantage {

/// Even-odd (ray-crossing) test of p against a ring, closed implicitly.
bool in_ring(const Ring2& ring, const Point2& p) noexcept;
/// Inside the outer ring and outside every hole (rings of fewer than 3 points are ignored;
/// an outer ring of fewer than 3 points holds nothing).
bool in_polygon(const Polygon2& polygon, const Point2& p) noexcept;
/// Distance from p to the nearest edge of the ring, closed implicitly.
double ring_distance(const Ring2& ring, const Point2& p) noexcept;

}  // namespace vantage
