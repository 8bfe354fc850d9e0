#pragma once
// The mission's localization (seed section 4.2.4): the pose filter fed from the robot's
// odometry every control step and from GPS and compass once a second, the scan's initial
// pose with its covariance, and registration results entering as pose measurements.
#include <memory>
#include <optional>

#include "mission_state.hpp"
#include "vantage/hw/robot.hpp"
#include "vantage/localization/pose_filter.hpp"

namespace vantage::jobs::mission {

class Localizer {
 public:
  /// Starts at the pose where the robot was put down, known to `sigma_xy` metres and
  /// `sigma_heading` radians.
  Localizer(hw::Robot& robot, const localization::PlanarPose& start, double sigma_xy,
            double sigma_heading);
  ~Localizer();

  /// Called at every control step while driving: odometry, and GPS + compass when a
  /// second of robot time has passed since they were last read.
  void on_control_step();
  /// Reads GPS and compass now (before a scan).
  void read_absolute_sensors();
  localization::PoseEstimate estimate() const;
  /// The scan's initial pose and covariance at the current estimate.
  localization::ScanPoseEstimate scan_pose() const;

  /// Marks the odometry reading at a scan, so that its registration, arriving later
  /// (the robot drives on meanwhile), can be carried to the present by odometry.
  void mark_scan(std::int64_t scan_id);
  /// A registered scan pose with its covariance, as a pose measurement: the pose at the
  /// scan composed with the odometry increment since (its covariance grown by the
  /// odometry noise of that increment). Returns whether the gate accepted it.
  bool add_registration(std::int64_t scan_id, const Pose& T_world_scan,
                        const PoseCovariance& covariance);

  /// A planar pose of the robot measured now (a scan-to-map match), as a pose
  /// measurement; returns whether the filter took it. When the gate rejects it and
  /// `reset` is set (the robot met a wall its map puts elsewhere: the estimate is known
  /// to be wrong), the filter's pose is reset to the fix with the fix's covariance.
  bool add_pose_fix(const localization::PlanarPose& pose, const Eigen::Matrix3d& covariance, bool reset);

  FilterState save() const;
  void load(const FilterState& state);

 private:
  hw::Robot& robot_;
  std::unique_ptr<localization::PoseFilter> filter_;
  double last_absolute_ = -1e9;  ///< robot time of the last GPS/compass read
  /// The ground's height under the robot from the last GPS fix (its z less the
  /// antenna's height); none when that read had no fix.
  std::optional<double> ground_fix_;
  nlohmann::json marks_ = nlohmann::json::object();  ///< scan id -> odometry at the scan
};

}  // namespace vantage::jobs::mission
