#pragma once
// Telling a MissionObserver (`--publish`) what a scan changed (mission_model.cpp).
#include <cstdint>

#include "vantage/jobs/mission_observer.hpp"
#include "vantage/mapping/voxel_grid.hpp"

namespace vantage::jobs::mission {

/// The scan at its final pose, then the voxel model it left: the centres of the
/// seen-occupied voxels and of the frontier (seen-empty voxels with an unseen face
/// neighbour). Walks every voxel: only for an observer.
void observe_scan(MissionObserver& observer, std::int64_t id, const Pose& T_world_scan, const PointCloud& points,
                  const mapping::VoxelGrid& voxels);

}  // namespace vantage::jobs::mission
