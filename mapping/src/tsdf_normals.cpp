// Normal estimation for the TSDF's view-angle weight (tsdf.hpp, estimate_normals): the
// points are binned into cubic cells; each cell's count, mean and scatter matrix are
// summed once, and a cell's normal is the smallest eigenvector of the pooled covariance
// of its 3x3x3 neighbourhood (a least-squares plane fit, as PCA normals are usually
// computed, at one fit per cell instead of one neighbour search per point).
//
// Deterministic: points are ordered by (cell, index), a total order, so every sum runs
// in the same order whatever the thread count.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "vantage/engine/error.hpp"
#include "vantage/mapping/tsdf.hpp"

namespace vantage::mapping {

namespace {

constexpr std::uint64_t kInvalid = ~std::uint64_t{0};
constexpr int kBits = 21;
constexpr std::int64_t kOffset = std::int64_t{1} << (kBits - 1);

std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
  x += kOffset;
  y += kOffset;
  z += kOffset;
  constexpr std::int64_t lim = std::int64_t{1} << kBits;
  if (x < 0 || y < 0 || z < 0 || x >= lim || y >= lim || z >= lim) return kInvalid;
  return (static_cast<std::uint64_t>(z) << (2 * kBits)) | (static_cast<std::uint64_t>(y) << kBits) |
         static_cast<std::uint64_t>(x);
}

struct Moments {
  double n = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();  // sum of (p - mean)(p - mean)^T
};

template <class Body>
void loop(std::size_t n, bool parallel, Body&& body) {
  const tbb::blocked_range<std::size_t> all(0, n, 256);
  if (parallel)
    tbb::parallel_for(all, body);
  else
    body(all);
}

}  // namespace

std::vector<Eigen::Vector3f> estimate_normals_impl(const PointCloud& pc, const Eigen::Vector3d& origin,
                                                   double cell, bool parallel) {
  if (!(cell > 0) || !std::isfinite(cell)) throw bad_input("estimate_normals: cell must be > 0 metres");
  const std::size_t n = pc.size();
  std::vector<Eigen::Vector3f> normals(n, Eigen::Vector3f::Zero());
  const double inv = 1.0 / cell;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> order(n);
  loop(n, parallel, [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Eigen::Vector3d p(pc.x[i], pc.y[i], pc.z[i]);
      std::uint64_t key = kInvalid;
      if (p.allFinite() && (p * inv).cwiseAbs().maxCoeff() < 1e9)
        key = pack(static_cast<std::int64_t>(std::floor(p.x() * inv)), static_cast<std::int64_t>(std::floor(p.y() * inv)),
                   static_cast<std::int64_t>(std::floor(p.z() * inv)));
      order[i] = {key, static_cast<std::uint32_t>(i)};
    }
  });
  if (parallel)
    tbb::parallel_sort(order.begin(), order.end());
  else
    std::sort(order.begin(), order.end());
  while (!order.empty() && order.back().first == kInvalid) order.pop_back();

  // Cells: their keys (sorted, unique) and [start, end) in `order`.
  std::vector<std::uint64_t> keys;
  std::vector<std::size_t> start;
  for (std::size_t i = 0; i < order.size(); ++i)
    if (i == 0 || order[i].first != order[i - 1].first) {
      keys.push_back(order[i].first);
      start.push_back(i);
    }
  start.push_back(order.size());
  const std::size_t cells = keys.size();

  std::vector<Moments> moments(cells);
  loop(cells, parallel, [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c) {
      Moments& m = moments[c];
      for (std::size_t k = start[c]; k < start[c + 1]; ++k) m.mean += pc.point(order[k].second).cast<double>();
      m.n = static_cast<double>(start[c + 1] - start[c]);
      m.mean /= m.n;
      for (std::size_t k = start[c]; k < start[c + 1]; ++k) {
        const Eigen::Vector3d d = pc.point(order[k].second).cast<double>() - m.mean;
        m.scatter += d * d.transpose();
      }
    }
  });

  std::vector<Eigen::Vector3f> cell_normal(cells, Eigen::Vector3f::Zero());
  constexpr std::uint64_t mask = (std::uint64_t{1} << kBits) - 1;
  loop(cells, parallel, [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c) {
      const std::int64_t x = static_cast<std::int64_t>(keys[c] & mask) - kOffset;
      const std::int64_t y = static_cast<std::int64_t>((keys[c] >> kBits) & mask) - kOffset;
      const std::int64_t z = static_cast<std::int64_t>(keys[c] >> (2 * kBits)) - kOffset;
      // Pool the neighbourhood (parallel-axis form, for precision far from the origin):
      // N, the mean M, and S = sum_i [S_i + n_i (m_i - M)(m_i - M)^T].
      const Moments* nb[27];
      int count = 0;
      double total = 0;
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      // Keys run x fastest, so the three cells of a row (x-1..x+1) are consecutive
      // keys: one binary search per row.
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy) {
          const std::uint64_t first = pack(x - 1, y + dy, z + dz), last = pack(x + 1, y + dy, z + dz);
          if (first == kInvalid || last == kInvalid) continue;
          for (auto it = std::lower_bound(keys.begin(), keys.end(), first); it != keys.end() && *it <= last; ++it) {
            const Moments& m = moments[static_cast<std::size_t>(it - keys.begin())];
            nb[count++] = &m;
            total += m.n;
            mean += m.n * m.mean;
          }
        }
      if (total < 5) continue;
      mean /= total;
      Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
      for (int k = 0; k < count; ++k) {
        const Eigen::Vector3d d = nb[k]->mean - mean;
        S += nb[k]->scatter + nb[k]->n * d * d.transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
      eig.computeDirect(S);
      const Eigen::Vector3d l = eig.eigenvalues();  // ascending
      // Planar: the spread across the plane is small next to the spread within it, and
      // the points span two directions (not a line).
      if (!(l[1] > 0) || l[0] > 0.2 * l[1] || l[1] < 0.01 * l[2]) continue;
      cell_normal[c] = eig.eigenvectors().col(0).normalized().cast<float>();
    }
  });

  loop(cells, parallel, [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c)
      for (std::size_t k = start[c]; k < start[c + 1]; ++k) {
        const std::uint32_t i = order[k].second;
        Eigen::Vector3f nrm = cell_normal[c];
        if (nrm.dot((origin - pc.point(i).cast<double>()).cast<float>()) < 0) nrm = -nrm;
        normals[i] = nrm;
      }
  });
  return normals;
}

std::vector<Eigen::Vector3f> estimate_normals(const PointCloud& points, const Eigen::Vector3d& origin,
                                              double cell) {
  return estimate_normals_impl(points, origin, cell, true);
}

}  // namespace vantage::mapping
