// The pure helpers of pose_types.hpp: angles, odometry increments, chi-square
// distribution, and the planar <-> 6-DoF conversions for the scan store.
#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <string>

#include "vantage/engine/error.hpp"
#include "vantage/localization/pose_types.hpp"

namespace vantage::localization {

double wrap_angle(double a) noexcept {
  constexpr double kTwoPi = 2 * M_PI;
  double r = std::fmod(a + M_PI, kTwoPi);
  if (r < 0) r += kTwoPi;
  return r - M_PI;
}

OdometryIncrement odometry_increment(const OdometrySample& from, const OdometrySample& to) noexcept {
  const double c = std::cos(from.heading), s = std::sin(from.heading);
  const double wx = to.x - from.x, wy = to.y - from.y;
  return {c * wx + s * wy, -s * wx + c * wy, wrap_angle(to.heading - from.heading), to.time};
}

double nees(const PoseEstimate& e, const PlanarPose& truth) {
  const Eigen::Vector3d err(truth.x - e.x, truth.y - e.y, wrap_angle(truth.heading - e.heading));
  Eigen::LLT<Eigen::Matrix3d> llt(e.covariance);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  return err.dot(llt.solve(err));
}

namespace {

// Regularised lower incomplete gamma P(a, x): the power series for x < a + 1, else the
// continued fraction for Q = 1 - P evaluated by the modified Lentz method
// (Abramowitz & Stegun 6.5.29 and 6.5.31).
double gamma_p(double a, double x) {
  if (x <= 0) return 0;
  const double log_front = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1) {
    double term = 1 / a, sum = term;
    for (int n = 1; n < 1000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-16) break;
    }
    return std::min(1.0, sum * std::exp(log_front));
  }
  constexpr double tiny = 1e-300;
  double b = x + 1 - a, c = 1 / tiny, d = 1 / b, f = d;
  for (int n = 1; n < 1000; ++n) {
    const double an = -n * (n - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1 / d;
    const double delta = d * c;
    f *= delta;
    if (std::abs(delta - 1) < 1e-16) break;
  }
  return std::max(0.0, 1 - std::exp(log_front) * f);
}

}  // namespace

double chi_square_cdf(double x, int dof) {
  if (dof < 1) throw bad_input("chi-square: degrees of freedom must be >= 1, not " + std::to_string(dof));
  if (std::isnan(x)) return x;
  return gamma_p(dof / 2.0, x / 2);
}

double chi_square_quantile(int dof, double p) {
  if (dof < 1) throw bad_input("chi-square: degrees of freedom must be >= 1, not " + std::to_string(dof));
  if (!(p > 0 && p < 1)) throw bad_input("chi-square: probability must be in (0, 1)");
  double lo = 0, hi = dof + 10.0;
  while (chi_square_cdf(hi, dof) < p) hi *= 2;
  // Bisection: the cdf is monotone; 200 halvings reach double precision.
  for (int i = 0; i < 200 && hi - lo > 1e-14 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chi_square_cdf(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

void ScanPoseConfig::validate() const {
  auto require = [](bool ok, const char* field, const char* why) {
    if (!ok) throw bad_input(std::string("scan pose: ").append(field).append(" ").append(why));
  };
  require(std::isfinite(mount_height) && mount_height >= 0, "mount_height", "must be finite and >= 0 metres");
  require(std::isfinite(ground_z), "ground_z", "must be finite");
  require(std::isfinite(z_sigma) && z_sigma >= 0, "z_sigma", "must be finite and >= 0 metres");
  require(std::isfinite(roll_sigma) && roll_sigma >= 0, "roll_sigma", "must be finite and >= 0 radians");
  require(std::isfinite(pitch_sigma) && pitch_sigma >= 0, "pitch_sigma", "must be finite and >= 0 radians");
}

ScanPoseEstimate scan_pose(const PoseEstimate& e, const ScanPoseConfig& config) {
  config.validate();
  const double h = config.mount_height;
  ScanPoseEstimate out;
  out.T_world_scan.linear() = Eigen::AngleAxisd(e.heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  out.T_world_scan.translation() = Eigen::Vector3d(e.x, e.y, config.ground_z + h);
  // Inputs (dx, dy, dheading, dz, rx, ry): the estimate, the ground, and the tilt about
  // world axes (the robot's roll and pitch turned by the heading).
  Eigen::Matrix<double, 6, 6> in = Eigen::Matrix<double, 6, 6>::Zero();
  in.topLeftCorner<3, 3>() = e.covariance;
  in(3, 3) = config.z_sigma * config.z_sigma;
  const Eigen::Matrix2d Rz = Eigen::Rotation2Dd(e.heading).toRotationMatrix();
  const Eigen::Vector2d tilt(config.roll_sigma * config.roll_sigma, config.pitch_sigma * config.pitch_sigma);
  in.block<2, 2>(4, 4) = Rz * tilt.asDiagonal() * Rz.transpose();
  // Outputs (x, y, z, rx, ry, rz): t = robot + r x (0, 0, h) = (dx + h ry, dy - h rx, dz).
  Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Zero();
  J(0, 0) = 1;
  J(0, 5) = h;
  J(1, 1) = 1;
  J(1, 4) = -h;
  J(2, 3) = 1;
  J(3, 4) = 1;
  J(4, 5) = 1;
  J(5, 2) = 1;
  out.covariance = J * in * J.transpose();
  out.covariance = 0.5 * (out.covariance + out.covariance.transpose()).eval();
  return out;
}

PlanarPoseMeasurement planar_measurement(const Pose& T_world_scan, const PoseCovariance& covariance,
                                         double mount_height, double time) {
  if (!T_world_scan.matrix().allFinite()) throw bad_input("pose measurement: T_world_scan is not finite");
  if (!covariance.allFinite()) throw bad_input("pose measurement: covariance is not finite");
  if (!std::isfinite(mount_height) || mount_height < 0) {
    throw bad_input("pose measurement: mount_height must be finite and >= 0 metres");
  }
  const Eigen::Matrix3d R = T_world_scan.linear();
  const Eigen::Vector3d w = R.col(2) * mount_height;  // robot origin -> scanner, world frame
  const Eigen::Vector3d origin = T_world_scan.translation() - w;
  PlanarPoseMeasurement m;
  m.pose = {origin.x(), origin.y(), std::atan2(R(1, 0), R(0, 0))};
  m.time = time;
  // A rotation error r moves R w to R w + r x w, so the origin o = t - R w gets
  // delta_o = delta_t + w x r = delta_t + [w]x r. Heading error = rz (first order).
  Eigen::Matrix<double, 3, 6> J = Eigen::Matrix<double, 3, 6>::Zero();
  J(0, 0) = 1;
  J(1, 1) = 1;
  J(0, 4) = -w.z();
  J(0, 5) = w.y();
  J(1, 3) = w.z();
  J(1, 5) = -w.x();
  J(2, 5) = 1;
  m.covariance = J * covariance * J.transpose();
  m.covariance = 0.5 * (m.covariance + m.covariance.transpose()).eval();
  Eigen::LLT<Eigen::Matrix3d> llt(m.covariance);
  if (llt.info() != Eigen::Success) {
    throw bad_input("pose measurement: the planar part (x, y, rz) of the covariance is not positive definite");
  }
  return m;
}

}  // namespace vantage::localization
