#pragma once
// Pose fusion (seed section 4.2.4): an extended Kalman filter over the robot's planar
// pose. Odometry predicts, GPS fixes and compass headings correct, and the precise pose
// from registering a scan against the model enters as a pose measurement with its
// covariance. Every measurement is gated by its Mahalanobis distance against a
// chi-square quantile, so a GPS multipath jump is rejected, not followed. When GPS drops
// out the estimate continues on odometry and its covariance grows.
//
// State. The pose (x, y, heading) is what the filter reports, with its 3x3 covariance.
// Internally the state also carries three slowly varying nuisance terms, because the
// odometry and compass errors are not white (the seed: "odometry can be problematic
// because of slippage"; hw/sim_models.hpp draws a scale error and a heading drift rate
// once per run, and the compass bias near steel changes only with position):
//   s  odometry distance scale error   (odometry distance = (1 + s) * true distance)
//   b  odometry heading drift rate     (rad per metre driven)
//   c  compass bias                    (first-order Gauss-Markov in distance driven)
// While GPS is available they are estimated, so a dropout is bridged by calibrated
// odometry; and the reported pose covariance grows with distance squared during a
// dropout, as the true error of a biased odometry does, rather than with distance.
// Setting their sigmas and walks to 0 gives the plain 3-state EKF.
//
// Process model (one odometry increment (dx, dy, dh) in the robot frame, d = |(dx, dy)|,
// see OdometryNoise for the noise terms):
//   delta = b d,  (u, v) = Rot(-delta / 2) (dx, dy) / (1 + s)
//   x += cos(h) u - sin(h) v,  y += sin(h) u + cos(h) v,  h = wrap(h + dh - delta)
//   c *= exp(-d / compass_bias_distance)
// Measurements: GPS z = (x, y) + N(0, sigma^2 I); compass z = h + c + N(0, sigma^2);
// pose z = (x, y, h) + N(0, R). Angles in innovations are wrapped to [-pi, pi).
// Updates use the Joseph form P = (I - KH) P (I - KH)^T + K R K^T (Bar-Shalom, Li,
// Kirubarajan, "Estimation with Applications to Tracking and Navigation", 2001, ch. 5)
// for a covariance that stays symmetric positive semi-definite.
//
// Measurements are applied to the current state: feed the odometry up to a measurement's
// time first (the robot's sensors are read together at one control step).
//
// Thread-safety: a PoseFilter is a plain value; use one from one thread at a time.
#include <Eigen/Core>
#include <vector>

#include "vantage/localization/pose_types.hpp"

namespace vantage::localization {

/// Odometry error model. Defaults match hw::OdometryModel (hw/sim_models.hpp) so that the
/// filter is consistent with the simulator; for a real robot, calibrate them.
/// lateral_noise and turn_noise are not in hw::OdometryModel (its turns are exact): small
/// allowances for a real base. The simulator caps one slip at one control step's travel,
/// so at 1 m/s and 0.1 s steps its slips match slip_max = 0.153 (the default 0.3 is then
/// conservative: see test/localization/pose_filter_tour.hpp, effective_slip_max).
struct OdometryNoise {
  double distance_noise = 0.005;  ///< white distance noise, metres per sqrt(metre)
  double lateral_noise = 0.001;   ///< white sideways noise, metres per sqrt(metre)
  double heading_noise = 0.001;   ///< white heading noise, radians per sqrt(metre)
  double turn_noise = 0.001;      ///< heading noise of turning, radians per sqrt(radian)
  /// Slips: events per metre and the most true motion one loses (metres). They enter as
  /// extra along-track variance slip_rate * slip_max^2 / 3 per metre (a uniform loss).
  double slip_rate = 0.01;
  double slip_max = 0.3;
  double scale_sigma = 0.01;   ///< prior sigma of the scale error s (fraction)
  double drift_sigma = 0.001;  ///< prior sigma of the drift rate b, radians per metre
  double scale_walk = 1e-4;    ///< random walk of s, per sqrt(metre)
  double drift_walk = 1e-5;    ///< random walk of b, radians per metre per sqrt(metre)
};

struct PoseFilterConfig {
  OdometryNoise odometry{};
  /// GPS: the fix's sigma is multiplied by gps_sigma_scale and never taken below
  /// gps_sigma_floor (metres), because a receiver's stated accuracy is optimistic.
  double gps_sigma_scale = 1.0;
  double gps_sigma_floor = 0.01;
  /// Compass: stationary sigma of its bias near steel (radians; 0.05 = 2.9 deg; the
  /// simulator's bias is 10 deg at a facade, decaying with a 5 m e-folding distance) and
  /// the distance driven over which the bias decorrelates (metres).
  double compass_bias_sigma = 0.05;
  double compass_bias_distance = 20.0;
  /// A fix's stated sigma below this is raised to it (radians).
  double compass_sigma_floor = 0.002;
  /// Gates: a measurement whose Mahalanobis distance squared exceeds the chi-square
  /// quantile of this probability (2 dof GPS, 1 compass, 3 pose) is rejected.
  double gate_probability = 0.999;
  /// After this many consecutive rejected GPS fixes whose innovations agree with one
  /// another, the next agreeing fix is accepted with the position covariance widened to
  /// cover the innovation: the filter, not the GPS, is wrong (wheel slips cluster now and
  /// then: three within a second put the estimate 0.3 m off while it claims 2 cm). A
  /// multipath jump shorter than this is rejected; a multipath offset that persists
  /// longer is followed. 0 = never.
  int gps_reacquire_after = 5;
  /// BadInput naming the field: sigmas and noises finite and >= 0, distances > 0,
  /// gate_probability in (0.5, 1), gps_reacquire_after >= 0.
  void validate() const;
};

/// The outcome of one measurement update.
struct UpdateResult {
  bool accepted = false;
  double mahalanobis2 = 0;  ///< innovation^T S^-1 innovation
  double gate = 0;          ///< the chi-square threshold it was compared with
  bool reacquired = false;  ///< GPS only: accepted by the reacquisition rule
};

/// The nuisance part of the state with its standard deviations.
struct OdometryCalibration {
  double scale = 0, scale_sigma = 0;              ///< s
  double drift = 0, drift_sigma = 0;              ///< b, rad/m
  double compass_bias = 0, compass_bias_sigma = 0;  ///< c, rad
};

class PoseFilter {
 public:
  static constexpr int kStates = 6;  ///< x, y, heading, s, b, c
  using State = Eigen::Matrix<double, kStates, 1>;
  using Covariance = Eigen::Matrix<double, kStates, kStates>;

  /// Starts at `initial` with the 3x3 covariance of (x, y, heading) (symmetric positive
  /// semi-definite) at robot time `time`; the nuisance states start at 0 with their
  /// prior sigmas. BadInput naming the bad config field or the bad initial value.
  PoseFilter(const PoseFilterConfig& config, const PlanarPose& initial,
             const Eigen::Matrix3d& covariance, double time = 0);

  /// Prediction by one odometry increment (robot frame at the current pose).
  void predict(const OdometryIncrement& increment);
  /// Convenience: predicts by the increment from the previous sample passed here; the
  /// first sample (or the first after restart_odometry()) only sets the reference.
  void add_odometry(const OdometrySample& sample);
  /// Forget the odometry reference (call when the odometry is reset).
  void restart_odometry() noexcept { have_odometry_ = false; }

  UpdateResult update_gps(const GpsMeasurement& fix);
  UpdateResult update_compass(const CompassMeasurement& reading);
  /// Precise localization: a planar pose with its covariance (positive definite).
  /// BadInput when the measurement is not finite or its covariance is not positive definite.
  UpdateResult update_pose(const PlanarPoseMeasurement& measurement);
  /// The same for a 6-DoF scanner pose and its PoseCovariance (a registration result),
  /// reduced by planar_measurement().
  UpdateResult update_pose(const Pose& T_world_scan, const PoseCovariance& covariance,
                           double mount_height, double time);

  PoseEstimate estimate() const;
  /// The process model alone (no noise): the state after `increment` from `x` and, when
  /// `jacobian` is given, d(new state)/d(state). Exposed for tests and tools.
  static State propagate(const State& x, const OdometryIncrement& increment,
                         double compass_bias_distance, Covariance* jacobian = nullptr);
  OdometryCalibration calibration() const;
  const State& state() const noexcept { return x_; }
  const Covariance& covariance() const noexcept { return P_; }
  const PoseFilterConfig& config() const noexcept { return config_; }

  /// Everything that changes as the filter runs (not the config): for mission
  /// checkpoints. restore(snapshot()) on a filter of the same config continues exactly
  /// as the original would.
  struct Snapshot {
    State state = State::Zero();
    Covariance covariance = Covariance::Zero();
    PoseEstimate counters{};  ///< time, distance and counters (pose fields ignored)
    OdometrySample last_odometry{};
    bool have_odometry = false;
    int gps_rejected_run = 0;
    Eigen::Vector2d gps_first_rejected = Eigen::Vector2d::Zero();
  };
  Snapshot snapshot() const;
  /// BadInput when the snapshot is not finite or its covariance is not symmetric.
  void restore(const Snapshot& snapshot);

 private:
  template <int M>
  UpdateResult update(const Eigen::Matrix<double, M, 1>& innovation,
                      const Eigen::Matrix<double, M, kStates>& H,
                      const Eigen::Matrix<double, M, M>& R, double gate, double time);
  void stamp(double time) noexcept;

  PoseFilterConfig config_;
  State x_ = State::Zero();
  Covariance P_ = Covariance::Zero();
  PoseEstimate counters_{};  ///< time, distance and counters (pose fields unused)
  double gate_gps_ = 0, gate_compass_ = 0, gate_pose_ = 0;
  OdometrySample last_odometry_{};
  bool have_odometry_ = false;
  // Consecutive rejected GPS innovations, for the reacquisition rule.
  int gps_rejected_run_ = 0;
  Eigen::Vector2d gps_first_rejected_ = Eigen::Vector2d::Zero();
};

/// A snapshot as a flat list of numbers (for JSON checkpoints): a format version (1),
/// the state (6), the covariance (36, row-major), time, distance, the eight counters,
/// the last odometry sample (x, y, heading, time), have_odometry, the GPS rejection run
/// and its first innovation (2): 61 numbers.
std::vector<double> snapshot_to_numbers(const PoseFilter::Snapshot& snapshot);
/// The inverse; BadInput naming the problem for a wrong length or version.
PoseFilter::Snapshot snapshot_from_numbers(const std::vector<double>& numbers);

}  // namespace vantage::localization
