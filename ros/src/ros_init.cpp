#include "ros_init.hpp"

#include <ros/ros.h>

#include <mutex>

namespace vantage::ros {

void ensure_ros_init(const std::string& name) {
  static std::mutex m;
  const std::lock_guard<std::mutex> lock(m);
  if (::ros::isInitialized()) return;
  ::ros::M_string remappings;
  ::ros::init(remappings, name, ::ros::init_options::NoSigintHandler | ::ros::init_options::AnonymousName);
}

}  // namespace vantage::ros
