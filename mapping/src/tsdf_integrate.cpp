// Scan integration into the TSDF (tsdf.hpp): Curless & Levoy's (1996) cumulative
// weighted average along each ray, within +-T of the measured point. Rays are walked
// with the voxel traversal of Amanatides & Woo (Eurographics 1987).
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "tsdf_impl.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::mapping {

std::vector<Eigen::Vector3f> estimate_normals_impl(const PointCloud& points, const Eigen::Vector3d& origin,
                                                   double cell, bool parallel);

namespace {

// x in fixed point, rounded half away from zero (as llround, without the libm call).
inline std::int64_t round_fixed(double x) {
  const double v = x * kFixedScale;
  return static_cast<std::int64_t>(v < 0 ? v - 0.5 : v + 0.5);
}

inline int floor_int(double x) {
  const int i = static_cast<int>(x);
  return i - (x < i);
}

// The sums of one batch, per 8^3 block, in an open-addressing hash table. Blocks are
// heap-allocated so that a cached block pointer stays valid while blocks are added (a
// ray's consecutive voxels mostly share a block), and kept for the next batch by
// clear(): fresh memory costs a page fault per 4 KB on first touch, more than the sums.
class BlockSums {
 public:
  BlockSums() : slots_(256, -1) {}

  TsdfBlock& block(const openvdb::Coord& origin) {
    if (last_ && last_->origin == origin) return *last_;
    last_ = &at(static_cast<std::size_t>(find_or_add(origin)));
    return *last_;
  }
  std::size_t size() const noexcept { return used_; }
  TsdfBlock& at(std::size_t k) noexcept { return *blocks_[k]; }

  // this += other (integer sums: exact, in any order).
  void merge(BlockSums& other) {
    for (std::size_t k = 0; k < other.used_; ++k) {
      const TsdfBlock& ob = other.at(k);
      TsdfBlock& b = block(ob.origin);
      for (int n = 0; n < 512; ++n) {
        b.w[n] += ob.w[n];
        b.wd[n] += ob.wd[n];
      }
    }
  }
  // Empty again, keeping the blocks' memory.
  void clear() {
    used_ = 0;
    last_ = nullptr;
    std::fill(slots_.begin(), slots_.end(), -1);
  }

 private:
  static std::size_t hash(const openvdb::Coord& o) {
    const std::uint64_t h =
        (static_cast<std::uint64_t>(static_cast<std::uint32_t>(o.x())) * 0x9E3779B97F4A7C15ull) ^
        (static_cast<std::uint64_t>(static_cast<std::uint32_t>(o.y())) * 0xC2B2AE3D27D4EB4Full) ^
        (static_cast<std::uint64_t>(static_cast<std::uint32_t>(o.z())) * 0x165667B19E3779F9ull);
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
  std::int32_t find_or_add(const openvdb::Coord& o) {
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t i = hash(o) & mask;; i = (i + 1) & mask) {
      const std::int32_t k = slots_[i];
      if (k < 0) break;
      if (blocks_[static_cast<std::size_t>(k)]->origin == o) return k;
    }
    if (2 * (used_ + 1) > slots_.size()) {
      slots_.assign(2 * slots_.size(), -1);
      for (std::size_t k = 0; k < used_; ++k) insert_slot(blocks_[k]->origin, static_cast<std::int32_t>(k));
    }
    if (used_ == blocks_.size()) {
      blocks_.push_back(std::make_unique<TsdfBlock>());
    } else {
      TsdfBlock& b = *blocks_[used_];
      std::fill(std::begin(b.w), std::end(b.w), 0);
      std::fill(std::begin(b.wd), std::end(b.wd), 0);
    }
    const auto k = static_cast<std::int32_t>(used_++);
    blocks_[static_cast<std::size_t>(k)]->origin = o;
    insert_slot(o, k);
    return k;
  }
  void insert_slot(const openvdb::Coord& o, std::int32_t k) {
    const std::size_t mask = slots_.size() - 1;
    std::size_t i = hash(o) & mask;
    while (slots_[i] >= 0) i = (i + 1) & mask;
    slots_[i] = k;
  }

  std::vector<std::unique_ptr<TsdfBlock>> blocks_;
  std::size_t used_ = 0;
  std::vector<std::int32_t> slots_;
  TsdfBlock* last_ = nullptr;
};

// Per-thread sums, kept by the volume between integrate() calls (a job integrates a
// scan chunk by chunk: fresh blocks for every chunk would cost a page fault per 4 KB).
struct Local {
  BlockSums sums;
  std::uint64_t points = 0, skipped = 0;
};

}  // namespace

struct TsdfScratch {
  tbb::enumerable_thread_specific<Local> locals;
};
void TsdfScratchDeleter::operator()(TsdfScratch* s) const noexcept { delete s; }

namespace {

// What every point's walk needs.
struct Setup {
  Eigen::Vector3d origin;
  double s = 0, inv_s = 0, T = 0, inv_T = 0;
  double min_range = 0, max_range = 0, range_ref = 0;
  bool dropoff = true, angle_weight = true, plane_distance = true;
  double unknown_weight = 0.1;
  const std::vector<Eigen::Vector3f>* normals = nullptr;  // null: none known
};

// Amanatides-Woo traversal from voxel-unit point a to b, visiting floor(a) .. floor(b)
// inclusive; each axis takes exactly |floor(b) - floor(a)| steps, so rounding never
// overshoots the end voxel.
template <class Visit>
void walk(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Visit&& visit) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  int c[3], step[3], left[3];
  double t_max[3], t_delta[3];
  for (int i = 0; i < 3; ++i) {
    c[i] = floor_int(a[i]);
    const double d = b[i] - a[i];
    step[i] = d > 0 ? 1 : -1;
    left[i] = std::abs(floor_int(b[i]) - c[i]);
    if (left[i] == 0) {
      t_max[i] = t_delta[i] = inf;
      continue;
    }
    t_delta[i] = 1.0 / std::abs(d);
    t_max[i] = (d > 0 ? (c[i] + 1 - a[i]) : (a[i] - c[i])) * t_delta[i];
  }
  visit(c[0], c[1], c[2]);
  for (int n = left[0] + left[1] + left[2]; n > 0; --n) {
    const int i = t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2) : (t_max[1] < t_max[2] ? 1 : 2);
    c[i] += step[i];
    t_max[i] = --left[i] == 0 ? inf : t_max[i] + t_delta[i];
    visit(c[0], c[1], c[2]);
  }
}

// One point's samples into `sums`. Returns false when the point is skipped.
bool integrate_point(const Setup& st, const PointCloud& pc, std::size_t i, BlockSums& sums) {
  const Eigen::Vector3d p(pc.x[i], pc.y[i], pc.z[i]);
  if (!p.allFinite()) return false;
  const Eigen::Vector3d ray = p - st.origin;
  const double r = ray.norm();
  if (!(r > 0) || r < st.min_range || (st.max_range > 0 && r > st.max_range)) return false;
  const Eigen::Vector3d u = ray / r;
  // Weight of the sample (C&L section 3): view angle times the range noise model.
  double w = 1;
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  if (st.normals) {
    n = (*st.normals)[i].cast<double>();
    // Facing the scanner, so that (c - p).n > 0 in the free space in front.
    if (n.dot(u) > 0) n = -n;
    // A point without a normal lies where no plane fits (an isolated point, or a line
    // of points: a silhouette or thin structure seen edge-on): weighted as grazing.
    if (st.angle_weight) w = n.squaredNorm() > 0 ? std::abs(u.dot(n)) : st.unknown_weight;
  }
  const bool plane = st.plane_distance && n.squaredNorm() > 0;
  if (st.range_ref > 0) w /= 1 + (r / st.range_ref) * (r / st.range_ref);
  if (!(w * kFixedScale >= 0.5)) return true;  // rounds to no weight at all
  const double r0 = std::max(0.0, r - st.T), r1 = r + st.T;
  const double ramp = st.T - st.s;  // the drop-off's length behind the surface
  walk((st.origin + r0 * u) * st.inv_s, (st.origin + r1 * u) * st.inv_s, [&](int x, int y, int z) {
    const Eigen::Vector3d c((x + 0.5) * st.s, (y + 0.5) * st.s, (z + 0.5) * st.s);
    // > 0 in front: to the sample's tangent plane, else along the line of sight.
    const double d = plane ? (c - p).dot(n) : r - (c - st.origin).dot(u);
    if (d > st.T || d < -st.T) return;
    double wv = w;
    if (st.dropoff && d < -st.s && ramp > 0) wv *= (st.T + d) / ramp;
    const std::int64_t qw = round_fixed(wv);
    if (qw <= 0) return;
    TsdfBlock& b = sums.block(openvdb::Coord(x & ~7, y & ~7, z & ~7));
    const unsigned n = (static_cast<unsigned>(x & 7) << 6) | (static_cast<unsigned>(y & 7) << 3) |
                       static_cast<unsigned>(z & 7);
    b.w[n] += qw;
    b.wd[n] += round_fixed(wv * d * st.inv_T);
  });
  return true;
}

Setup make_setup(const TsdfConfig& c, const Eigen::Vector3d& origin) {
  Setup st;
  st.origin = origin;
  st.s = c.voxel_size;
  st.inv_s = 1.0 / c.voxel_size;
  st.T = c.truncation_distance();
  st.inv_T = 1.0 / st.T;
  st.min_range = c.min_range;
  st.max_range = c.max_range;
  st.range_ref = c.range_reference;
  st.dropoff = c.dropoff;
  st.angle_weight = c.angle_weight;
  st.plane_distance = c.plane_distance;
  st.unknown_weight = c.unknown_normal_weight;
  return st;
}

// The normals to weight by: the cloud's own, else estimated, else none.
const std::vector<Eigen::Vector3f>* normals_for(const TsdfConfig& c, const PointCloud& pc,
                                                const Eigen::Vector3d& origin, bool parallel,
                                                std::vector<Eigen::Vector3f>& storage) {
  if (!c.angle_weight && !c.plane_distance) return nullptr;
  if (pc.has_normals()) {
    storage.resize(pc.size());
    for (std::size_t i = 0; i < pc.size(); ++i) storage[i] = pc.normal(i);
  } else {
    storage = estimate_normals_impl(pc, origin, c.normal_cell * c.voxel_size, parallel);
  }
  return &storage;
}

// D <- (W D + sum wd) / (W + sum w), W <- W + sum w, for every voxel of the blocks.
// Each voxel is written once from its old value and its exact sum, so the outcome is
// independent of how the blocks are split between workers.
std::uint64_t apply(TsdfVolume::Impl& impl, BlockSums& blocks, double T, bool parallel) {
  using Leaf = openvdb::FloatTree::LeafNodeType;
  std::vector<Leaf*> dl(blocks.size()), wl(blocks.size());
  {  // Leaves are created serially: OpenVDB's tree is not safe for concurrent insertion.
    openvdb::FloatGrid::Accessor da = impl.distance->getAccessor(), wa = impl.weight->getAccessor();
    for (std::size_t k = 0; k < blocks.size(); ++k) {
      dl[k] = da.touchLeaf(blocks.at(k).origin);
      wl[k] = wa.touchLeaf(blocks.at(k).origin);
    }
  }
  std::atomic<std::uint64_t> updated{0};
  auto body = [&](const tbb::blocked_range<std::size_t>& range) {
    std::uint64_t count = 0;
    for (std::size_t k = range.begin(); k != range.end(); ++k) {
      const TsdfBlock& b = blocks.at(k);
      for (openvdb::Index n = 0; n < 512; ++n) {
        if (b.w[n] <= 0) continue;
        const double sw = static_cast<double>(b.w[n]) / kFixedScale;
        const double swd = static_cast<double>(b.wd[n]) / kFixedScale * T;
        const bool seen = wl[k]->isValueOn(n);
        const double w0 = seen ? wl[k]->getValue(n) : 0.0;
        const double d0 = seen ? dl[k]->getValue(n) : 0.0;
        const double w1 = w0 + sw;
        const double d1 = std::clamp((w0 * d0 + swd) / w1, -T, T);
        wl[k]->setValueOn(n, static_cast<float>(w1));
        dl[k]->setValueOn(n, static_cast<float>(d1));
        ++count;
      }
    }
    updated += count;
  };
  const tbb::blocked_range<std::size_t> all(0, blocks.size(), 16);
  if (parallel)
    tbb::parallel_for(all, body);
  else
    body(all);
  return updated;
}

}  // namespace

// Batches of config.batch points: each batch's sums are applied before the next one's
// are collected, which bounds the memory of the sums (about 16 bytes per voxel of the
// batch's band) whatever the size of the cloud. The boundaries depend on the point
// indices only, so the result still does not depend on the thread count.
TsdfStats TsdfVolume::integrate_serial(const PointCloud& points, const Eigen::Vector3d& origin) {
  if (!origin.allFinite()) throw bad_input("TSDF integration: the scanner origin is not finite");
  Setup st = make_setup(config_, origin);
  std::vector<Eigen::Vector3f> normals;
  st.normals = normals_for(config_, points, origin, false, normals);
  TsdfStats stats;
  BlockSums sums;
  for (std::size_t begin = 0; begin < points.size(); begin += config_.batch) {
    const std::size_t end = std::min(points.size(), begin + config_.batch);
    sums.clear();
    for (std::size_t i = begin; i < end; ++i) ++(integrate_point(st, points, i, sums) ? stats.points : stats.skipped);
    stats.updated_voxels += apply(*impl_, sums, st.T, false);
  }
  return stats;
}

TsdfStats TsdfVolume::integrate(const PointCloud& points, const Eigen::Vector3d& origin,
                                const std::function<bool()>& cancelled) {
  if (!origin.allFinite()) throw bad_input("TSDF integration: the scanner origin is not finite");
  Setup st = make_setup(config_, origin);
  std::vector<Eigen::Vector3f> normals;
  st.normals = normals_for(config_, points, origin, true, normals);
  if (!impl_->scratch) impl_->scratch.reset(new TsdfScratch);
  auto& locals = impl_->scratch->locals;
  for (Local& l : locals) l.points = l.skipped = 0;
  TsdfStats stats;
  for (std::size_t begin = 0; begin < points.size(); begin += config_.batch) {
    const std::size_t end = std::min(points.size(), begin + config_.batch);
    for (Local& l : locals) l.sums.clear();
    std::atomic<bool> stop{false};
    tbb::parallel_for(tbb::blocked_range<std::size_t>(begin, end, config_.grain),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        if (stop.load(std::memory_order_relaxed)) return;
                        if (cancelled && cancelled()) {
                          stop = true;
                          return;
                        }
                        Local& l = locals.local();
                        for (std::size_t i = r.begin(); i != r.end(); ++i)
                          ++(integrate_point(st, points, i, l.sums) ? l.points : l.skipped);
                      });
    if (stop) throw Error(ErrorKind::Cancelled, "TSDF integration cancelled");
    Local* base = nullptr;
    for (Local& l : locals)
      if (!base || l.sums.size() > base->sums.size()) base = &l;
    for (Local& l : locals) {
      if (&l != base) base->sums.merge(l.sums);
      stats.points += l.points;
      stats.skipped += l.skipped;
      l.points = l.skipped = 0;
    }
    if (base) stats.updated_voxels += apply(*impl_, base->sums, st.T, true);
  }
  return stats;
}

}  // namespace vantage::mapping
