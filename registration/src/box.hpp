#pragma once
// Internal: a scanner-frame bounding box moved into another frame (the box of its eight
// moved corners).
#include "vantage/storage/point_cloud.hpp"
#include "vantage/storage/pose.hpp"

namespace vantage::registration::detail {

inline BoundingBox moved_box(const BoundingBox& b, const Pose& T) {
  BoundingBox w;
  if (b.empty()) return w;
  for (int c = 0; c < 8; ++c)
    w.extend(T * Eigen::Vector3d(c & 1 ? b.max.x() : b.min.x(), c & 2 ? b.max.y() : b.min.y(),
                                 c & 4 ? b.max.z() : b.min.z()));
  return w;
}

inline bool boxes_intersect(const BoundingBox& a, const BoundingBox& b) {
  return !a.empty() && !b.empty() && (a.min.array() <= b.max.array()).all() && (b.min.array() <= a.max.array()).all();
}

}  // namespace vantage::registration::detail
