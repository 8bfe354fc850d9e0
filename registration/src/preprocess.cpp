#include "vantage/registration/preprocess.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>
#include <utility>

#include "kdtree.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::registration {
namespace detail {

Points to_points(const PointCloud& cloud, const Pose& T) {
  Points out(cloud.size());
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Vector3d t = T.translation();
  const bool identity = T.isApprox(Pose::Identity(), 0.0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cloud.size(), 8192), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      const Eigen::Vector3d p(cloud.x[i], cloud.y[i], cloud.z[i]);
      out[i] = identity ? Eigen::Vector3f(p.cast<float>()) : Eigen::Vector3f((R * p + t).cast<float>());
    }
  });
  return out;
}

namespace {
constexpr std::int64_t kKeyBits = 21;
constexpr std::int64_t kKeyHalf = std::int64_t{1} << (kKeyBits - 1);  // 2^20 voxels each way

std::uint64_t voxel_key(const Eigen::Vector3f& p, double inv) {
  std::uint64_t key = 0;
  for (int d = 0; d < 3; ++d) {
    const double c = std::floor(static_cast<double>(p[d]) * inv);
    if (!(c >= -kKeyHalf && c < kKeyHalf))
      throw bad_input("voxel downsampling: point (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " +
                      std::to_string(p.z()) + ") lies beyond 2^20 voxels from the origin");
    key = (key << kKeyBits) | static_cast<std::uint64_t>(static_cast<std::int64_t>(c) + kKeyHalf);
  }
  return key;
}
}  // namespace

Points voxel_downsample(const Points& in, double voxel, const std::vector<float>* intensity_in,
                        std::vector<float>* intensity_out) {
  const bool with_i = intensity_in && intensity_out && intensity_in->size() == in.size();
  if (voxel <= 0) {
    if (with_i) *intensity_out = *intensity_in;
    return in;
  }
  const double inv = 1.0 / voxel;
  // (key, index) pairs are unique, so the sorted order, and with it every centroid
  // (summed in that order), is the same whatever the thread count.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keys(in.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, in.size(), 8192), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) keys[i] = {voxel_key(in[i], inv), static_cast<std::uint32_t>(i)};
  });
  tbb::parallel_sort(keys.begin(), keys.end());
  Points out;
  if (with_i) intensity_out->clear();
  for (std::size_t b = 0; b < keys.size();) {
    std::size_t e = b;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double isum = 0;
    for (; e < keys.size() && keys[e].first == keys[b].first; ++e) {
      sum += in[keys[e].second].cast<double>();
      if (with_i) isum += (*intensity_in)[keys[e].second];
    }
    const double n = static_cast<double>(e - b);
    out.push_back((sum / n).cast<float>());
    if (with_i) intensity_out->push_back(static_cast<float>(isum / n));
    b = e;
  }
  return out;
}

Points estimate_normals(const Points& points, const KdTree& tree, int k, double min_spread) {
  const double min_spread2 = min_spread * min_spread;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Points normals(points.size(), Eigen::Vector3f::Constant(nan));
  const auto kk = static_cast<std::size_t>(k);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 1024), [&](const auto& r) {
    std::vector<std::uint32_t> idx(kk);
    std::vector<float> d2(kk);
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      const std::size_t n = tree.knn(points[i], kk, idx.data(), d2.data());
      if (n < 3) continue;
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (std::size_t j = 0; j < n; ++j) mean += points[idx[j]].cast<double>();
      mean /= static_cast<double>(n);
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (std::size_t j = 0; j < n; ++j) {
        const Eigen::Vector3d d = points[idx[j]].cast<double>() - mean;
        cov.noalias() += d * d.transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
      es.computeDirect(cov);
      const Eigen::Vector3d ev = es.eigenvalues();  // ascending
      // A plane needs two non-zero spreads (collinear or repeated points have no normal);
      // min_spread optionally rejects thin, line-like neighbourhoods too.
      if (!(ev(1) > 1e-12 * std::max(1e-12, ev(2))) || !(ev(1) >= min_spread2 * ev(2))) continue;
      const Eigen::Vector3d nrm = es.eigenvectors().col(0).normalized();
      if (nrm.allFinite()) normals[i] = nrm.cast<float>();
    }
  });
  return normals;
}

}  // namespace detail

PointCloud voxel_downsample(const PointCloud& cloud, double voxel_size, const Pose& T) {
  if (!(voxel_size > 0) || !std::isfinite(voxel_size))
    throw bad_input("voxel_downsample: voxel_size must be > 0 metres, got " + std::to_string(voxel_size));
  const detail::Points pts = detail::to_points(cloud, T);
  std::vector<float> iout;
  const detail::Points ds =
      detail::voxel_downsample(pts, voxel_size, cloud.has_intensity() ? &cloud.intensity : nullptr, &iout);
  PointCloud out;
  out.reserve(ds.size(), cloud.has_intensity(), false);
  for (const auto& p : ds) {
    out.x.push_back(p.x());
    out.y.push_back(p.y());
    out.z.push_back(p.z());
  }
  if (cloud.has_intensity()) out.intensity = std::move(iout);
  return out;
}

void estimate_normals(PointCloud& cloud, int neighbors, const Eigen::Vector3d& viewpoint, double min_spread) {
  if (neighbors < 3) throw bad_input("estimate_normals: neighbors must be >= 3, got " + std::to_string(neighbors));
  if (!(min_spread >= 0 && min_spread <= 1))
    throw bad_input("estimate_normals: min_spread must be in [0, 1], got " + std::to_string(min_spread));
  const detail::Points pts = detail::to_points(cloud, Pose::Identity());
  const detail::KdTree tree(pts);
  const detail::Points nrm = detail::estimate_normals(pts, tree, neighbors, min_spread);
  cloud.nx.resize(pts.size());
  cloud.ny.resize(pts.size());
  cloud.nz.resize(pts.size());
  const Eigen::Vector3f vp = viewpoint.cast<float>();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    Eigen::Vector3f n = nrm[i];
    if (n.allFinite() && n.dot(vp - pts[i]) < 0) n = -n;
    cloud.nx[i] = n.x();
    cloud.ny[i] = n.y();
    cloud.nz[i] = n.z();
  }
}

}  // namespace vantage::registration
