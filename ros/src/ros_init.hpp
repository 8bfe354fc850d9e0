#pragma once
// ros::init once per process (roscpp allows one node per process), without roscpp's SIGINT
// handler: the CLI's own handler stops a command after its step.
#include <string>

namespace vantage::ros {

/// Calls ros::init with `name` unless the process has; later calls do nothing.
void ensure_ros_init(const std::string& name);

}  // namespace vantage::ros
