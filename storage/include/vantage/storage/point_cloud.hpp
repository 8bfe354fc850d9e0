#pragma once
// PointCloud: the plain point type passed between modules (DESIGN.md, "Plain data").
// Structure of arrays of float32 xyz, with optional per-point intensity and normals.
// The frame of the points is the owner's to document (a scan's points are in the
// scanner frame; T_world_scan maps them to the world).
#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <vector>

namespace vantage {

struct PointCloud {
  std::vector<float> x, y, z;
  std::vector<float> intensity;   ///< empty, or one value per point
  std::vector<float> nx, ny, nz;  ///< empty, or a unit normal per point
  /// Empty, or per point the seconds after the scan's start it was measured at (a
  /// recorded bag's per-point times, for deskewing).
  std::vector<float> time;

  std::size_t size() const noexcept { return x.size(); }
  bool empty() const noexcept { return x.empty(); }
  bool has_intensity() const noexcept { return !intensity.empty(); }
  bool has_normals() const noexcept { return !nx.empty(); }
  bool has_time() const noexcept { return !time.empty(); }

  Eigen::Vector3f point(std::size_t i) const { return {x[i], y[i], z[i]}; }
  Eigen::Vector3f normal(std::size_t i) const { return {nx[i], ny[i], nz[i]}; }

  void reserve(std::size_t n, bool intensity_too, bool normals_too, bool time_too = false);
  void clear();
  /// Appends points [begin, end) of `other`, which must carry the same optional fields.
  void append(const PointCloud& other, std::size_t begin, std::size_t end);
  void append(const PointCloud& other) { append(other, 0, other.size()); }
  /// True when every optional field has either no values or one per point.
  bool consistent() const noexcept;
};

/// Axis-aligned bounding box of a point set; empty() until a point is added.
struct BoundingBox {
  Eigen::Vector3d min{Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity())};
  Eigen::Vector3d max{Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity())};

  bool empty() const noexcept { return min.x() > max.x(); }
  void extend(const Eigen::Vector3d& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void extend(const BoundingBox& b) {
    if (b.empty()) return;
    min = min.cwiseMin(b.min);
    max = max.cwiseMax(b.max);
  }
  static BoundingBox of(const PointCloud& cloud);
};

}  // namespace vantage
