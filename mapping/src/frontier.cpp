// Frontier voxels (seed section 5, after Massios & Fisher): unseen voxels next to at
// least one seen-empty voxel across a face.
#include "vantage/mapping/voxel_grid.hpp"

namespace vantage::mapping {

std::vector<Index3> frontier(const DenseVolume& v) {
  std::vector<Index3> out;
  const int nx = v.dims.x(), ny = v.dims.y(), nz = v.dims.z();
  const std::ptrdiff_t sx = 1, sy = nx, sz = static_cast<std::ptrdiff_t>(nx) * ny;
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        const std::size_t o = (static_cast<std::size_t>(z) * ny + y) * nx + x;
        if (v.states[o] != VoxelState::unseen) continue;
        auto empty = [&](std::ptrdiff_t d) { return v.states[o + d] == VoxelState::empty; };
        if ((x > 0 && empty(-sx)) || (x + 1 < nx && empty(sx)) || (y > 0 && empty(-sy)) ||
            (y + 1 < ny && empty(sy)) || (z > 0 && empty(-sz)) || (z + 1 < nz && empty(sz)))
          out.push_back(v.origin + Index3(x, y, z));
      }
  return out;
}

}  // namespace vantage::mapping
