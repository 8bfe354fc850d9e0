#pragma once
// Rays that need no walk (integrate.cpp's second exact shortcut, after the box of
// covered_window.hpp): rays from points close together take nearly the same voxels, so
// the points' voxels are cut into S^3 cells, and for a cell C the question "is every
// voxel a walk from C can visit already marked?" is answered once, then reused by every
// ray starting in C.
//
// Why it is exact: a walk from point a (in voxel c) to the scanner's point b visits
// only voxels of the box [c, e] (covered_window.hpp) that the segment a-b meets; the
// floating-point walk can only misjudge which of two faces comes first when they are
// within rounding (~1e-12 voxel) of each other, so every voxel it visits lies within
// that distance of the segment. The segment lies in the cone K = hull(C, b). So the
// voxels of [c, e] that come within kEps = 1e-6 voxel of K hold every voxel visited by
// every ray from C; when they are all marked (in sets merged into the result), walking
// any such ray changes nothing. A voxel outside the window counts as unmarked.
//
// The cone's voxels are enumerated slab by slab along the axis of largest |c - e|: in
// the slab k <= x_m <= k + 1 the cone's parameter t spans an interval, and over it the
// other coordinates stay within the cone's cross-sections at the interval's ends (they
// are linear in t). Unmarked voxels in that rectangle then get the exact test.
//
// Thread-safety: one RayCones per worker (the memo is not shared); the window is read only.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "covered_window.hpp"

namespace vantage::mapping {

class RayCones {
 public:
  static constexpr double kEps = 1e-6;  ///< voxel units

  /// `b`: the scanner in voxel units (the walks' common end); `cells`: S, cells per
  /// voxel and axis, 1 .. 8.
  RayCones(const CoveredWindow& window, const Eigen::Vector3d& b, int cells)
      : w_(window), b_(b), s_(cells), slots_(kInitialSlots, kEmptySlot) {}

  /// True when no voxel a walk from `a` (voxel units, in voxel ca) to b can visit is
  /// unmarked: the walk may be skipped. Then `cell_lo` (when given) gets the low corner
  /// of a's cell (width cell_width()): every ray from a point in it is covered too.
  bool covered(const Eigen::Vector3d& a, const int ca[3], double* cell_lo = nullptr) {
    const int l[3] = {ca[0] - w_.origin().x(), ca[1] - w_.origin().y(), ca[2] - w_.origin().z()};
    if ((static_cast<unsigned>(l[0]) | static_cast<unsigned>(l[1]) | static_cast<unsigned>(l[2])) >=
        static_cast<unsigned>(CoveredWindow::kSize))
      return false;
    int sc[3];
    for (int i = 0; i < 3; ++i) sc[i] = std::clamp(static_cast<int>((a[i] - ca[i]) * s_), 0, s_ - 1);
    const std::uint32_t key = (((static_cast<std::uint32_t>(l[0]) << 12) | (static_cast<std::uint32_t>(l[1]) << 6) |
                                static_cast<std::uint32_t>(l[2]))
                               << 9) |
                              static_cast<std::uint32_t>((sc[0] * 8 + sc[1]) * 8 + sc[2]);
    const double w = 1.0 / s_;
    const Eigen::Vector3d lo(ca[0] + sc[0] * w, ca[1] + sc[1] * w, ca[2] + sc[2] * w);
    if (cell_lo)
      for (int i = 0; i < 3; ++i) cell_lo[i] = lo[i];
    if (key == last_key_) return last_ok_;  // rays come in scan order: neighbours share cells
    last_key_ = key;
    std::uint32_t& slot = find(key);
    if ((slot >> 1) == key + 1) return last_ok_ = slot & 1u;
    const bool ok = cone_marked(l, lo, w);
    slot = ((key + 1) << 1) | static_cast<std::uint32_t>(ok);
    if (2 * ++used_ > slots_.size()) rehash();
    return last_ok_ = ok;
  }

  /// The cells' width in voxels (1 / S, a power of two: cell corners are exact).
  double cell_width() const noexcept { return 1.0 / s_; }

 private:
  static constexpr std::size_t kInitialSlots = 4096;
  static constexpr std::uint32_t kEmptySlot = 0;

  // Narrows [t0, t1] to the t where the cone's extent on `axis`, [lo(t), hi(t)] with
  // lo(t) = b + t (clo - b) and hi(t) = b + t (clo + w - b), meets [v - kEps, v + 1 + kEps].
  void clip(int axis, double clo, double w, double v, double& t0, double& t1) const {
    const double b = b_[axis];
    auto at_most = [&](double slope, double rhs) {  // slope * t <= rhs
      if (slope > 0) t1 = std::min(t1, rhs / slope);
      else if (slope < 0) t0 = std::max(t0, rhs / slope);
      else if (rhs < 0) t1 = -1;
    };
    at_most(clo - b, v + 1 + kEps - b);          // lo(t) <= v + 1 + eps
    at_most(-(clo + w - b), -(v - kEps - b));    // hi(t) >= v - eps
  }

  bool touches(const int v[3], const Eigen::Vector3d& clo, double w) const {
    double t0 = 0, t1 = 1;
    for (int i = 0; i < 3 && t0 <= t1; ++i) clip(i, clo[i], w, v[i], t0, t1);
    return t0 <= t1;
  }

  // Every voxel of the box [c, e] within kEps of the cone hull(cell, b) is marked.
  // l: c in window coordinates; clo, w: the cell's low corner (voxel units) and width.
  bool cone_marked(const int l[3], const Eigen::Vector3d& clo, double w) const {
    const int e[3] = {w_.scanner().x(), w_.scanner().y(), w_.scanner().z()};
    const int o[3] = {w_.origin().x(), w_.origin().y(), w_.origin().z()};
    int m = 0;
    for (int i = 1; i < 3; ++i)
      if (std::abs(l[i] - e[i]) > std::abs(l[m] - e[m])) m = i;
    const int j = (m + 1) % 3, k = (m + 2) % 3;
    const int step = e[m] >= l[m] ? 1 : -1;
    for (int s = l[m];; s += step) {
      double t0 = 0, t1 = 1;
      clip(m, clo[m], w, s + o[m], t0, t1);
      if (t0 <= t1) {
        // The other two coordinates over [t0, t1], in window voxels, clamped to the box.
        int lo2[2], hi2[2];
        const int ax[2] = {j, k};
        for (int q = 0; q < 2; ++q) {
          const int i = ax[q];
          const double b = b_[i], p0 = clo[i] - b, p1 = clo[i] + w - b;
          const double lo = b + std::min(t0 * p0, t1 * p0) - kEps, hi = b + std::max(t0 * p1, t1 * p1) + kEps;
          lo2[q] = std::max(static_cast<int>(std::floor(lo)) - o[i], std::min(l[i], e[i]));
          hi2[q] = std::min(static_cast<int>(std::floor(hi)) - o[i], std::max(l[i], e[i]));
        }
        for (int y = lo2[0]; y <= hi2[0]; ++y)
          for (int z = lo2[1]; z <= hi2[1]; ++z) {
            int v[3];
            v[m] = s, v[j] = y, v[k] = z;
            if (w_.marked(v[0], v[1], v[2])) continue;  // the box lies in the window: l and e do
            const int g[3] = {v[0] + o[0], v[1] + o[1], v[2] + o[2]};
            if (touches(g, clo, w)) return false;
          }
      }
      if (s == e[m]) return true;
    }
  }

  std::uint32_t& find(std::uint32_t key) {
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t i = (key * 0x9E3779B1u) & mask;; i = (i + 1) & mask)
      if (slots_[i] == kEmptySlot || (slots_[i] >> 1) == key + 1) return slots_[i];
  }

  void rehash() {
    std::vector<std::uint32_t> old(2 * slots_.size(), kEmptySlot);
    old.swap(slots_);
    for (std::uint32_t v : old)
      if (v != kEmptySlot) find((v >> 1) - 1) = v;
  }

  const CoveredWindow& w_;
  Eigen::Vector3d b_;
  int s_;
  std::vector<std::uint32_t> slots_;  // (key + 1) << 1 | covered; 0 = empty
  std::size_t used_ = 0;
  std::uint32_t last_key_ = ~std::uint32_t{0};
  bool last_ok_ = false;
};

}  // namespace vantage::mapping
