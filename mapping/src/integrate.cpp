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

namespace vantage::mapping {

void IntegrateConfig::validate() const {
  if (!(max_range >= 0) || !std::isfinite(max_range))
    throw bad_input("IntegrateConfig.max_range must be >= 0 metres (0 = unlimited)");
  if (grain == 0) throw bad_input("IntegrateConfig.grain must be > 0");
}

namespace {

constexpr int kEmpty = static_cast<int>(VoxelState::empty);
constexpr int kOccupied = static_cast<int>(VoxelState::occupied);

// Amanatides-Woo traversal from voxel-unit point `a` to `b`, visiting every voxel from
// floor(a) to floor(b) inclusive. Each axis takes exactly |floor(b) - floor(a)| steps
// (an axis with none left never wins), so rounding can never overshoot the end voxel.
template <class Visit>
void walk(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Visit&& visit) {
  openvdb::Coord c(static_cast<int>(std::floor(a.x())), static_cast<int>(std::floor(a.y())),
                   static_cast<int>(std::floor(a.z())));
  const openvdb::Coord end(static_cast<int>(std::floor(b.x())), static_cast<int>(std::floor(b.y())),
                           static_cast<int>(std::floor(b.z())));
  const Eigen::Vector3d d = b - a;
  constexpr double inf = std::numeric_limits<double>::infinity();
  int step[3], left[3];
  double t_max[3], t_delta[3];
  for (int i = 0; i < 3; ++i) {
    step[i] = d[i] > 0 ? 1 : -1;
    left[i] = std::abs(end[i] - c[i]);
    if (left[i] == 0) {
      t_max[i] = inf;
      t_delta[i] = inf;
      continue;
    }
    t_delta[i] = 1.0 / std::abs(d[i]);
    const double to_edge = d[i] > 0 ? (c[i] + 1 - a[i]) : (a[i] - c[i]);
    t_max[i] = to_edge * t_delta[i];
  }
  visit(c);
  for (int n = left[0] + left[1] + left[2]; n > 0; --n) {
    const int i = t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2) : (t_max[1] < t_max[2] ? 1 : 2);
    c[i] += step[i];
    if (--left[i] == 0)
      t_max[i] = inf;
    else
      t_max[i] += t_delta[i];
    visit(c);
  }
}

// One point: the ray back to the scanner (possibly cut at max_range) marks empty, the
// point's voxel occupied. `mark(coord, state)` applies the max rule.
template <class Mark>
void integrate_point(const Eigen::Vector3d& p, const Eigen::Vector3d& origin, double inv_size,
                     double max_range, IntegrateStats& stats, Mark&& mark) {
  if (!p.allFinite()) {
    ++stats.skipped;
    return;
  }
  ++stats.points;
  Eigen::Vector3d end = p;
  bool hit = true;
  const double r = (p - origin).norm();
  if (max_range > 0 && r > max_range) {
    end = origin + (p - origin) * (max_range / r);
    hit = false;
    ++stats.truncated;
  }
  walk(end * inv_size, origin * inv_size, [&](const openvdb::Coord& c) { mark(c, kEmpty); });
  if (hit) {
    const Eigen::Vector3d s = p * inv_size;
    mark(openvdb::Coord(static_cast<int>(std::floor(s.x())), static_cast<int>(std::floor(s.y())),
                        static_cast<int>(std::floor(s.z()))),
         kOccupied);
  }
}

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
    integrate_point(point_of(points, i), origin, inv, config.max_range, stats,
                    [&](const openvdb::Coord& c, int s) { mark_max(acc, c, s); });
  return stats;
}

IntegrateStats integrate_scan(VoxelGrid& grid, const PointCloud& points,
                              const Eigen::Vector3d& origin, const IntegrateConfig& config,
                              const std::function<bool()>& cancelled) {
  config.validate();
  // Each worker writes its own tree; trees are merged with max afterwards, which does
  // not depend on which worker saw which point.
  struct Local {
    openvdb::Int32Tree tree{0};
    Accessor acc{tree};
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
                      for (std::size_t i = r.begin(); i != r.end(); ++i)
                        integrate_point(point_of(points, i), origin, inv, config.max_range, l.stats,
                                        [&](const openvdb::Coord& c, int s) { mark_max(l.acc, c, s); });
                    });
  if (stop) throw Error(ErrorKind::Cancelled, "scan integration cancelled");
  IntegrateStats stats;
  for (Local& l : locals) {
    merge_max(grid.impl().grid->tree(), l.tree);
    stats.points += l.stats.points;
    stats.truncated += l.stats.truncated;
    stats.skipped += l.stats.skipped;
  }
  return stats;
}

}  // namespace vantage::mapping
