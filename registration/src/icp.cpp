// Point-to-plane ICP (icp.hpp). The step is Gauss-Newton on the IRLS-weighted residuals
// r_i = n_i . (R p_i + t - q_i) (Chen and Medioni 1992; Low 2004 for the linearisation),
// with dr/dxi = [n_i, (R p_i) x n_i] in the tangent convention of icp.hpp.
#include "vantage/registration/icp.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "kdtree.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::registration {

using Vector6d = Eigen::Matrix<double, 6, 1>;

struct PreparedCloud::Impl {
  struct Level {
    double voxel = 0;
    detail::Points points;
    detail::Points normals;                 // empty for a source
    std::unique_ptr<detail::KdTree> tree;   // null for a source
  };
  std::vector<std::unique_ptr<Level>> levels;  // unique_ptr: a tree points into its level
  bool target = false;
};

PreparedCloud::PreparedCloud() : impl_(std::make_shared<Impl>()) {}
PreparedCloud::~PreparedCloud() = default;
PreparedCloud::PreparedCloud(const PreparedCloud&) = default;
PreparedCloud& PreparedCloud::operator=(const PreparedCloud&) = default;
PreparedCloud::PreparedCloud(PreparedCloud&&) noexcept = default;
PreparedCloud& PreparedCloud::operator=(PreparedCloud&&) noexcept = default;

PreparedCloud::PreparedCloud(const PointCloud& cloud, const IcpConfig& config, const Pose& T_frame_cloud,
                             bool as_target) {
  config.validate();
  if (cloud.empty()) throw bad_input("ICP: the point cloud is empty");
  auto impl = std::make_shared<Impl>();
  impl->target = as_target;
  const detail::Points raw = detail::to_points(cloud, T_frame_cloud);
  const std::size_t n = config.levels.size();
  impl->levels.resize(n);
  // Finest level first; a coarser level is downsampled from the next finer one when its
  // voxel is at least as large (cheaper, and the same centroids up to rounding).
  for (std::size_t k = n; k-- > 0;) {
    auto level = std::make_unique<Impl::Level>();
    level->voxel = config.levels[k].voxel_size;
    const bool from_finer = k + 1 < n && level->voxel >= impl->levels[k + 1]->voxel && level->voxel > 0;
    level->points = detail::voxel_downsample(from_finer ? impl->levels[k + 1]->points : raw, level->voxel);
    if (as_target) {
      level->tree = std::make_unique<detail::KdTree>(level->points);
      level->normals = detail::estimate_normals(level->points, *level->tree, config.normal_neighbors,
                                                 config.normal_min_spread);
    }
    impl->levels[k] = std::move(level);
  }
  impl_ = std::move(impl);
}

std::size_t PreparedCloud::levels() const noexcept { return impl_->levels.size(); }
bool PreparedCloud::is_target() const noexcept { return impl_->target; }
std::size_t PreparedCloud::size(std::size_t level) const { return impl_->levels.at(level)->points.size(); }
double PreparedCloud::voxel_size(std::size_t level) const { return impl_->levels.at(level)->voxel; }

PointCloud PreparedCloud::level_cloud(std::size_t level) const {
  const auto& l = *impl_->levels.at(level);
  PointCloud out;
  out.reserve(l.points.size(), false, !l.normals.empty());
  for (std::size_t i = 0; i < l.points.size(); ++i) {
    out.x.push_back(l.points[i].x());
    out.y.push_back(l.points[i].y());
    out.z.push_back(l.points[i].z());
    if (!l.normals.empty()) {
      out.nx.push_back(l.normals[i].x());
      out.ny.push_back(l.normals[i].y());
      out.nz.push_back(l.normals[i].z());
    }
  }
  return out;
}

BoundingBox PreparedCloud::bounds() const {
  BoundingBox b;
  if (impl_->levels.empty()) return b;
  for (const auto& p : impl_->levels.back()->points) b.extend(p.cast<double>());
  return b;
}

namespace {

/// Normal equations and statistics of one chunk of source points.
struct Accumulator {
  Matrix6d H = Matrix6d::Zero();
  Vector6d g = Vector6d::Zero();
  double weighted = 0;  // sum of w r^2
  double squared = 0;   // sum of r^2
  std::size_t count = 0;
  void add(const Accumulator& o) {
    H += o.H;
    g += o.g;
    weighted += o.weighted;
    squared += o.squared;
    count += o.count;
  }
};

double kernel_weight(RobustKernel k, double r, double delta) {
  switch (k) {
    case RobustKernel::none: return 1.0;
    case RobustKernel::huber: {
      const double a = std::abs(r);
      return a <= delta ? 1.0 : delta / a;
    }
    case RobustKernel::cauchy: {
      const double u = r / delta;
      return 1.0 / (1.0 + u * u);
    }
  }
  return 1.0;
}

/// Matches every source point under (R, t) and sums the normal equations, per fixed
/// chunk in its own slot, then in chunk order: identical at any thread count.
Accumulator accumulate(const detail::Points& src, const PreparedCloud::Impl::Level& tgt, const Eigen::Matrix3d& R,
                       const Eigen::Vector3d& t, double max_distance, RobustKernel kernel, double delta,
                       std::size_t chunk) {
  const std::size_t chunks = (src.size() + chunk - 1) / chunk;
  std::vector<Accumulator> parts(chunks);
  const auto max_d2 = static_cast<float>(max_distance * max_distance);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks, 1), [&](const auto& range) {
    for (std::size_t c = range.begin(); c < range.end(); ++c) {
      Accumulator& acc = parts[c];
      const std::size_t end = std::min(src.size(), (c + 1) * chunk);
      for (std::size_t i = c * chunk; i < end; ++i) {
        const Eigen::Vector3d a = R * src[i].cast<double>();
        const Eigen::Vector3d p = a + t;
        std::uint32_t j = 0;
        float d2 = 0;
        if (!tgt.tree->nearest(p.cast<float>(), max_d2, j, d2)) continue;
        const Eigen::Vector3f& nf = tgt.normals[j];
        if (!nf.allFinite()) continue;
        const Eigen::Vector3d n = nf.cast<double>();
        const double r = n.dot(p - tgt.points[j].cast<double>());
        const double w = kernel_weight(kernel, r, delta);
        Vector6d J;
        J.head<3>() = n;
        J.tail<3>() = a.cross(n);
        acc.H.selfadjointView<Eigen::Upper>().rankUpdate(J, w);
        acc.g.noalias() += (w * r) * J;
        acc.weighted += w * r * r;
        acc.squared += r * r;
        ++acc.count;
      }
    }
  });
  Accumulator total;
  for (const auto& p : parts) total.add(p);
  const Matrix6d full = total.H.selfadjointView<Eigen::Upper>();
  total.H = full;
  return total;
}

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

/// H's eigen-decomposition with rotations scaled by the mean lever arm (metres and
/// radians weigh alike), and which directions the geometry constrains: eigenvalue above
/// `ratio` of the largest.
struct Constrained {
  Vector6d scale = Vector6d::Ones();
  Eigen::SelfAdjointEigenSolver<Matrix6d> eig;
  Eigen::Matrix<bool, 6, 1> kept;
  Constrained(const Matrix6d& H, double ratio) {
    const double tt = H.topLeftCorner<3, 3>().trace(), rr = H.bottomRightCorner<3, 3>().trace();
    const double lever = tt > 0 && rr > 0 ? std::sqrt(rr / tt) : 1.0;
    scale.tail<3>().setConstant(1 / lever);
    eig.compute(scale.asDiagonal() * H * scale.asDiagonal());
    const double top = eig.eigenvalues().maxCoeff();
    for (int k = 0; k < 6; ++k) kept[k] = eig.eigenvalues()[k] > ratio * top && eig.eigenvalues()[k] > 0;
  }
  /// H with the unconstrained directions' information all but removed: 1e-8 of the
  /// largest is left there, so that it stays positive definite through the rounding of
  /// its users' decompositions (a variance 1e8 times the best one is no information).
  Matrix6d projected() const {
    const double top = eig.eigenvalues().maxCoeff();
    Matrix6d Hs = Matrix6d::Zero();
    for (int k = 0; k < 6; ++k) {
      const double l = kept[k] ? eig.eigenvalues()[k] : 1e-8 * top;
      Hs += l * eig.eigenvectors().col(k) * eig.eigenvectors().col(k).transpose();
    }
    const Vector6d inv = scale.cwiseInverse();
    const Matrix6d H = inv.asDiagonal() * Hs * inv.asDiagonal();
    return 0.5 * (H + H.transpose());
  }
};

/// The Gauss-Newton step -H^-1 g restricted to the directions the geometry constrains
/// (Zhang, Kaess and Singh, "On degeneracy of optimization-based state estimation
/// problems", ICRA 2016, solution remapping). Along a street canyon's axis, or in a
/// plane, H's eigenvalue is tiny and the full step follows noise: the scan slides, ICP
/// does not converge, or converges metres off. Eigenvalues are compared with rotations
/// scaled by the mean lever arm, so that metres and radians weigh alike; directions below
/// `ratio` of the largest get no step (the estimate keeps its initial value there).
Vector6d constrained_step(const Matrix6d& H, const Vector6d& g, double ratio) {
  const Constrained c(H, ratio);
  if (c.eig.info() != Eigen::Success) return Vector6d::Constant(std::numeric_limits<double>::quiet_NaN());
  const Vector6d gs = c.scale.cwiseProduct(g);
  Vector6d step_s = Vector6d::Zero();
  for (int k = 0; k < 6; ++k) {
    if (!c.kept[k]) continue;
    const Vector6d v = c.eig.eigenvectors().col(k);
    step_s -= v * (v.dot(gs) / c.eig.eigenvalues()[k]);
  }
  return c.scale.cwiseProduct(step_s);
}

const PreparedCloud::Impl::Level& level_of(const PreparedCloud& c, std::size_t k) { return *c.impl().levels[k]; }

void check_prepared(const PreparedCloud& cloud, const IcpConfig& config, const char* role) {
  if (cloud.levels() != config.levels.size())
    throw bad_input(std::string("ICP: the ") + role + " was prepared with " + std::to_string(cloud.levels()) +
                    " levels, the config has " + std::to_string(config.levels.size()));
  for (std::size_t k = 0; k < cloud.levels(); ++k)
    if (cloud.voxel_size(k) != config.levels[k].voxel_size)
      throw bad_input(std::string("ICP: the ") + role + " was prepared with voxel size " +
                      std::to_string(cloud.voxel_size(k)) + " at level " + std::to_string(k) + ", the config has " +
                      std::to_string(config.levels[k].voxel_size));
}

}  // namespace

IcpResult align(const PreparedCloud& target, const PreparedCloud& source, const Pose& init, const IcpConfig& config) {
  const auto start = std::chrono::steady_clock::now();
  config.validate();
  check_prepared(target, config, "target");
  check_prepared(source, config, "source");
  if (!target.is_target()) throw bad_input("ICP: the target was prepared as a source (no normals)");
  IcpResult res;
  Eigen::Matrix3d R = init.linear();
  Eigen::Vector3d t = init.translation();
  const std::size_t fine = config.levels.size() - 1;
  res.source_points = source.size(fine);
  res.target_points = target.size(fine);
  auto finish = [&](IcpStatus status, std::string message) {
    res.status = status;
    res.converged = status == IcpStatus::converged;
    res.T_target_source = Pose::Identity();
    res.T_target_source.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
    res.T_target_source.translation() = t;
    res.message = std::move(message);
    res.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return res;
  };
  bool last_converged = false;
  for (std::size_t k = 0; k <= fine; ++k) {
    const IcpLevel& lv = config.levels[k];
    const auto& src = level_of(source, k).points;
    const auto& tgt = level_of(target, k);
    const double delta = config.kernel_scale * lv.max_distance;
    double prev_error = std::numeric_limits<double>::infinity();
    last_converged = false;
    for (int it = 0; it < lv.max_iterations; ++it) {
      const Accumulator acc = accumulate(src, tgt, R, t, lv.max_distance, config.kernel, delta, config.chunk_points);
      if (acc.count < config.min_inliers) {
        res.inliers = acc.count;
        res.inlier_fraction = src.empty() ? 0 : static_cast<double>(acc.count) / static_cast<double>(src.size());
        const bool overlap = res.inlier_fraction < config.min_inlier_fraction;
        char buf[200];
        std::snprintf(buf, sizeof buf, "%sonly %zu of %zu source points matched within %.3g m at level %zu",
                      overlap ? "too little overlap: " : "", acc.count, src.size(), lv.max_distance, k);
        return finish(overlap ? IcpStatus::too_little_overlap : IcpStatus::failed, buf);
      }
      const Vector6d step = constrained_step(acc.H, acc.g, config.degeneracy_ratio);
      if (!step.allFinite()) return finish(IcpStatus::failed, "the normal equations are singular");
      t += step.head<3>();
      R = exp_so3(step.tail<3>()) * R;
      ++res.iterations;
      const double error = acc.weighted / static_cast<double>(acc.count);
      if ((step.head<3>().norm() < config.translation_epsilon && step.tail<3>().norm() < config.rotation_epsilon) ||
          (std::isfinite(prev_error) && std::abs(prev_error - error) <= config.error_epsilon * prev_error)) {
        last_converged = true;
        break;
      }
      prev_error = error;
    }
  }
  // Statistics and information at the solution, finest level.
  const IcpLevel& lv = config.levels[fine];
  const Accumulator acc = accumulate(level_of(source, fine).points, level_of(target, fine), R, t, lv.max_distance,
                                     config.kernel, config.kernel_scale * lv.max_distance, config.chunk_points);
  res.inliers = acc.count;
  res.inlier_fraction = res.source_points ? static_cast<double>(acc.count) / static_cast<double>(res.source_points) : 0;
  res.rmse = acc.count ? std::sqrt(acc.squared / static_cast<double>(acc.count)) : 0;
  char buf[200];
  if (res.inlier_fraction < config.min_inlier_fraction) {
    std::snprintf(buf, sizeof buf, "too little overlap: %.1f %% of source points matched (minimum %.1f %%)",
                  100 * res.inlier_fraction, 100 * config.min_inlier_fraction);
    return finish(IcpStatus::too_little_overlap, buf);
  }
  if (acc.count < config.min_inliers) return finish(IcpStatus::failed, "too few matches at the solution");
  if (!last_converged) {
    std::snprintf(buf, sizeof buf, "no convergence in %d iterations at the finest level (rmse %.4g m)",
                  lv.max_iterations, res.rmse);
    return finish(IcpStatus::max_iterations, buf);
  }
  const double sigma = std::max(res.rmse, config.information_sigma_floor);
  // No information where the step was not taken: along those directions the result is
  // the initial guess, which the pose graph's priors already know better.
  res.information = Constrained(acc.H, config.information_ratio).projected() / (sigma * sigma);
  std::snprintf(buf, sizeof buf, "converged in %d iterations: rmse %.4g m, %.1f %% inliers", res.iterations,
                res.rmse, 100 * res.inlier_fraction);
  return finish(IcpStatus::converged, buf);
}

IcpResult align(const PointCloud& target, const PointCloud& source, const Pose& init, const IcpConfig& config) {
  const auto start = std::chrono::steady_clock::now();
  const PreparedCloud t(target, config, Pose::Identity(), true);
  const PreparedCloud s(source, config, Pose::Identity(), false);
  IcpResult r = align(t, s, init, config);
  r.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace vantage::registration
