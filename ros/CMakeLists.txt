# The hw interfaces over ROS 1, rosbag import/export (issue 18; DESIGN.md: the only module
# that sees ROS). Built when cmake/VantageRos.cmake finds Debian's ROS 1.

# vantage_msgs/WifiScan (msg/WifiScan.msg): ROS has no standard WiFi message. Its C++
# header comes from Debian's gencpp at build time, as catkin would make it.
set(_msg_out "${CMAKE_CURRENT_BINARY_DIR}/msg_include/vantage_msgs")
add_custom_command(
  OUTPUT "${_msg_out}/WifiScan.h"
  COMMAND /usr/bin/python3 /usr/lib/gencpp/gen_cpp.py "${CMAKE_CURRENT_SOURCE_DIR}/msg/WifiScan.msg"
          -Ivantage_msgs:${CMAKE_CURRENT_SOURCE_DIR}/msg -Istd_msgs:/usr/share/std_msgs/msg
          -p vantage_msgs -o "${_msg_out}" -e /usr/share/gencpp
  DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/msg/WifiScan.msg"
  COMMENT "Generating vantage_msgs/WifiScan.h (gencpp)")
add_custom_target(vantage_ros_msgs DEPENDS "${_msg_out}/WifiScan.h")

vantage_module(ros PUBLIC_DEPS vantage::hw vantage::storage vantage_ros_deps
  PRIVATE_DEPS TBB::tbb nlohmann_json::nlohmann_json)
add_dependencies(vantage_ros vantage_ros_msgs)
target_include_directories(vantage_ros PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/msg_include")
# ROS 1's generated message headers use std::allocator<void>::rebind, which C++20 removed:
# this module (and only it) is C++17.
set_target_properties(vantage_ros PROPERTIES CXX_STANDARD 17)
