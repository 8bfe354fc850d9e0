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
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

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

/// segment_clear<true> with empty-space skipping, same answer, and which voxel blocked
/// the walk (segment_clear_skip below says only whether it is clear). `room[o]` = D means
/// every voxel within Chebyshev distance D - 1 of voxel o is seen-empty (0: o is not).
/// While D >= 2 the walk jumps, in one go, over every face crossing before the first
/// axis makes its D-th crossing from here: all voxels touched meanwhile (edge and corner
/// ones included) lie in that cube, so they are seen-empty and need no look-up. Crossing
/// k of axis i is at parameter (2k + 1) / (2 len_i); counts are found in integers, so
/// the walk resumes in exactly the state the plain walk would reach.
/// Returns -1 when clear, else the offset of the voxel that blocked the walk.
inline std::ptrdiff_t segment_blocker_skip(const VoxelState* s, const std::uint8_t* room, const std::ptrdiff_t stride[3],
                                           const Index3& a, const Index3& b, std::ptrdiff_t oa, std::ptrdiff_t ob) {
  std::int64_t len[3], num[3] = {1, 1, 1}, left[3];
  std::ptrdiff_t st[3];
  for (int i = 0; i < 3; ++i) {
    const int d = b[i] - a[i];
    len[i] = left[i] = std::abs(d);
    st[i] = d > 0 ? stride[i] : -stride[i];
  }
  // The single steps compare crossing times num_i / len_i over a common denominator:
  // T_i = num_i * w_i with w_i the product of the other non-zero lengths orders and
  // ties the crossings exactly as num_i * len_j against num_j * len_i does, and a
  // crossing adds 2 w_i: additions instead of six products per step. (At most
  // 2 len^3: no overflow for any volume that fits in memory.)
  constexpr std::int64_t kNever = INT64_MAX;
  std::int64_t w[3], T[3];
  for (int i = 0; i < 3; ++i) {
    w[i] = 1;
    for (int j = 0; j < 3; ++j)
      if (j != i && len[j] > 0) w[i] *= len[j];
    T[i] = left[i] > 0 ? w[i] : kNever;
  }
  std::ptrdiff_t cur = oa;
  while (cur != ob) {
    const std::int64_t D = room[cur];
    if (D >= 2) {
      // The axis whose D-th crossing comes first: smallest (num + 2(D - 1)) / len.
      // (The chosen axis' values are kept in scalars, never indexed by a run-time axis,
      // so that the unrolled loops keep the whole state in registers.)
      bool found = false;
      std::int64_t n = 0, lj = 1;
      for (int i = 0; i < 3; ++i)
        if (left[i] >= D && (!found || (num[i] + 2 * (D - 1)) * lj < n * len[i])) {
          found = true;
          n = num[i] + 2 * (D - 1);
          lj = len[i];
        }
      if (!found) return -1;  // the rest of the segment stays in the cube; b is excluded
      for (int i = 0; i < 3; ++i) {
        if (left[i] == 0) continue;
        // Odd x >= num[i] with x / len[i] < n / lj: crossings strictly before.
        const std::int64_t q = (n * len[i] - 1) / lj;
        std::int64_t m = q < num[i] ? 0 : (q - num[i]) / 2 + 1;
        if (m > left[i]) m = left[i];
        cur += m * st[i];
        left[i] -= m;
        num[i] += 2 * m;
        T[i] = left[i] > 0 ? num[i] * w[i] : kNever;
      }
      continue;
    }
    // The earliest crossing(s); some axis has crossings left while cur != ob.
    const std::int64_t t = std::min(T[0], std::min(T[1], T[2]));
    const int mask = static_cast<int>(T[0] == t) | static_cast<int>(T[1] == t) << 1 | static_cast<int>(T[2] == t) << 2;
    if ((mask & (mask - 1)) != 0) {
      for (int sub = 1; sub < mask; ++sub) {
        if ((sub & mask) != sub) continue;
        std::ptrdiff_t o = cur;
        for (int i = 0; i < 3; ++i)
          if (sub & (1 << i)) o += st[i];
        if (s[o] != VoxelState::empty) return o;
      }
    }
    for (int i = 0; i < 3; ++i)
      if (mask & (1 << i)) {
        cur += st[i];
        --left[i];
        num[i] += 2;
        T[i] = left[i] > 0 ? T[i] + 2 * w[i] : kNever;
      }
    if (cur != ob && s[cur] != VoxelState::empty) return cur;
  }
  return -1;
}

inline bool segment_clear_skip(const VoxelState* s, const std::uint8_t* room, const std::ptrdiff_t stride[3],
                               const Index3& a, const Index3& b, std::ptrdiff_t oa, std::ptrdiff_t ob) {
  return segment_blocker_skip(s, room, stride, a, b, oa, ob) < 0;
}

/// True when the segment between the centres of voxels a and b touches voxel x (meets
/// its closed cube): exactly when x is among the voxels segment_clear tests, for x other
/// than a and b. In integers: on each axis the segment is inside x's slab for the
/// parameters [(2e - 1) / 2d, (2e + 1) / 2d] (e = x - a, d = b - a, signs made d > 0),
/// and it touches x when those intervals and [0, 1] share a point.
inline bool segment_touches(const Index3& a, const Index3& b, const Index3& x) {
  std::int64_t lo_n = 0, lo_d = 1, hi_n = 1, hi_d = 1;
  for (int i = 0; i < 3; ++i) {
    std::int64_t d = b[i] - a[i], e = x[i] - a[i];
    if (d == 0) {
      if (e != 0) return false;
      continue;
    }
    if (d < 0) d = -d, e = -e;
    const std::int64_t n0 = 2 * e - 1, n1 = 2 * e + 1, den = 2 * d;
    if (n0 * lo_d > lo_n * den) lo_n = n0, lo_d = den;
    if (n1 * hi_d < hi_n * den) hi_n = n1, hi_d = den;
    if (lo_n * hi_d > hi_n * lo_d) return false;
  }
  return true;
}

/// Per voxel of `v`, the `room` of segment_clear_skip: 0 unless seen-empty, else the
/// D of a cube of seen-empty voxels around it found from 4^3 blocks (nbv_room.cpp);
/// blocks in z are aligned on the candidate layer `layer`.
std::vector<std::uint8_t> empty_room(const mapping::DenseVolume& v, int layer);

}  // namespace vantage::planning::detail
