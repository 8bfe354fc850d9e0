# The hw interfaces over ROS 1, rosbag import/export (issue 18; DESIGN.md: the only module
# that sees ROS). Built when cmake/VantageRos.cmake finds Debian's ROS 1.

# vantage_msgs: ROS has no standard WiFi message (msg/WifiScan.msg) nor a scan service
# that takes settings (srv/Scan.srv). Their C++ headers come from Debian's gencpp at build
# time, as catkin would make them.
set(_msg_out "${CMAKE_CURRENT_BINARY_DIR}/msg_include/vantage_msgs")
set(_msg_headers)
foreach(_def msg/WifiScan.msg srv/Scan.srv)
  get_filename_component(_name "${_def}" NAME_WE)
  add_custom_command(
    OUTPUT "${_msg_out}/${_name}.h"
    COMMAND /usr/bin/python3 /usr/lib/gencpp/gen_cpp.py "${CMAKE_CURRENT_SOURCE_DIR}/${_def}"
            -Ivantage_msgs:${CMAKE_CURRENT_SOURCE_DIR}/msg -Istd_msgs:/usr/share/std_msgs/msg
            -p vantage_msgs -o "${_msg_out}" -e /usr/share/gencpp
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${_def}"
    COMMENT "Generating vantage_msgs/${_name}.h (gencpp)")
  list(APPEND _msg_headers "${_msg_out}/${_name}.h")
endforeach()
add_custom_target(vantage_ros_msgs DEPENDS ${_msg_headers})

vantage_module(ros PUBLIC_DEPS vantage::hw vantage::storage vantage_ros_deps
  PRIVATE_DEPS TBB::tbb nlohmann_json::nlohmann_json)
add_dependencies(vantage_ros vantage_ros_msgs)
target_include_directories(vantage_ros PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/msg_include")
# ROS 1's generated message headers use std::allocator<void>::rebind, which C++20 removed:
# this module (and only it) is C++17.
set_target_properties(vantage_ros PROPERTIES CXX_STANDARD 17)
