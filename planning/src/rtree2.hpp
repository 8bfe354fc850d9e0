#pragma once
// Boost.Geometry R-tree types over 2-D boxes and points, shared by the planning sources
// that index map segments (private header; Boost stays out of the public ones).
#include <boost/geometry.hpp>
#include <boost/geometry/index/rtree.hpp>

#include <algorithm>
#include <cstdint>
#include <utility>

#include "vantage/storage/site_map.hpp"

namespace vantage::planning {

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;

using BPoint = bg::model::point<double, 2, bg::cs::cartesian>;
using BBox = bg::model::box<BPoint>;
using Value = std::pair<BBox, std::uint32_t>;  ///< a segment's box and its index
using Tree = bgi::rtree<Value, bgi::quadratic<16>>;

/// The box of segment a-b grown by `grow` metres on every side.
inline BBox box_of(const Point2& a, const Point2& b, double grow = 0) {
  return BBox(BPoint(std::min(a.x(), b.x()) - grow, std::min(a.y(), b.y()) - grow),
              BPoint(std::max(a.x(), b.x()) + grow, std::max(a.y(), b.y()) + grow));
}

}  // namespace vantage::planning
