// Scan integration (seed section 5) with the voxel traversal of Amanatides & Woo (1987).
#include "vantage/mapping/integrate.hpp"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <limits>

#include "vantage/engine/error.hpp"
#include "vdb_impl.hpp"
#include "voxel_blocks.hpp"

namespace vantage::mapping {

void IntegrateConfig::validate() const {
  if (!(max_range >= 0) || !std::isfinite(max_range))
    throw bad_input("IntegrateConfig.max_range must be >= 0 metres (0 = unlimited)");
  if (grain == 0) throw bad_input("IntegrateConfig.grain must be > 0");
}

namespace {

constexpr int kEmpty = static_cast<int>(VoxelState::empty);
constexpr int kOccupied = static_cast<int>(VoxelState::occupied);

// floor() to int, the same value as static_cast<int>(std::floor(x)) for every finite x
// in int range, without the libm call (a few per ray, which matters for short rays).
inline int floor_int(double x) {
  const int i = static_cast<int>(x);
  return i - (x < i);
}

// Amanatides-Woo traversal from voxel-unit point `a` to `b`, visiting every voxel from
// floor(a) to floor(b) inclusive. Each axis takes exactly |floor(b) - floor(a)| steps
// (an axis with none left never wins), so rounding can never overshoot the end voxel.
// visit(x, y, z, axis): the voxel, and the axis just stepped along (-1 for the first);
// the serial and the parallel integration share this walk, so they visit the same
// voxels. The state is kept per axis in scalars (not arrays indexed by the axis), which
// keeps it in registers: this loop is most of an integration's time.
template <class Visit>
void walk(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Visit&& visit) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  struct Axis {
    int c, step, left;
    double t_max, t_delta;
    Axis(double from, double to) {
      c = floor_int(from);
      const double d = to - from;
      step = d > 0 ? 1 : -1;
      left = std::abs(floor_int(to) - c);
      if (left == 0) {
        t_max = t_delta = inf;
        return;
      }
      t_delta = 1.0 / std::abs(d);
      t_max = (d > 0 ? (c + 1 - from) : (from - c)) * t_delta;
    }
    void advance() {
      c += step;
      if (--left == 0)
        t_max = inf;
      else
        t_max += t_delta;
    }
  };
  Axis x(a.x(), b.x()), y(a.y(), b.y()), z(a.z(), b.z());
  visit(x.c, y.c, z.c, -1);
  for (int n = x.left + y.left + z.left; n > 0; --n) {
    if (x.t_max < y.t_max && x.t_max < z.t_max) {
      x.advance();
      visit(x.c, y.c, z.c, 0);
    } else if (!(x.t_max < y.t_max) && y.t_max < z.t_max) {
      y.advance();
      visit(x.c, y.c, z.c, 1);
    } else {
      z.advance();
      visit(x.c, y.c, z.c, 2);
    }
  }
}

// One point: the ray back to the scanner (possibly cut at max_range) marks empty
// (visit_empty, a walk visitor), the point's voxel occupied (mark_occupied).
template <class VisitEmpty, class MarkOccupied>
void integrate_point(const Eigen::Vector3d& p, const Eigen::Vector3d& origin, double inv_size,
                     double max_range, IntegrateStats& stats, VisitEmpty&& visit_empty,
                     MarkOccupied&& mark_occupied) {
  if (!p.allFinite()) {
    ++stats.skipped;
    return;
  }
  ++stats.points;
  Eigen::Vector3d end = p;
  bool hit = true;
  const double r = max_range > 0 ? (p - origin).norm() : 0;  // no square root when unlimited
  if (max_range > 0 && r > max_range) {
    end = origin + (p - origin) * (max_range / r);
    hit = false;
    ++stats.truncated;
  }
  walk(end * inv_size, origin * inv_size, visit_empty);
  if (hit) {
    const Eigen::Vector3d s = p * inv_size;
    mark_occupied(openvdb::Coord(floor_int(s.x()), floor_int(s.y()), floor_int(s.z())));
  }
}

// Walk visitor for the parallel integration: sets the voxel's "empty" bit in its 8^3
// block, keeping the block's words and the voxel's offset in it across steps and looking
// the block up only when the walk leaves it (a ray crosses a block in several steps).
struct BlockMarker {
  explicit BlockMarker(VoxelBlocks& b) : blocks(b) {}
  VoxelBlocks& blocks;
  std::uint64_t* words = nullptr;
  int origin[3] = {0, 0, 0};
  // The walk's first voxel (the point's, when it is a hit): block and bit, for the
  // occupied mark without a second look-up.
  openvdb::Coord first;
  std::int32_t first_block = -1;
  unsigned first_bit = 0;
  void operator()(int x, int y, int z, int axis) {
    const int c[3] = {x, y, z};
    if (axis < 0 || (c[axis] & ~7) != origin[axis]) {
      for (int i = 0; i < 3; ++i) origin[i] = c[i] & ~7;
      words = blocks.empty_words(openvdb::Coord(origin[0], origin[1], origin[2]));
    }
    const unsigned n = (static_cast<unsigned>(x & 7) << 6) | (static_cast<unsigned>(y & 7) << 3) |
                       static_cast<unsigned>(z & 7);
    words[n >> 6] |= std::uint64_t{1} << (n & 63);
    if (axis < 0) {
      first = openvdb::Coord(x, y, z);
      first_block = blocks.last_block();
      first_bit = n;
    }
  }
  void mark_occupied(const openvdb::Coord& c) {
    if (c == first)
      blocks.mark_occupied(first_block, first_bit);
    else
      blocks.mark(c, true);
  }
};

template <class Acc>
void mark_max(Acc& acc, const openvdb::Coord& c, int state) {
  int v = 0;
  if (!acc.probeValue(c, v) || v < state) acc.setValueOn(c, state);
}

Eigen::Vector3d point_of(const PointCloud& pc, std::size_t i) {
  return {pc.x[i], pc.y[i], pc.z[i]};
}

}  // namespace

IntegrateStats integrate_scan_serial(VoxelGrid& grid, const PointCloud& points,
                                     const Eigen::Vector3d& origin, const IntegrateConfig& config) {
  config.validate();
  IntegrateStats stats;
  Accessor acc(grid.impl().grid->tree());
  const double inv = 1.0 / grid.voxel_size();
  for (std::size_t i = 0; i < points.size(); ++i)
    integrate_point(
        point_of(points, i), origin, inv, config.max_range, stats,
        [&](int x, int y, int z, int) { mark_max(acc, openvdb::Coord(x, y, z), kEmpty); },
        [&](const openvdb::Coord& c) { mark_max(acc, c, kOccupied); });
  return stats;
}

IntegrateStats integrate_scan(VoxelGrid& grid, const PointCloud& points,
                              const Eigen::Vector3d& origin, const IntegrateConfig& config,
                              const std::function<bool()>& cancelled) {
  config.validate();
  // Rays of one scan share most of their voxels (all of them converge on the scanner),
  // so, as OctoMap does with its key sets, each worker first collects the distinct
  // voxels it marks, and the grid is written once per distinct voxel. The sets are
  // bitmasks per 8^3 block (VoxelBlocks), cheap to set and to OR together. Marks are
  // combined with max, which is order-independent, so the result equals the serial
  // reference exactly whatever the split between workers.
  struct Local {
    VoxelBlocks blocks;
    IntegrateStats stats;
  };
  tbb::enumerable_thread_specific<Local> locals;
  std::atomic<bool> stop{false};
  const double inv = 1.0 / grid.voxel_size();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), config.grain),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      if (stop.load(std::memory_order_relaxed)) return;
                      if (cancelled && cancelled()) {
                        stop = true;
                        return;
                      }
                      Local& l = locals.local();
                      BlockMarker marker(l.blocks);
                      for (std::size_t i = r.begin(); i != r.end(); ++i)
                        integrate_point(point_of(points, i), origin, inv, config.max_range, l.stats, marker,
                                        [&](const openvdb::Coord& c) { marker.mark_occupied(c); });
                    });
  if (stop) throw Error(ErrorKind::Cancelled, "scan integration cancelled");
  IntegrateStats stats;
  Local* base = nullptr;
  for (Local& l : locals)
    if (!base || l.blocks.size() > base->blocks.size()) base = &l;
  for (Local& l : locals) {
    if (&l != base) base->blocks.merge(l.blocks);
    stats.points += l.stats.points;
    stats.truncated += l.stats.truncated;
    stats.skipped += l.stats.skipped;
  }
  if (base) base->blocks.write_max(grid.impl().grid->tree());
  return stats;
}

}  // namespace vantage::mapping
