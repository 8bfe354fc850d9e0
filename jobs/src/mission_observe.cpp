#include "mission_observe.hpp"

namespace vantage::jobs::mission {

void observe_scan(MissionObserver& observer, std::int64_t id, const Pose& T_world_scan, const PointCloud& points,
                  const mapping::VoxelGrid& voxels) {
  observer.scanned(id, T_world_scan, points);
  PointCloud occupied, frontier;
  const auto add = [&](PointCloud& to, const mapping::Index3& c) {
    const Eigen::Vector3d p = voxels.center_of(c);
    to.x.push_back(static_cast<float>(p.x()));
    to.y.push_back(static_cast<float>(p.y()));
    to.z.push_back(static_cast<float>(p.z()));
  };
  voxels.for_each([&](const mapping::Index3& c, mapping::VoxelState s) {
    if (s == mapping::VoxelState::occupied) return add(occupied, c);
    for (int k = 0; k < 6; ++k) {
      mapping::Index3 n = c;
      n[k / 2] += k % 2 ? 1 : -1;
      if (voxels.get(n) == mapping::VoxelState::unseen) return add(frontier, c);
    }
  });
  observer.model(occupied, frontier, voxels.voxel_size());
}

}  // namespace vantage::jobs::mission
