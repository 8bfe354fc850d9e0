#pragma once
// The names and limits of the ROS interface (issue 18): topics, the scan service, the
// move_base action, frames and timeouts, shared by the robot behind ROS (ros_robot.hpp) and
// the simulator served as one (sim_node.hpp). Read from a JSON file (`--robot ros:FILE`,
// `vantage sim ros --config FILE`); every key is optional, the defaults match common
// drivers (REP 105 frames, move_base, a NavSatFix on /fix, an IMU on /imu/data).
#include <string>

#include "vantage/ros/obstacle_ahead.hpp"
#include "vantage/storage/site_map.hpp"

namespace vantage::ros {

struct RosConfig {
  std::string odom_topic = "/odom";               ///< nav_msgs/Odometry
  std::string fix_topic = "/fix";                 ///< sensor_msgs/NavSatFix
  std::string imu_topic = "/imu/data";            ///< sensor_msgs/Imu (its orientation's yaw is the heading)
  std::string image_topic = "/camera/image_raw";  ///< sensor_msgs/Image (the omnidirectional panorama)
  std::string wifi_topic = "/wifi";               ///< vantage_msgs/WifiScan (ros/msg/WifiScan.msg)
  std::string cloud_topic = "/points";            ///< sensor_msgs/PointCloud2, one per full 360 deg scan
  std::string plan_topic = "/vantage/plan";       ///< nav_msgs/Path: the whole path before its goal
  std::string ground_truth_topic = "/vantage_sim/ground_truth";  ///< nav_msgs/Odometry (simulator only)
  std::string scan_service = "/vantage/scan";     ///< std_srvs/Trigger: one full scan, then its cloud
  /// vantage_msgs/Scan (ros/srv/Scan.srv): one scan with given settings, used when the
  /// robot serves it (the simulator does); else the Trigger scan, cropped. "": never.
  std::string scan_settings_service = "/vantage/scan_settings";
  std::string move_base_action = "move_base";     ///< move_base_msgs/MoveBaseAction
  std::string map_frame = "map", odom_frame = "odom", base_frame = "base_link", scanner_frame = "scanner";
  /// Send the whole path on plan_topic before one goal at its end (a base that follows a
  /// given path); false: one move_base goal per waypoint, as plain move_base takes them.
  bool send_path = true;
  double connect_timeout_s = 10;  ///< for the master, the action server and the service
  double scan_timeout_s = 120;    ///< the service's answer plus its cloud
  double sensor_timeout_s = 2;    ///< the first message of a sensor topic
  double goal_timeout_s = 0;      ///< one goal; 0: none (the base's own)
  /// The site frame's geodetic datum for NavSatFix when the site map is in local metres
  /// (degrees, metres); a lon/lat map uses its own origin.
  double datum_lon = 0, datum_lat = 0, datum_alt = 0;
  double antenna_height = 1.5;          ///< GPS antenna above the ground, metres
  double default_gps_sigma = 3.0;       ///< metres, when a fix states no covariance
  double default_compass_sigma = 0.05;  ///< radians, when the IMU states no yaw variance
  /// The robot's body, for the obstacle of a goal move_base aborted without saying where:
  /// robot_half_width, clearance, body_height, obstacle_reach (metres).
  BodyShape body{};
  void validate() const;  ///< BadInput naming the key
  /// The geodetic frame NavSatFix fixes are placed in: the site's when it is in lon/lat,
  /// else a transverse Mercator at the datum.
  MapFrame geodetic_frame(const MapFrame& site) const;
};

/// Reads `path` (JSON; keys as the fields above). BadInput naming the file and the key
/// for an unknown key or a value of the wrong type.
RosConfig load_ros_config(const std::string& path);

}  // namespace vantage::ros
