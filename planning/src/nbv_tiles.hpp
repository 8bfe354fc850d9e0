#pragma once
// Tile culling for the fast next-best-view tally (seed section 5; "share work between
// rays"): candidates are visited through a quadtree of tiles on the candidate layer, and
// a whole tile is dropped for a target when every ray from the target to any cell of
// the tile is provably blocked close to the target. Most rays are: frontier voxels sit
// at the edge of unseen space, and on the quad site (0.5 m voxels) more than half the
// walks that were not refused at their first step met a blocking voxel within the first
// tenth of the ray.
//
// The test (exact, a sufficient condition). Let m be an axis along which every offset d
// = c - t from the target to a cell of the tile has the same sign and |d_m| >= s + 1.
// Then every segment from t's centre to such a cell crosses the whole slab of voxels
// at m-offset s (between the planes s -/+ 1/2), and inside it passes through voxels of
// that slab only (neither endpoint's: 1 <= s < |d_m|), whose other two indices are the
// rounded coordinates of its points there. Those coordinates, d_j u / |d_m| for u in
// [s - 1/2, s + 1/2], lie between the extremes over the tile's four corner cells (a
// linear-fractional function of the cell peaks at corners) and over the two ends of u.
// So when every voxel of the slab in that rectangle (widened by a rounding margin) is
// not seen-empty, every such segment touches a blocking voxel: the occlusion test fails
// for every cell of the tile, whatever the range or grazing constraints say.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "vantage/mapping/voxel_grid.hpp"

namespace vantage::planning::detail {

using mapping::DenseVolume;
using mapping::Index3;
using mapping::VoxelState;

/// Counts of candidate cells over rectangles of the layer (a summed-area table).
class CellCounts {
 public:
  CellCounts(int nx, int ny) : nx_(nx), ny_(ny), sat_(static_cast<std::size_t>(nx + 1) * (ny + 1), 0) {}
  void add(int x, int y) { ++sat_[static_cast<std::size_t>(y + 1) * (nx_ + 1) + (x + 1)]; }
  void close() {
    for (int y = 1; y <= ny_; ++y)
      for (int x = 1; x <= nx_; ++x)
        sat_[idx(x, y)] += sat_[idx(x - 1, y)] + sat_[idx(x, y - 1)] - sat_[idx(x - 1, y - 1)];
  }
  /// Cells in [x0, x1) x [y0, y1), already clipped to the layer.
  std::int32_t count(int x0, int x1, int y0, int y1) const {
    return sat_[idx(x1, y1)] - sat_[idx(x0, y1)] - sat_[idx(x1, y0)] + sat_[idx(x0, y0)];
  }

 private:
  std::size_t idx(int x, int y) const { return static_cast<std::size_t>(y) * (nx_ + 1) + x; }
  int nx_, ny_;
  std::vector<std::int32_t> sat_;
};

/// True when every segment from target t to the centre of any cell (x, y, layer) with x
/// in [x0, x1), y in [y0, y1) (volume-local indices; t too) touches a voxel that is not
/// seen-empty within the first slabs from t (see above). False says nothing.
inline bool tile_blocked(const DenseVolume& v, const Index3& t, int layer, int x0, int x1, int y0, int y1) {
  constexpr int kMaxSlab = 12, kMaxVoxels = 16;
  constexpr double kMargin = 1e-9;
  const int dlo[3] = {x0 - t.x(), y0 - t.y(), layer - t.z()}, dhi[3] = {x1 - 1 - t.x(), y1 - 1 - t.y(), layer - t.z()};
  // The axis with the largest |d_m| common to the whole tile (one sign throughout).
  int m = -1, reach = 0;
  for (int i = 0; i < 3; ++i) {
    const int r = dlo[i] > 0 ? dlo[i] : dhi[i] < 0 ? -dhi[i] : 0;
    if (r > reach) reach = r, m = i;
  }
  if (m < 0 || reach < 2) return false;
  const int sign = dlo[m] > 0 ? 1 : -1;
  const int j = (m + 1) % 3, k = (m + 2) % 3;
  // Extremes of d_j / |d_m| and d_k / |d_m| over the four corner cells.
  double rmin[2] = {1e300, 1e300}, rmax[2] = {-1e300, -1e300};
  for (int cx = 0; cx < 2; ++cx)
    for (int cy = 0; cy < 2; ++cy) {
      const int d[3] = {cx ? dhi[0] : dlo[0], cy ? dhi[1] : dlo[1], dlo[2]};
      const double am = std::abs(d[m]);
      const int ax[2] = {j, k};
      for (int q = 0; q < 2; ++q) {
        const double r = d[ax[q]] / am;
        rmin[q] = std::min(rmin[q], r);
        rmax[q] = std::max(rmax[q], r);
      }
    }
  const std::ptrdiff_t stride[3] = {1, v.dims.x(), static_cast<std::ptrdiff_t>(v.dims.x()) * v.dims.y()};
  const int slabs = std::min(kMaxSlab, reach - 1);
  for (int s = 1; s <= slabs; ++s) {
    int lo[2], hi[2];
    for (int q = 0; q < 2; ++q) {
      const double a = s - 0.5, b = s + 0.5;
      const double cmin = std::min(rmin[q] * a, rmin[q] * b), cmax = std::max(rmax[q] * a, rmax[q] * b);
      lo[q] = static_cast<int>(std::ceil(cmin - 0.5 - kMargin));
      hi[q] = static_cast<int>(std::floor(cmax + 0.5 + kMargin));
    }
    if ((hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) > kMaxVoxels) return false;  // wider still further out
    bool all = true;
    for (int a = lo[0]; a <= hi[0] && all; ++a)
      for (int b = lo[1]; b <= hi[1] && all; ++b) {
        int c[3];
        c[m] = t[m] + sign * s, c[j] = t[j] + a, c[k] = t[k] + b;
        // Outside the volume is unseen, hence blocking (no segment between voxels of the
        // volume goes there anyway).
        if (c[0] < 0 || c[1] < 0 || c[2] < 0 || c[0] >= v.dims.x() || c[1] >= v.dims.y() || c[2] >= v.dims.z()) continue;
        all = v.states[static_cast<std::size_t>(c[0] * stride[0] + c[1] * stride[1] + c[2] * stride[2])] !=
              VoxelState::empty;
      }
    if (all) return true;
  }
  return false;
}

}  // namespace vantage::planning::detail
