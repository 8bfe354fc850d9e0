#pragma once
// Point-cloud preparation shared by ICP and its callers: voxel-grid downsampling and
// normals by local PCA (the eigenvector of the smallest eigenvalue of the covariance of
// the k nearest neighbours; Hoppe et al. 1992). Both are deterministic and identical at
// any thread count; parallel loops run in the caller's TBB arena. Thread-safe.
#include <cstddef>

#include "vantage/storage/point_cloud.hpp"
#include "vantage/storage/pose.hpp"

namespace vantage::registration {

/// One point per occupied voxel of edge `voxel_size` (metres, > 0): the centroid of the
/// voxel's points (intensity averaged too, normals dropped), in the order of the voxels'
/// integer coordinates. `T` is applied to the points first. BadInput when a point lies
/// beyond +-2^20 voxels from the origin.
PointCloud voxel_downsample(const PointCloud& cloud, double voxel_size,
                            const Pose& T = Pose::Identity());

/// Fills cloud.nx/ny/nz with unit normals from the `neighbors` (>= 3) nearest points,
/// oriented towards `viewpoint` (a scan's scanner origin is (0, 0, 0) in its own frame).
/// A point whose neighbourhood is not a surface gets a NaN normal: fewer than 3 points,
/// all on one line, or (with `min_spread` in (0, 1]) a second principal spread (standard
/// deviation) below `min_spread` times the first, as on a single scan ring far away.
void estimate_normals(PointCloud& cloud, int neighbors,
                      const Eigen::Vector3d& viewpoint = Eigen::Vector3d::Zero(), double min_spread = 0);

}  // namespace vantage::registration
