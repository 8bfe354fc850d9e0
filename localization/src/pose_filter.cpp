// The pose fusion EKF (pose_filter.hpp explains the state, the models and the gates).
#include "vantage/localization/pose_filter.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

#include "vantage/engine/error.hpp"

namespace vantage::localization {

namespace {

constexpr int kX = 0, kY = 1, kH = 2, kS = 3, kB = 4, kC = 5;

void require(bool ok, const std::string& field, const std::string& why) {
  if (!ok) throw bad_input("pose filter: " + field + " " + why);
}
bool nonneg(double v) { return std::isfinite(v) && v >= 0; }

template <int M>
bool positive_definite(const Eigen::Matrix<double, M, M>& A) {
  if (!A.allFinite()) return false;
  const double scale = std::max(1.0, A.cwiseAbs().maxCoeff());
  if ((A - A.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) return false;
  Eigen::LLT<Eigen::Matrix<double, M, M>> llt(A);
  return llt.info() == Eigen::Success;
}

}  // namespace

void PoseFilterConfig::validate() const {
  const OdometryNoise& o = odometry;
  require(nonneg(o.distance_noise), "odometry.distance_noise", "must be finite and >= 0");
  require(nonneg(o.lateral_noise), "odometry.lateral_noise", "must be finite and >= 0");
  require(nonneg(o.heading_noise), "odometry.heading_noise", "must be finite and >= 0");
  require(nonneg(o.turn_noise), "odometry.turn_noise", "must be finite and >= 0");
  require(nonneg(o.slip_rate), "odometry.slip_rate", "must be finite and >= 0");
  require(nonneg(o.slip_max), "odometry.slip_max", "must be finite and >= 0");
  require(nonneg(o.scale_sigma) && o.scale_sigma < 0.5, "odometry.scale_sigma", "must be in [0, 0.5)");
  require(nonneg(o.drift_sigma), "odometry.drift_sigma", "must be finite and >= 0");
  require(nonneg(o.scale_walk), "odometry.scale_walk", "must be finite and >= 0");
  require(nonneg(o.drift_walk), "odometry.drift_walk", "must be finite and >= 0");
  require(std::isfinite(gps_sigma_scale) && gps_sigma_scale > 0, "gps_sigma_scale", "must be finite and > 0");
  require(std::isfinite(gps_sigma_floor) && gps_sigma_floor > 0, "gps_sigma_floor", "must be finite and > 0");
  require(nonneg(compass_bias_sigma), "compass_bias_sigma", "must be finite and >= 0");
  require(std::isfinite(compass_bias_distance) && compass_bias_distance > 0, "compass_bias_distance",
          "must be finite and > 0 metres");
  require(std::isfinite(compass_sigma_floor) && compass_sigma_floor > 0, "compass_sigma_floor",
          "must be finite and > 0");
  require(std::isfinite(gate_probability) && gate_probability > 0.5 && gate_probability < 1,
          "gate_probability", "must be in (0.5, 1)");
  require(gps_reacquire_after >= 0, "gps_reacquire_after", "must be >= 0");
}

PoseFilter::PoseFilter(const PoseFilterConfig& config, const PlanarPose& initial,
                       const Eigen::Matrix3d& covariance, double time)
    : config_(config) {
  config_.validate();
  require(std::isfinite(initial.x) && std::isfinite(initial.y) && std::isfinite(initial.heading),
          "initial pose", "must be finite");
  require(std::isfinite(time), "initial time", "must be finite");
  require(covariance.allFinite() && (covariance - covariance.transpose()).cwiseAbs().maxCoeff() <= 1e-12 &&
              covariance.diagonal().minCoeff() >= 0,
          "initial covariance", "must be finite, symmetric, with a non-negative diagonal");
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(covariance);
  require(eig.eigenvalues().minCoeff() >= -1e-12, "initial covariance", "must be positive semi-definite");
  x_ << initial.x, initial.y, wrap_angle(initial.heading), 0, 0, 0;
  P_.topLeftCorner<3, 3>() = covariance;
  const OdometryNoise& o = config_.odometry;
  P_(kS, kS) = o.scale_sigma * o.scale_sigma;
  P_(kB, kB) = o.drift_sigma * o.drift_sigma;
  P_(kC, kC) = config_.compass_bias_sigma * config_.compass_bias_sigma;
  counters_.time = time;
  gate_gps_ = chi_square_quantile(2, config_.gate_probability);
  gate_compass_ = chi_square_quantile(1, config_.gate_probability);
  gate_pose_ = chi_square_quantile(3, config_.gate_probability);
}

void PoseFilter::stamp(double time) noexcept {
  if (std::isfinite(time) && time > counters_.time) counters_.time = time;
}

PoseFilter::State PoseFilter::propagate(const State& x, const OdometryIncrement& inc,
                                        double compass_bias_distance, Covariance* jacobian) {
  const double h = x(kH), s = x(kS), b = x(kB);
  const double d = std::hypot(inc.dx, inc.dy);
  const double k = 1 / (1 + s);
  const double delta = b * d;
  // Corrected translation in the robot frame: undo the scale, and turn the chord back by
  // half the drift the odometry integrated along it (mid-point integration).
  const double cd = std::cos(-delta / 2), sd = std::sin(-delta / 2);
  const double u = k * (cd * inc.dx - sd * inc.dy);
  const double v = k * (sd * inc.dx + cd * inc.dy);
  const double ch = std::cos(h), sh = std::sin(h);
  const double phi = std::exp(-d / compass_bias_distance);
  State out = x;
  out(kX) += ch * u - sh * v;
  out(kY) += sh * u + ch * v;
  out(kH) = wrap_angle(h + inc.dheading - delta);
  out(kC) *= phi;
  if (jacobian) {
    Covariance& F = *jacobian;
    F.setIdentity();
    F(kX, kH) = -sh * u - ch * v;
    F(kY, kH) = ch * u - sh * v;
    // d(u, v)/ds = -k (u, v); d(u, v)/db = (d v / 2, -d u / 2); rotated into the world.
    F(kX, kS) = -k * (ch * u - sh * v);
    F(kY, kS) = -k * (sh * u + ch * v);
    F(kX, kB) = ch * (d * v / 2) - sh * (-d * u / 2);
    F(kY, kB) = sh * (d * v / 2) + ch * (-d * u / 2);
    F(kH, kB) = -d;
    F(kC, kC) = phi;
  }
  return out;
}

void PoseFilter::predict(const OdometryIncrement& inc) {
  if (!std::isfinite(inc.dx) || !std::isfinite(inc.dy) || !std::isfinite(inc.dheading)) {
    throw bad_input("pose filter: odometry increment is not finite");
  }
  const OdometryNoise& o = config_.odometry;
  const double h = x_(kH);
  const double d = std::hypot(inc.dx, inc.dy);
  const double ch = std::cos(h), sh = std::sin(h);
  const double phi = std::exp(-d / config_.compass_bias_distance);
  Covariance F;
  const State next = propagate(x_, inc, config_.compass_bias_distance, &F);

  // Noise of the increment in the robot frame: along the motion, across it, and heading
  // (a heading error e integrated at mid-point also moves the chord sideways by d e / 2).
  Eigen::Vector2d t(1, 0);
  if (d > 1e-12) t = Eigen::Vector2d(inc.dx, inc.dy) / d;
  const Eigen::Vector2d n(-t.y(), t.x());
  const Eigen::Vector2d tw(ch * t.x() - sh * t.y(), sh * t.x() + ch * t.y());
  const Eigen::Vector2d nw(ch * n.x() - sh * n.y(), sh * n.x() + ch * n.y());
  Eigen::Matrix<double, kStates, 3> G = Eigen::Matrix<double, kStates, 3>::Zero();
  G.block<2, 1>(kX, 0) = tw;
  G.block<2, 1>(kX, 1) = nw;
  G.block<2, 1>(kX, 2) = nw * (d / 2);
  G(kH, 2) = 1;
  const double along = (o.distance_noise * o.distance_noise + o.slip_rate * o.slip_max * o.slip_max / 3) * d;
  const double lateral = o.lateral_noise * o.lateral_noise * d;
  const double turn = o.heading_noise * o.heading_noise * d + o.turn_noise * o.turn_noise * std::abs(inc.dheading);
  const Eigen::Vector3d W(along, lateral, turn);
  Covariance Q = G * W.asDiagonal() * G.transpose();
  Q(kS, kS) += o.scale_walk * o.scale_walk * d;
  Q(kB, kB) += o.drift_walk * o.drift_walk * d;
  Q(kC, kC) += config_.compass_bias_sigma * config_.compass_bias_sigma * (1 - phi * phi);

  x_ = next;
  P_ = F * P_ * F.transpose() + Q;
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  counters_.distance += d;
  ++counters_.predictions;
  stamp(inc.time);
}

void PoseFilter::add_odometry(const OdometrySample& sample) {
  if (have_odometry_) predict(odometry_increment(last_odometry_, sample));
  last_odometry_ = sample;
  have_odometry_ = true;
  stamp(sample.time);
}

template <int M>
UpdateResult PoseFilter::update(const Eigen::Matrix<double, M, 1>& nu,
                                const Eigen::Matrix<double, M, kStates>& H,
                                const Eigen::Matrix<double, M, M>& R, double gate, double time) {
  using MatM = Eigen::Matrix<double, M, M>;
  UpdateResult r;
  const MatM S = H * P_ * H.transpose() + R;
  Eigen::LLT<MatM> llt(S);
  r.gate = gate;
  if (llt.info() != Eigen::Success) {
    r.mahalanobis2 = INFINITY;
    return r;
  }
  r.mahalanobis2 = nu.dot(llt.solve(nu));
  if (!(r.mahalanobis2 <= r.gate)) return r;
  const Eigen::Matrix<double, kStates, M> K = llt.solve(H * P_).transpose();  // P H^T S^-1
  x_ += K * nu;
  x_(kH) = wrap_angle(x_(kH));
  const Covariance IKH = Covariance::Identity() - K * H;
  P_ = IKH * P_ * IKH.transpose() + K * R * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  stamp(time);
  r.accepted = true;
  return r;
}

UpdateResult PoseFilter::update_gps(const GpsMeasurement& fix) {
  if (!std::isfinite(fix.x) || !std::isfinite(fix.y) || !std::isfinite(fix.sigma) || fix.sigma < 0) {
    throw bad_input("pose filter: GPS fix is not finite or has a negative sigma");
  }
  const double sigma = std::max(fix.sigma * config_.gps_sigma_scale, config_.gps_sigma_floor);
  const Eigen::Vector2d nu(fix.x - x_(kX), fix.y - x_(kY));
  Eigen::Matrix<double, 2, kStates> H = Eigen::Matrix<double, 2, kStates>::Zero();
  H(0, kX) = H(1, kY) = 1;
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * sigma * sigma;
  UpdateResult r = update<2>(nu, H, R, gate_gps_, fix.time);
  if (r.accepted) {
    ++counters_.gps_updates;
    gps_rejected_run_ = 0;
    return r;
  }
  ++counters_.gps_rejected;
  // Reacquisition: rejected fixes that agree with one another (within the gate of the
  // doubled innovation covariance) mean the estimate, not the GPS, has gone astray.
  const Eigen::Matrix2d S2 = 2 * (P_.topLeftCorner<2, 2>() + R);
  const Eigen::Vector2d dv = nu - gps_first_rejected_;
  const bool agrees = gps_rejected_run_ > 0 && dv.dot(S2.ldlt().solve(dv)) <= gate_gps_;
  if (!agrees) {
    gps_rejected_run_ = 1;
    gps_first_rejected_ = nu;
    return r;
  }
  ++gps_rejected_run_;
  if (config_.gps_reacquire_after == 0 || gps_rejected_run_ <= config_.gps_reacquire_after) return r;
  // Widen the position covariance by the innovation and its uncertainty, then update.
  P_.topLeftCorner<2, 2>() += nu * nu.transpose();
  const UpdateResult again = update<2>(nu, H, R, gate_gps_, fix.time);
  if (again.accepted) {
    --counters_.gps_rejected;
    ++counters_.gps_updates;
    ++counters_.gps_reacquired;
    gps_rejected_run_ = 0;
    r = again;
    r.reacquired = true;
  }
  return r;
}

UpdateResult PoseFilter::update_compass(const CompassMeasurement& reading) {
  if (!std::isfinite(reading.heading) || !std::isfinite(reading.sigma) || reading.sigma < 0) {
    throw bad_input("pose filter: compass reading is not finite or has a negative sigma");
  }
  const double sigma = std::max(reading.sigma, config_.compass_sigma_floor);
  Eigen::Matrix<double, 1, 1> nu;
  nu(0) = wrap_angle(reading.heading - x_(kH) - x_(kC));
  Eigen::Matrix<double, 1, kStates> H = Eigen::Matrix<double, 1, kStates>::Zero();
  H(0, kH) = H(0, kC) = 1;
  Eigen::Matrix<double, 1, 1> R;
  R(0) = sigma * sigma;
  const UpdateResult r = update<1>(nu, H, R, gate_compass_, reading.time);
  ++(r.accepted ? counters_.compass_updates : counters_.compass_rejected);
  return r;
}

UpdateResult PoseFilter::update_pose(const PlanarPoseMeasurement& m) {
  if (!std::isfinite(m.pose.x) || !std::isfinite(m.pose.y) || !std::isfinite(m.pose.heading)) {
    throw bad_input("pose filter: pose measurement is not finite");
  }
  if (!positive_definite<3>(m.covariance)) {
    throw bad_input("pose filter: pose measurement covariance is not symmetric positive definite");
  }
  const Eigen::Vector3d nu(m.pose.x - x_(kX), m.pose.y - x_(kY), wrap_angle(m.pose.heading - x_(kH)));
  Eigen::Matrix<double, 3, kStates> H = Eigen::Matrix<double, 3, kStates>::Zero();
  H(0, kX) = H(1, kY) = H(2, kH) = 1;
  const UpdateResult r = update<3>(nu, H, m.covariance, gate_pose_, m.time);
  ++(r.accepted ? counters_.pose_updates : counters_.pose_rejected);
  return r;
}

UpdateResult PoseFilter::update_pose(const Pose& T_world_scan, const PoseCovariance& covariance,
                                     double mount_height, double time) {
  return update_pose(planar_measurement(T_world_scan, covariance, mount_height, time));
}

PoseEstimate PoseFilter::estimate() const {
  PoseEstimate e = counters_;
  e.x = x_(kX);
  e.y = x_(kY);
  e.heading = x_(kH);
  e.covariance = P_.topLeftCorner<3, 3>();
  return e;
}

OdometryCalibration PoseFilter::calibration() const {
  auto sd = [this](int i) { return std::sqrt(std::max(0.0, P_(i, i))); };
  return {x_(kS), sd(kS), x_(kB), sd(kB), x_(kC), sd(kC)};
}

}  // namespace vantage::localization
