#pragma once
// The simulator served as a ROS robot (issue 18, `vantage sim ros`): the interfaces a
// RosRobot uses (ros_robot.hpp, RosConfig's names), with the simulator's clock as ROS time
// (on /clock, and in every stamp: the simulator's seconds plus `clock_origin`).
//   move_base action  drives the simulator: along the path last received on plan_topic when
//                     the goal carries its stamp and ends where it does, else straight to
//                     the goal; feedback every control step; SUCCEEDED, ABORTED (blocked:
//                     the text says where and by what) or PREEMPTED (cancelled);
//   scan service      one scan with the node's ScanSettings; its cloud on cloud_topic (the
//                     per-point "time" field) before the answer, which names its stamp;
//   scan_settings_service  the same with the request's settings (vantage_msgs/Scan), as
//                     the mission asks for its short looks and its own resolution;
//   topics            odometry and tf (odom -> base_link, base_link -> scanner static) every
//                     control step; GPS (NavSatFix, through the site's projection) and the
//                     compass (Imu) once a second of robot time and after each goal and
//                     scan; the panorama (Image) and WiFi after each goal and scan; the
//                     true pose on ground_truth_topic.
// One thread: the node spins its own callback queue between control steps.
#include <atomic>
#include <cstdint>
#include <functional>

#include "vantage/hw/sensors.hpp"
#include "vantage/hw/simulator.hpp"
#include "vantage/ros/ros_config.hpp"
#include "vantage/storage/site_map.hpp"

namespace vantage::ros {

struct SimNodeOptions {
  RosConfig names;
  hw::ScanSettings scan{};
  /// How the served scanner is mounted on base_link besides its height (which is the
  /// simulator's): a rotation and a horizontal offset. The node publishes it on tf and its
  /// clouds in that frame, as a driver of a scanner mounted so would; identity: on the axis.
  Pose scanner_mount = Pose::Identity();
  double speed = 1.0;           ///< metres per second along a goal's path
  std::int64_t clock_origin = 1000000000;  ///< ROS seconds of the simulator's time 0 (stamps must not be 0)
  /// Robot seconds per wall second while driving (1: real time); 0: as fast as it computes.
  /// The parameter /vantage_sim/real_time_factor, read at each goal, overrides it.
  double real_time_factor = 0;
  std::function<void()> ready{};  ///< called once the node serves everything
};

/// Serves `sim` until `stop` is set or ROS shuts down. DeviceError when the master is not
/// reachable. `frame` is the site map's (its geodetic origin, else RosConfig's datum).
void serve_simulator(hw::Simulator& sim, const MapFrame& frame, const SimNodeOptions& options,
                     const std::atomic<bool>& stop);

}  // namespace vantage::ros
