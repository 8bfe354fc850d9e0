# The hw interfaces over ROS 1, rosbag import/export (issue 18; DESIGN.md: the only module
# that sees ROS). Built when cmake/VantageRos.cmake finds Debian's ROS 1.
vantage_module(ros PUBLIC_DEPS vantage::hw vantage::storage vantage_ros_deps
  PRIVATE_DEPS TBB::tbb)
# ROS 1's generated message headers use std::allocator<void>::rebind, which C++20 removed:
# this module (and only it) is C++17.
set_target_properties(vantage_ros PROPERTIES CXX_STANDARD 17)
