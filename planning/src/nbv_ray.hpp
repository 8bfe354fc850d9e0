#pragma once
// The occlusion test of seed section 5 on a dense volume, shared by the brute-force and
// the fast tally so that both trace exactly the same voxels.
//
// The segment runs between two voxel centres (integer coordinates in voxel units;
// voxel faces at half-integers). It crosses the faces of axis i at t = (2k + 1) /
// (2 |d_i|), k = 0 .. |d_i| - 1; crossings are ordered exactly by comparing
// (2k_i + 1) |d_j| with (2k_j + 1) |d_i| in integers (an exact Amanatides-Woo walk). When
// two or three axes cross at once the segment passes through a voxel edge or corner and
// touches every voxel sharing it (a closed "supercover"); those are tested too. Since
// the endpoints are centres, no segment lies in a face plane, so this set is well
// defined and independent of any traversal order.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "vantage/mapping/voxel_grid.hpp"

namespace vantage::planning::detail {

using mapping::Index3;
using mapping::VoxelState;

/// True when every voxel the segment a-b touches, a's and b's excepted, is seen-empty.
/// kEarly stops at the first blocking voxel; without it every voxel is visited (the
/// brute-force reference). `s` is the volume's state array, `stride` its x/y/z strides,
/// oa and ob the offsets of a and b.
template <bool kEarly>
bool segment_clear(const VoxelState* s, const std::ptrdiff_t stride[3], const Index3& a,
                   const Index3& b, std::ptrdiff_t oa, std::ptrdiff_t ob) {
  std::int64_t len[3], num[3] = {1, 1, 1}, left[3];
  std::ptrdiff_t st[3];
  for (int i = 0; i < 3; ++i) {
    const int d = b[i] - a[i];
    len[i] = left[i] = std::abs(d);
    st[i] = d > 0 ? stride[i] : -stride[i];
  }
  std::ptrdiff_t cur = oa;
  bool clear = true;
  while (cur != ob) {
    int best = -1;
    for (int i = 0; i < 3; ++i)
      if (left[i] > 0 && (best < 0 || num[i] * len[best] < num[best] * len[i])) best = i;
    int mask = 0;
    for (int i = 0; i < 3; ++i)
      if (left[i] > 0 && num[i] * len[best] == num[best] * len[i]) mask |= 1 << i;
    if ((mask & (mask - 1)) != 0) {
      // Through an edge or a corner: the voxels of every proper subset of the steps.
      for (int sub = 1; sub < mask; ++sub) {
        if ((sub & mask) != sub) continue;
        std::ptrdiff_t o = cur;
        for (int i = 0; i < 3; ++i)
          if (sub & (1 << i)) o += st[i];
        if (s[o] != VoxelState::empty) {
          clear = false;
          if constexpr (kEarly) return false;
        }
      }
    }
    for (int i = 0; i < 3; ++i)
      if (mask & (1 << i)) {
        cur += st[i];
        --left[i];
        num[i] += 2;
      }
    if (cur != ob && s[cur] != VoxelState::empty) {
      clear = false;
      if constexpr (kEarly) return false;
    }
  }
  return clear;
}

}  // namespace vantage::planning::detail
