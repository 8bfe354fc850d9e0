#pragma once
// What the simulator served over ROS (sim_node.cpp) and a RosRobot reading it
// (ros_robot.cpp) add to the standard interfaces, so that a mission over ROS sees what it
// sees in process: the reader acknowledges each control step (its feedback) on this topic
// (std_msgs/UInt64, the steps of the current goal taken), and the node takes its next step
// only then. A reader that does not publish here (RViz, another driver) is not waited for.
namespace vantage::ros {

inline constexpr const char* kStepAckTopic = "/vantage_sim/step_ack";
inline constexpr double kStepAckTimeout = 10.0;  ///< wall seconds before the node goes on alone

}  // namespace vantage::ros
