#pragma once
// A robot behind ROS 1 (issue 18): hw::Robot and every sensor of hw/sensors.hpp over the
// standard interfaces (RosConfig names them):
//   drive     move_base_msgs/MoveBaseAction: the path on a nav_msgs/Path first, then one goal
//             at its end (send_path), or one goal per waypoint; feedback is the progress;
//             ABORTED is blocked (the obstacle from the result's text when the base says
//             where, else just ahead), a cancelled goal is stopped;
//   scan      a std_srvs/Trigger service that starts a full scan, then the PointCloud2 that
//             follows it (its per-point "time" kept), within scan_timeout_s;
//   sensors   the latest nav_msgs/Odometry, NavSatFix (through the site's projection),
//             Imu heading, Image and vantage_msgs/WifiScan;
//   frames    the scanner's mount height from tf (base_frame -> the cloud's frame).
// A timeout or a lost connection is a DeviceError, which the mission retries or skips.
//
// No threads of its own: callbacks run when a call waits for an answer, on a private
// callback queue. One thread uses the robot at a time (hw/sensors.hpp); stop() may be
// called from any thread. ros::init is called here when the process has not called it.
#include <memory>

#include "vantage/hw/robot.hpp"
#include "vantage/ros/ros_config.hpp"
#include "vantage/storage/site_map.hpp"

namespace vantage::ros {

class RosRobot final : public hw::Robot {
 public:
  /// Connects to the ROS master (ROS_MASTER_URI) and waits for the action server and the
  /// scan service; DeviceError (not_ready) naming what did not answer within
  /// connect_timeout_s. `frame` is the site map's (its geodetic origin places GPS fixes).
  RosRobot(const RosConfig& config, const MapFrame& frame);
  ~RosRobot() override;

  hw::FollowResult follow(const std::vector<Point2>& path, const hw::FollowOptions& options) override;
  void stop() override;
  double time() const override;  ///< the latest odometry's stamp, seconds
  hw::Scanner& scanner() override;
  hw::Odometry& odometry() override;
  hw::Gps& gps() override;
  hw::Compass& compass() override;
  hw::OmniCamera& camera() override;
  hw::WifiScanner& wifi() override;

  /// The robot's true pose from the ground-truth topic, when something publishes one (a
  /// simulator); nullopt otherwise.
  std::optional<Pose> ground_truth() override;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace vantage::ros
