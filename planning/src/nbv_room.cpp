// Empty-space skipping for the fast next-best-view tally (seed section 5: "skip empty
// space through the coarse levels"): a coarse level of 4^3 blocks, each all seen-empty
// or not, and the chessboard distance from every block to the nearest block that is
// not, turned into a per-voxel radius of guaranteed seen-empty space (nbv_ray.hpp's
// segment_clear_skip jumps over it).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>

#include "nbv_ray.hpp"

namespace vantage::planning::detail {

std::vector<std::uint8_t> empty_room(const mapping::DenseVolume& v, int layer) {
  constexpr int B = 4;
  const int nx = v.dims.x(), ny = v.dims.y(), nz = v.dims.z();
  std::vector<std::uint8_t> room(v.states.size(), 0);
  if (v.states.empty()) return room;
  // Blocks in z start at the candidate layer, so that the layer's blocks do not take in
  // the ground below it (occupied), where most rays end.
  const int phase = ((layer - v.origin.z()) % B + B) % B;
  auto bzof = [&](int z) { return (z - phase + B) / B; };
  const int bx = (nx + B - 1) / B, by = (ny + B - 1) / B, bz = bzof(nz - 1) + 1;
  const std::size_t nb = static_cast<std::size_t>(bx) * by * bz;
  auto bidx = [&](int x, int y, int z) { return (static_cast<std::size_t>(z) * by + y) * bx + x; };
  // 1. Which blocks hold only seen-empty voxels (of those inside the volume). Parallel
  // over block layers, each writing its own blocks.
  std::vector<std::uint8_t> full(nb, 1);
  tbb::parallel_for(0, bz, [&](int k) {
    for (int z = std::max(0, k * B - B + phase); z < std::min(nz, k * B + phase); ++z)
      for (int y = 0; y < ny; ++y) {
        const VoxelState* row = &v.states[(static_cast<std::size_t>(z) * ny + y) * nx];
        for (int x = 0; x < nx; ++x)
          if (row[x] != VoxelState::empty) full[bidx(x / B, y / B, k)] = 0;
      }
  });
  // 2. Chessboard distance (in blocks) to the nearest block that is not all empty: the
  // two-pass chamfer with unit weights over the 26 neighbours, which is exact for this
  // metric (Rosenfeld & Pfaltz 1966). Outside the volume counts as empty.
  std::vector<std::uint8_t> dist(nb);
  for (std::size_t i = 0; i < nb; ++i) dist[i] = full[i] ? 255 : 0;
  auto pass = [&](int sgn) {
    const int z_0 = sgn > 0 ? 0 : bz - 1, y_0 = sgn > 0 ? 0 : by - 1, x_0 = sgn > 0 ? 0 : bx - 1;
    for (int z = z_0; z >= 0 && z < bz; z += sgn)
      for (int y = y_0; y >= 0 && y < by; y += sgn)
        for (int x = x_0; x >= 0 && x < bx; x += sgn) {
          std::uint8_t& d = dist[bidx(x, y, z)];
          if (d == 0) continue;
          int best = d;
          // The 13 neighbours already visited in this pass's order.
          for (int dz = -1; dz <= 0; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) {
                if (dz == 0 && (dy > 0 || (dy == 0 && dx >= 0))) continue;
                const int qx = x + sgn * dx, qy = y + sgn * dy, qz = z + sgn * dz;
                if (qx < 0 || qy < 0 || qz < 0 || qx >= bx || qy >= by || qz >= bz) continue;
                best = std::min(best, dist[bidx(qx, qy, qz)] + 1);
              }
          d = static_cast<std::uint8_t>(std::min(best, 255));
        }
  };
  pass(1);
  pass(-1);
  // 3. Per voxel: with k the block's distance, every block within k - 1 of it is all
  // empty, so is every voxel within (its margin inside its block) + B (k - 1).
  tbb::parallel_for(0, nz, [&](int z) {
    const int kz = bzof(z), lz = (z - phase + B) % B;
    const int mz = std::min(lz, B - 1 - lz);
    for (int y = 0; y < ny; ++y) {
      const int my = std::min(y % B, B - 1 - y % B);
      const std::size_t o = (static_cast<std::size_t>(z) * ny + y) * nx;
      for (int x = 0; x < nx; ++x) {
        if (v.states[o + x] != VoxelState::empty) continue;
        const int k = dist[bidx(x / B, y / B, kz)];
        const int m = std::min({mz, my, std::min(x % B, B - 1 - x % B)});
        room[o + x] = static_cast<std::uint8_t>(k == 0 ? 1 : std::min(255, m + B * (k - 1) + 1));
      }
    }
  });
  return room;
}

}  // namespace vantage::planning::detail
