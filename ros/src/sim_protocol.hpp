#pragma once
// What the simulator served over ROS (sim_node.cpp) and a RosRobot reading it
// (ros_robot.cpp) add to the standard interfaces, so that a mission over ROS sees what it
// sees in process. Both sides use this file, so that what one writes the other reads:
//  - stamps: robot time in whole nanoseconds after a clock origin of whole seconds (the
//    simulator's clock runs on a nanosecond grid), so a time comes back to the bit;
//  - the move_base result's text and the scan service's answer carry what the standard
//    messages do not (the distance, the steps, the end time, where a block stopped it);
//    another base's texts parse as "nothing said";
//  - a scan with settings (vantage_msgs/Scan, ros/srv/Scan.srv) carries hw::ScanSettings
//    field for field;
//  - the reader acknowledges each control step (its feedback) on kStepAckTopic
//    (std_msgs/UInt64, the steps of the current goal taken), and the node takes its next
//    step only then. A reader that does not publish there (RViz) is not waited for.
#include <cstdint>
#include <string>

#include <ros/time.h>
#include <vantage_msgs/Scan.h>

#include "vantage/hw/robot.hpp"
#include "vantage/hw/sensors.hpp"

namespace vantage::ros {

inline constexpr const char* kStepAckTopic = "/vantage_sim/step_ack";
inline constexpr double kStepAckTimeout = 10.0;  ///< wall seconds before the node goes on alone
inline constexpr const char* kClockOriginParam = "/vantage_sim/clock_origin";

::ros::Time stamp_of_ns(std::int64_t ns, std::int64_t origin_s);
std::int64_t ns_of_stamp(const ::ros::Time& t, std::int64_t origin_s);
/// Robot seconds (on the nanosecond grid) as nanoseconds, and back.
std::int64_t ns_of_seconds(double t);
double seconds_of_ns(std::int64_t ns);

/// What a goal's result text says.
struct GoalReport {
  bool has_distance = false, has_obstacle = false, has_end = false;
  double distance = 0;      ///< metres driven
  std::int64_t end_ns = 0;  ///< robot time at the end
  std::size_t steps = 0;    ///< control steps (feedback messages) of the goal
  Point2 stopped_at{0, 0}, obstacle_at{0, 0};
  std::string what, reason;
};
std::string format_goal_report(const hw::FollowResult& r, std::size_t steps, std::int64_t end_ns);
GoalReport parse_goal_report(const std::string& text);

/// The scan service's answer: its cloud's stamp and the robot time after the scan
/// (nanoseconds; -1 when another driver's answer says nothing of them).
std::string format_scan_answer(std::int64_t cloud_ns, std::int64_t now_ns);
void parse_scan_answer(const std::string& text, std::int64_t& cloud_ns, std::int64_t& now_ns);

/// A scan's settings as the settings service's request (ros/srv/Scan.srv), and back.
vantage_msgs::Scan::Request scan_request(const hw::ScanSettings& s);
hw::ScanSettings scan_settings(const vantage_msgs::Scan::Request& q);

}  // namespace vantage::ros
