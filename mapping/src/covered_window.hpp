#pragma once
// Where the rest of a ray is already marked (integrate.cpp's exact early stop).
//
// Why it is exact: the walk from a point's voxel c to the scanner's voxel e moves each
// axis monotonically from c towards e, so every voxel it still visits lies in the
// axis-aligned box [c, e]. When every voxel of that box is already marked (seen-empty or
// seen-occupied) in a set that is merged into the result, the remaining "empty" marks
// change nothing: the merge is a union and occupied wins over empty. So a walk may stop
// at any voxel whose box is fully marked, and the grid comes out the same.
//
// The window: the 64^3 voxels of VoxelBlocks' dense core (the scanner's voxel e inside
// it); row (x, y) is one word, bit z. add() ORs the marks of a VoxelBlocks set
// in, close() turns marks into "box fully marked" bits by the recursion
//   ok(v) = marked(v) and ok(v one step towards e along each axis where v differs from e)
// (the box [v, e] is v plus the boxes of those neighbours), rows at a time: x and y in
// order of distance from e, z as the run of ones through e's bit in the row's word.
#include <openvdb/openvdb.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "voxel_blocks.hpp"

namespace vantage::mapping {

class CoveredWindow {
 public:
  static constexpr int kSize = 8 * VoxelBlocks::kCore;
  static_assert(kSize <= 64, "rows are 64-bit words");

  CoveredWindow(const openvdb::Coord& core_origin, const openvdb::Coord& scanner_voxel)
      : lo_(core_origin),
        e_(scanner_voxel.x() - lo_.x(), scanner_voxel.y() - lo_.y(), scanner_voxel.z() - lo_.z()),
        rows_(static_cast<std::size_t>(kSize) * kSize, 0) {}

  /// The window's first voxel and the scanner's voxel in window coordinates.
  const openvdb::Coord& origin() const noexcept { return lo_; }
  const openvdb::Coord& scanner() const noexcept { return e_; }
  /// Distinct seen-occupied voxels added (the pilot's hits: cones use it to size cells).
  std::uint64_t occupied_voxels() const noexcept { return occupied_; }

  /// ORs the voxels marked in the core of `blocks` (empty or occupied) into the window.
  void add(const VoxelBlocks& blocks) {
    for (int k = 0; k < VoxelBlocks::kCoreBlocks; ++k) {
      const VoxelBlocks::Block& b = blocks.blocks()[static_cast<std::size_t>(k)];
      const int bx = 8 * (k / (VoxelBlocks::kCore * VoxelBlocks::kCore)), by = 8 * (k / VoxelBlocks::kCore % VoxelBlocks::kCore),
                bz = 8 * (k % VoxelBlocks::kCore);
      for (int ix = 0; ix < 8; ++ix) {
        // Block bit n = x << 6 | y << 3 | z: word ix holds (y, z), byte iy the 8 z bits.
        const std::uint64_t word = b.empty[ix] | b.occupied[ix];
        if (b.occupied[ix]) occupied_ += static_cast<std::uint64_t>(__builtin_popcountll(b.occupied[ix]));
        if (word == 0) continue;
        for (int iy = 0; iy < 8; ++iy) row(bx + ix, by + iy) |= ((word >> (8 * iy)) & 0xFF) << bz;
        lo_x_ = std::min(lo_x_, bx + ix), hi_x_ = std::max(hi_x_, bx + ix);
        lo_y_ = std::min(lo_y_, by), hi_y_ = std::max(hi_y_, by + 7);
      }
    }
  }

  /// Marks -> "box [v, e] fully marked" (the marks stay readable: marked()). Call once,
  /// after every add(). (Sets from different workers may share voxels, so occupied
  /// counts may count a voxel twice: they are an estimate.)
  void close() {
    marks_ = rows_;
    const int ex = e_.x(), ey = e_.y(), ez = e_.z();
    // Only the rows of the box of marked rows (it holds e) can come out non-zero: a
    // row outside it has no marks, and the recursion reaches out from e.
    for (int sx : {1, -1})
      for (int lx = sx > 0 ? ex : ex - 1; lx >= lo_x_ && lx <= hi_x_; lx += sx)
        for (int sy : {1, -1})
          for (int ly = sy > 0 ? ey : ey - 1; ly >= lo_y_ && ly <= hi_y_; ly += sy) {
            std::uint64_t m = row(lx, ly);
            if (lx != ex) m &= row(lx - sx, ly);
            if (ly != ey) m &= row(lx, ly - sy);
            row(lx, ly) = runs_through(m, ez);
          }
  }

  /// Window voxel (lx, ly, lz) (each in [0, kSize)) is marked.
  bool marked(int lx, int ly, int lz) const {
    return (marks_[static_cast<std::size_t>(lx) * kSize + ly] >> lz) & 1u;
  }

  /// Voxel (x, y, z) lies in the window and its box towards e is fully marked.
  bool ok(int x, int y, int z) const {
    const auto lx = static_cast<unsigned>(x - lo_.x()), ly = static_cast<unsigned>(y - lo_.y()),
               lz = static_cast<unsigned>(z - lo_.z());
    return (lx | ly | lz) < static_cast<unsigned>(kSize) && ((rows_[lx * kSize + ly] >> lz) & 1u);
  }

 private:
  std::uint64_t& row(int lx, int ly) { return rows_[static_cast<std::size_t>(lx) * kSize + ly]; }

  // The ones of m connected to bit b along the row (both ways): the z recursion.
  static std::uint64_t runs_through(std::uint64_t m, int b) {
    const std::uint64_t up = m >> b;
    const std::uint64_t up_run = (up & ~(up + 1)) << b;  // the trailing ones of `up`
    const std::uint64_t low_mask = b == 63 ? ~std::uint64_t{0} : (std::uint64_t{2} << b) - 1;  // bits 0 .. b
    const std::uint64_t holes = ~m & low_mask;
    if (holes == 0) return up_run | low_mask;
    const int h = 63 - __builtin_clzll(holes);  // the highest hole at or below b
    return up_run | (h == 63 ? 0 : low_mask & ~((std::uint64_t{2} << h) - 1));
  }

  openvdb::Coord lo_, e_;
  int lo_x_ = e_.x(), hi_x_ = e_.x(), lo_y_ = e_.y(), hi_y_ = e_.y();  // the box of marked rows, and e
  std::vector<std::uint64_t> rows_, marks_;
  std::uint64_t occupied_ = 0;
};

}  // namespace vantage::mapping
