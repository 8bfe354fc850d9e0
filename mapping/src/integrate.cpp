// Scan integration (seed section 5) with the voxel traversal of Amanatides & Woo (1987).
#include "vantage/mapping/integrate.hpp"

#include <openvdb/tools/Prune.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>

#include "covered_window.hpp"
#include "ray_cones.hpp"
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

// The scanner's end of every ray of a scan, in voxel units, and its voxel: computed once
// per scan rather than once per ray.
struct RayTarget {
  Eigen::Vector3d b;
  int cb[3];
  RayTarget(const Eigen::Vector3d& origin, double inv_size)
      : b(origin * inv_size), cb{floor_int(b.x()), floor_int(b.y()), floor_int(b.z())} {}
};

// Amanatides-Woo traversal from voxel-unit point `a` (in voxel ca = floor(a)) to
// `to.b`, visiting every voxel from floor(a) to floor(b) inclusive. Each axis takes
// exactly |floor(b) - floor(a)| steps (an axis with none left never wins), so rounding
// can never overshoot the end voxel, and every voxel visited lies in the box between the
// two (each axis moves monotonically: covered_window.hpp relies on it).
// visit(x, y, z, axis): the voxel, and the axis just stepped along (-1 for the first);
// the serial and the parallel integration share this walk, so they visit the same
// voxels. The state is kept per axis in scalars (not arrays indexed by the axis), which
// keeps it in registers: this loop is most of an integration's time.
template <class Visit>
[[gnu::always_inline]] inline void walk(const Eigen::Vector3d& a, const int ca[3], const RayTarget& to, Visit&& visit) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  struct Axis {
    int c, step, left;
    double t_max, t_delta;
    Axis(double from, int c_from, double to, int c_to) {
      c = c_from;
      const double d = to - from;
      step = d > 0 ? 1 : -1;
      left = std::abs(c_to - c);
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
  visit(ca[0], ca[1], ca[2], -1);
  Axis x(a.x(), ca[0], to.b.x(), to.cb[0]), y(a.y(), ca[1], to.b.y(), to.cb[1]), z(a.z(), ca[2], to.b.z(), to.cb[2]);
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
// (visit_empty, a walk visitor) unless skip(a, ca) says its marks are already made, the
// point's voxel occupied (mark_occupied).
template <class Skip, class VisitEmpty, class MarkOccupied>
[[gnu::always_inline]] inline void integrate_point(const Eigen::Vector3d& p, const Eigen::Vector3d& origin,
                                                   const RayTarget& target, double inv_size, double max_range,
                                                   IntegrateStats& stats, Skip&& skip, VisitEmpty&& visit_empty,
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
  const Eigen::Vector3d a = end * inv_size;
  const int ca[3] = {floor_int(a.x()), floor_int(a.y()), floor_int(a.z())};
  if (!skip(a, ca)) walk(a, ca, target, visit_empty);
  // A hit's voxel is the walk's first (end == p, so a == p * inv_size).
  if (hit) mark_occupied(openvdb::Coord(ca[0], ca[1], ca[2]));
}

// Walk visitor for the parallel integration: sets the voxel's "empty" bit in its 8^3
// block, keeping the block's words and the voxel's offset in it across steps and looking
// the block up only when the walk leaves it (a ray crosses a block in several steps).
struct BlockMarker {
  explicit BlockMarker(VoxelBlocks& b) : blocks(b) {}
  VoxelBlocks& blocks;
  std::int32_t block = -1;  // the block of the last voxel marked (kept across rays)
  std::uint64_t* words = nullptr;  // its empty words
  int origin[3] = {0, 0, 0};
  // The walk's first voxel (the point's, when it is a hit) and its bit, for the occupied
  // mark without a second look-up; first_block < 0 when the point's ray was not walked.
  openvdb::Coord first;
  std::int32_t first_block = -1;
  unsigned first_bit = 0;
  [[gnu::always_inline]] void operator()(int x, int y, int z, int axis) {
    if (axis < 0) {
      // Rays come in scan order, so neighbours mostly start in the same block. The
      // words are fetched again per ray: adding a block may have moved them.
      if ((x & ~7) != origin[0] || (y & ~7) != origin[1] || (z & ~7) != origin[2] || block < 0) {
        origin[0] = x & ~7, origin[1] = y & ~7, origin[2] = z & ~7;
        block = blocks.find_or_add(openvdb::Coord(origin[0], origin[1], origin[2]));
      }
      words = blocks.empty_words(block);
      first = openvdb::Coord(x, y, z);
      first_block = block;
      first_bit = VoxelBlocks::offset(x, y, z);
      words[first_bit >> 6] |= std::uint64_t{1} << (first_bit & 63);
      return;
    }
    const int c[3] = {x, y, z};
    if ((c[axis] & ~7) != origin[axis]) {  // the step left the block
      origin[axis] = c[axis] & ~7;
      block = blocks.find_or_add(openvdb::Coord(origin[0], origin[1], origin[2]));
      words = blocks.empty_words(block);
    }
    const unsigned n = VoxelBlocks::offset(x, y, z);
    words[n >> 6] |= std::uint64_t{1} << (n & 63);
  }
  [[gnu::always_inline]] void mark_occupied(const openvdb::Coord& c) {
    if (first_block >= 0 && c == first) {
      blocks.mark_occupied(first_block, first_bit);
    } else {  // not walked (or cut at max range): the block of the last ray, mostly
      if ((c.x() & ~7) != origin[0] || (c.y() & ~7) != origin[1] || (c.z() & ~7) != origin[2] || block < 0) {
        origin[0] = c.x() & ~7, origin[1] = c.y() & ~7, origin[2] = c.z() & ~7;
        block = blocks.find_or_add(openvdb::Coord(origin[0], origin[1], origin[2]));
      }
      blocks.mark_occupied(block, VoxelBlocks::offset(c.x(), c.y(), c.z()));
    }
  }
};

template <class Acc>
void mark_max(Acc& acc, const openvdb::Coord& c, int state) {
  int v = 0;
  if (!acc.probeValue(c, v) || v < state) acc.setValueOn(c, state);
}

// Sets kept between integrations (take_blocks, give_blocks).
std::mutex blocks_pool_mutex;
std::vector<VoxelBlocks> blocks_pool;

VoxelBlocks take_blocks(const openvdb::Coord& centre) {
  {
    std::lock_guard<std::mutex> lock(blocks_pool_mutex);
    if (!blocks_pool.empty()) {
      VoxelBlocks b = std::move(blocks_pool.back());
      blocks_pool.pop_back();
      b.reset(centre);
      return b;
    }
  }
  return VoxelBlocks(centre);
}

void give_blocks(VoxelBlocks&& b) {
  std::lock_guard<std::mutex> lock(blocks_pool_mutex);
  // Small sets only (a large scan's may hold megabytes): a few workers' worth.
  if (b.capacity() <= 4096 && blocks_pool.size() < 16) blocks_pool.push_back(std::move(b));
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
  const RayTarget target(origin, inv);
  for (std::size_t i = 0; i < points.size(); ++i)
    integrate_point(
        point_of(points, i), origin, target, inv, config.max_range, stats,
        [](const Eigen::Vector3d&, const int*) { return false; },
        [&](int x, int y, int z, int) { mark_max(acc, to_coord(openvdb::Coord(x, y, z)), kEmpty); },
        [&](const openvdb::Coord& c) { mark_max(acc, to_coord(c), kOccupied); });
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
  const double inv = 1.0 / grid.voxel_size();
  const RayTarget target(origin, inv);
  const openvdb::Coord scanner_voxel(target.cb[0], target.cb[1], target.cb[2]);
  // The sets' storage is reused across calls (a pool; a fresh 70 KB set per worker and
  // call cost page faults comparable to a small scan's rays).
  tbb::enumerable_thread_specific<Local> locals([&] { return Local{take_blocks(scanner_voxel), {}}; });
  struct GiveBack {
    tbb::enumerable_thread_specific<Local>& locals;
    ~GiveBack() {
      for (Local& l : locals) give_blocks(std::move(l.blocks));
    }
  } give_back{locals};
  std::atomic<bool> stop{false};
  // Two passes over the points. The first walks every kPilot-th ray in full; its marks
  // around the scanner, where all rays converge, make a CoveredWindow. The second skips
  // the rays whose every voxel is already marked: those whose box towards the scanner is
  // (covered_window.hpp), and those starting in a cell of points whose cone is
  // (ray_cones.hpp). Both are exact: a skipped ray's marks would change nothing.
  constexpr std::size_t kPilot = 16;
  // One task's points [r.begin(), r.end()) of a pass.
  auto run = [&](const tbb::blocked_range<std::size_t>& r, auto&& point_index, auto&& skip) {
    if (stop.load(std::memory_order_relaxed)) return;
    if (cancelled && cancelled()) {
      stop = true;
      return;
    }
    Local& l = locals.local();
    BlockMarker marker(l.blocks);
    auto&& skip_here = skip();
    // Local copies: the marks are stores through pointers, which the compiler cannot
    // tell apart from these, so it would load them again for every point.
    const float *px = points.x.data(), *py = points.y.data(), *pz = points.z.data();
    const Eigen::Vector3d o = origin;
    const RayTarget to = target;
    const double inv_size = inv, range = config.max_range;
    IntegrateStats st;
    // The box (voxel units, [lo, hi) per axis) of the last skip: a point in it needs
    // nothing more (see skip's contract below), so most points cost a few compares.
    constexpr double inf = std::numeric_limits<double>::infinity();
    double lo[3] = {inf, inf, inf}, hi[3] = {-inf, -inf, -inf};
    auto skip_boxed = [&](const Eigen::Vector3d& a, const int* ca) { return skip_here(a, ca, lo, hi); };
    for (std::size_t k = r.begin(); k != r.end(); ++k) {
      const std::size_t i = point_index(k);
      if (range == 0) {
        // The same a as integrate_point's (end == p when the range is unlimited). A NaN
        // fails every compare, so non-finite points take the full path.
        const Eigen::Vector3d a = Eigen::Vector3d(px[i], py[i], pz[i]) * inv_size;
        if ((a.x() >= lo[0]) & (a.x() < hi[0]) & (a.y() >= lo[1]) & (a.y() < hi[1]) & (a.z() >= lo[2]) &
            (a.z() < hi[2])) {
          ++st.points;
          continue;
        }
      }
      marker.first_block = -1;
      integrate_point(Eigen::Vector3d(px[i], py[i], pz[i]), o, to, inv_size, range, st, skip_boxed, marker,
                      [&](const openvdb::Coord& c) { marker.mark_occupied(c); });
    }
    l.stats.points += st.points;
    l.stats.truncated += st.truncated;
    l.stats.skipped += st.skipped;
  };
  auto pass = [&](std::size_t n, auto&& point_index, auto&& skip) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, config.grain),
                      [&](const tbb::blocked_range<std::size_t>& r) { run(r, point_index, skip); });
  };
  const std::size_t n = points.size(), pilots = (n + kPilot - 1) / kPilot;
  // A small pilot (a few hundred rays), split, would wait for a second worker to wake
  // up: this thread walks it in one piece (a grain at a time, so cancellation is still
  // polled) while another worker, if one is free, makes its own set, so that pass 2
  // starts on warm workers. (parallel_invoke spawns its first function and runs the
  // last one on this thread.) A large one is split as pass 2 is.
  auto pilot_index = [](std::size_t k) { return k * kPilot; };
  // skip(a, ca, lo, hi): true when the ray from a (in voxel ca) needs no walk. It may then
  // set the box [lo, hi) (voxel units) to one inside voxel ca every point of which needs
  // no walk either: such a point's occupied voxel is ca too, already marked, so the
  // point may be passed over whole (used when the range is unlimited, so that end == p).
  auto no_skip = [] { return [](const Eigen::Vector3d&, const int*, double*, double*) { return false; }; };
  if (pilots <= 4 * config.grain)
    tbb::parallel_invoke([&] { locals.local(); },
                         [&] {
                           for (std::size_t b = 0; b < pilots && !stop; b += config.grain)
                             run(tbb::blocked_range<std::size_t>(b, std::min(pilots, b + config.grain)), pilot_index, no_skip);
                         });
  else
    pass(pilots, pilot_index, no_skip);
  if (!stop) {
    CoveredWindow window(VoxelBlocks::core_origin_for(scanner_voxel), scanner_voxel);
    // (A set that took no points, e.g. one only warmed up during the pilot, is empty.)
    auto took_points = [](const Local& l) { return l.stats.points + l.stats.skipped > 0; };
    for (const Local& l : locals)
      if (took_points(l)) window.add(l.blocks);
    window.close();
    // Cells per voxel and axis for the cones: surfaces are 2-D, so cells hold about
    // rays per occupied voxel / S^2, and a cone (tens of ns) pays only when its cell
    // holds tens of rays: at fewer, walking them is cheaper (measured on
    // spherical_scan.graph: 0.25 m 5.0x -> 6.4-7.0x OctoMap on 1 thread without cones,
    // 1 m about 9 % faster at S = 2 than at S = 8, the old threshold of 3 rays).
    const double per_voxel = window.occupied_voxels() ? double(kPilot) * double(pilots) / double(window.occupied_voxels()) : 0;
    int cells = 0;
    for (int s = 8; s >= 1 && cells == 0; s /= 2)
      if (per_voxel >= 40.0 * s * s) cells = s;
    tbb::enumerable_thread_specific<std::optional<RayCones>> cones;
    // Meanwhile, the grid's nodes for the blocks marked so far (every one of them ends
    // up in the grid) are made on another worker: on a fresh grid, OpenVDB's internal
    // nodes (32^3 and 16^3 children each, all initialised) are a fixed cost as large as
    // the rays of a small scan. Leaves are made inactive: states do not change yet.
    std::vector<openvdb::Coord> leaves;
    for (const Local& l : locals)
      if (took_points(l)) l.blocks.marked_origins(leaves);
    tbb::parallel_invoke(
        [&] {
          pass(
              // Point k of this pass: the k-th index that is not a multiple of kPilot.
              n - pilots, [](std::size_t k) { return k + k / (kPilot - 1) + 1; },
              [&] {
                std::optional<RayCones>& c = cones.local();
                if (!c && cells > 0) c.emplace(window, target.b, cells);
                return [&window, cone = c ? &*c : nullptr](const Eigen::Vector3d& a, const int* ca, double* lo,
                                                            double* hi) {
                  // The window's test holds for the whole voxel ca, a cone's for a's cell.
                  if (window.ok(ca[0], ca[1], ca[2])) {
                    for (int q = 0; q < 3; ++q) lo[q] = ca[q], hi[q] = ca[q] + 1.0;
                    return true;
                  }
                  double cell[3];
                  if (cone && cone->covered(a, ca, cell)) {
                    const double w = cone->cell_width();
                    for (int q = 0; q < 3; ++q) lo[q] = cell[q], hi[q] = cell[q] + w;
                    return true;
                  }
                  return false;
                };
              });
        },
        [&] {
          Accessor acc(grid.impl().grid->tree());
          for (const openvdb::Coord& o : leaves) acc.touchLeaf(to_coord(o));
        });
  }
  if (stop) {
    openvdb::tools::pruneInactive(grid.impl().grid->tree());  // drop the inactive leaves made above
    throw Error(ErrorKind::Cancelled, "scan integration cancelled");
  }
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
  if (base) base->blocks.write_max(grid.impl().grid->tree(), kIndexOffset);
  return stats;
}

}  // namespace vantage::mapping
