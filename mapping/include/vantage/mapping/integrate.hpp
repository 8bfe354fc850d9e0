#pragma once
// Scan integration into the three-state grid (seed section 5): every voxel holding a
// point becomes seen-occupied (even if it was seen-empty); the ray from each point back
// to the scanner marks every unseen voxel it crosses seen-empty; occupied voxels stay
// occupied and rays pass through them. Rays are walked with the 3-D DDA of Amanatides
// & Woo, "A Fast Voxel Traversal Algorithm for Ray Tracing" (Eurographics 1987).
//
// Points farther than max_range are not marked occupied; their ray is cut at max_range
// and marks empty space up to there (as OctoMap's insertPointCloud with maxrange).
//
// Parallel version: TBB over points, each worker collecting the distinct voxels it
// marks (bitmasks per 8^3 block, as OctoMap collects key sets), then the sets are OR-ed
// and written into the grid once per voxel with max (occupied > empty > unseen), which
// is order-independent, so the result equals integrate_scan_serial exactly at any
// thread count. It runs in the caller's task arena (the engine's cpu arena in a job).
//
// Incremental: only the new scan's rays are walked; integrating scans one by one equals
// integrating them together.
#include <Eigen/Core>
#include <cstdint>
#include <functional>

#include "vantage/mapping/voxel_grid.hpp"
#include "vantage/storage/point_cloud.hpp"

namespace vantage::mapping {

struct IntegrateConfig {
  double max_range = 0;  ///< metres; 0 = unlimited
  std::size_t grain = 4096;  ///< points per parallel task
  /// Names the bad field; throws a BadInput Error.
  void validate() const;
};

struct IntegrateStats {
  std::uint64_t points = 0;     ///< points walked
  std::uint64_t truncated = 0;  ///< points beyond max_range (not marked occupied)
  std::uint64_t skipped = 0;    ///< non-finite points
};

/// `points` in the world frame, `origin` the scanner's position in the world frame.
/// `cancelled` (optional) is polled between tasks; when it returns true the grid is
/// left unchanged and a Cancelled Error is thrown.
IntegrateStats integrate_scan(VoxelGrid& grid, const PointCloud& points,
                              const Eigen::Vector3d& origin, const IntegrateConfig& config = {},
                              const std::function<bool()>& cancelled = {});

/// The serial reference: one point after the other straight into `grid`.
IntegrateStats integrate_scan_serial(VoxelGrid& grid, const PointCloud& points,
                                     const Eigen::Vector3d& origin,
                                     const IntegrateConfig& config = {});

}  // namespace vantage::mapping
