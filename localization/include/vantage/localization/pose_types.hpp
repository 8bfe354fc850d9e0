#pragma once
// Plain types of the pose fusion (seed section 4.2.4: "odometry and GPS are the primary
// localization tools", supplemented by a compass and by the precise pose from matching
// against the model) and the small functions around them: angle wrapping, odometry
// increments, chi-square quantiles for gating and consistency tests, and the conversion
// between the filter's planar estimate and the 6-DoF pose + covariance the scan store
// records (storage/scan_store.hpp, PoseCovariance).
//
// Frames (as in hw/sensors.hpp, which this module does not include: the jobs/ layer copies
// hw readings into these structs): world = the site map's local frame, x east, y north,
// z up, metres. Robot frame: x forward, z up, origin on the ground; heading = angle from
// world x to robot x, counter-clockwise, radians. The scanner sits `mount_height` straight
// above the robot origin; the GPS antenna is at the robot origin in x, y.
//
// Every function here is pure and thread-safe.
#include <Eigen/Core>
#include <cstdint>

#include "vantage/storage/pose.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage::localization {

/// Wraps an angle to [-pi, pi).
double wrap_angle(double a) noexcept;

/// A planar pose in the world frame: metres, metres, radians.
struct PlanarPose {
  double x = 0, y = 0, heading = 0;
};

/// One odometry reading: the dead-reckoned pose in the odometry's own frame (it drifts;
/// only differences between readings are used), robot clock in seconds.
struct OdometrySample {
  double x = 0, y = 0, heading = 0;
  double time = 0;
};

/// Motion between two odometry readings expressed in the robot frame at the first one:
/// (dx, dy) metres, dheading radians (wrapped), `time` the second reading's time.
struct OdometryIncrement {
  double dx = 0, dy = 0, dheading = 0;
  double time = 0;
};

/// The increment from `from` to `to`: R(-from.heading) * (to.xy - from.xy), wrapped
/// heading difference. Exact for any path, so composing the increments from a true start
/// reproduces the odometry's trajectory shape.
OdometryIncrement odometry_increment(const OdometrySample& from, const OdometrySample& to) noexcept;

/// A GPS fix of the antenna (at the robot origin in x, y), world frame, with the fix's
/// expected horizontal error `sigma` (1 sigma per axis, metres).
struct GpsMeasurement {
  double x = 0, y = 0;
  double sigma = 0;
  double time = 0;
};

/// A compass heading (world convention, radians) with its stated white-noise sigma. The
/// bias near steel structures is not in `sigma`: PoseFilterConfig::compass_bias_sigma
/// allows for it.
struct CompassMeasurement {
  double heading = 0;
  double sigma = 0;
  double time = 0;
};

/// A planar pose measurement (e.g. from registering a scan, the seed's precise
/// localization) with the covariance of (x, y, heading).
struct PlanarPoseMeasurement {
  PlanarPose pose{};
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  double time = 0;
};

/// What the filter reports: the robot's planar pose in the world frame, the 3x3
/// covariance of (x, y, heading) (marginal: it includes what the filter does not know
/// about the odometry's calibration), the time of the last input, and counters.
struct PoseEstimate {
  double x = 0, y = 0, heading = 0;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double time = 0;
  double distance = 0;  ///< metres of odometry translation predicted so far
  std::int64_t predictions = 0;
  std::int64_t gps_updates = 0, gps_rejected = 0, gps_reacquired = 0;
  std::int64_t compass_updates = 0, compass_rejected = 0;
  std::int64_t pose_updates = 0, pose_rejected = 0;

  PlanarPose pose() const noexcept { return {x, y, heading}; }
};

/// Normalised estimation error squared of `estimate` against the true pose:
/// e^T P^-1 e with e = (x, y, wrapped heading) errors; chi-square with 3 degrees of
/// freedom when the filter is consistent. +inf when the covariance is singular.
double nees(const PoseEstimate& estimate, const PlanarPose& truth);

/// Chi-square cumulative distribution P(X <= x) for `dof` >= 1 degrees of freedom.
double chi_square_cdf(double x, int dof);
/// Inverse of chi_square_cdf: the x with P(X <= x) = p, p in (0, 1); BadInput otherwise.
double chi_square_quantile(int dof, double p);

/// How to lift the planar estimate to the scanner's 6-DoF pose.
struct ScanPoseConfig {
  double mount_height = 1.0;  ///< scanner origin above the robot origin, metres (Scanner::mount_height)
  double ground_z = 0;        ///< world z of the ground under the robot, metres
  double z_sigma = 0.1;       ///< metres: uncertainty of ground_z (uneven ground)
  double roll_sigma = 0.02;   ///< radians: the robot is assumed level, within this
  double pitch_sigma = 0.02;  ///< radians
  /// BadInput naming the field: finite values, heights and sigmas >= 0.
  void validate() const;
};

/// The scanner pose and its covariance for a scan taken at `estimate`: what the store
/// records as the scan's initial pose (ScanMetadata::pose and ::covariance).
struct ScanPoseEstimate {
  Pose T_world_scan = Pose::Identity();
  PoseCovariance covariance = PoseCovariance::Zero();
};

/// T_world_scan = translation (x, y, ground_z + mount_height), rotation Rz(heading).
/// Covariance in PoseCovariance's order (x, y, z, rx, ry, rz; world axes): rz and the
/// x, y rows come from the estimate; z from z_sigma; rx, ry from roll/pitch turned into
/// the world frame by the heading; a tilt r also moves the scanner origin by
/// r x (0, 0, mount_height), which couples x with ry and y with rx.
ScanPoseEstimate scan_pose(const PoseEstimate& estimate, const ScanPoseConfig& config);

/// The planar measurement of the robot implied by a 6-DoF scanner pose and its
/// covariance (e.g. a registration result): robot origin = t - R (0, 0, mount_height),
/// heading = yaw of R, covariance of (x, y, heading) by first-order propagation (entries
/// 0, 1, 5 with the tilt coupling undone). The inverse of scan_pose for a level scan.
/// BadInput when the covariance is not finite or its planar part is not positive definite.
PlanarPoseMeasurement planar_measurement(const Pose& T_world_scan, const PoseCovariance& covariance,
                                         double mount_height, double time);

}  // namespace vantage::localization
