# Finds Debian's ROS 1 (ros-core-dev, rosbag, tf2, actionlib and the message packages) and
# defines the INTERFACE target vantage_ros_deps; sets VANTAGE_WITH_ROS OFF when a part is
# missing, saying which.
#
# Debian ships catkin-style CMake configs, but rosbag's pulls in pluginlib, which Debian
# builds for ROS 2 (ament, not importable from a plain CMake project), so the headers and
# libraries are found here directly. pluginlib, class_loader, rcpputils, rcutils and
# ament_index_cpp put their headers one folder deeper (/usr/include/NAME/NAME/...), and
# roscpp includes xmlrpcpp's by their bare names.
set(_vantage_ros_headers ros/ros.h rosbag/bag.h tf2/buffer_core.h tf2_ros/transform_broadcaster.h
    actionlib/server/simple_action_server.h sensor_msgs/PointCloud2.h nav_msgs/Odometry.h
    sensor_msgs/NavSatFix.h std_srvs/Trigger.h move_base_msgs/MoveBaseAction.h
    tf2_msgs/TFMessage.h visualization_msgs/MarkerArray.h)
set(_vantage_ros_nested pluginlib class_loader rcpputils rcutils ament_index_cpp xmlrpcpp)
set(_vantage_ros_libs rosbag rosbag_storage roscpp roscpp_serialization rostime cpp_common
    rosconsole rosconsole_backend_interface xmlrpcpp tf2 tf2_ros actionlib console_bridge
    rosconsole_log4cxx log4cxx class_loader ament_index_cpp roslz4 boost_filesystem boost_thread
    boost_chrono boost_system boost_regex)
set(_vantage_ros_missing "")
set(_vantage_ros_include_dirs "")
foreach(h IN LISTS _vantage_ros_headers)
  string(MAKE_C_IDENTIFIER "${h}" _id)
  find_path(VANTAGE_ROS_INC_${_id} "${h}")
  if(NOT VANTAGE_ROS_INC_${_id})
    list(APPEND _vantage_ros_missing "${h}")
  endif()
endforeach()
foreach(d IN LISTS _vantage_ros_nested)
  if(IS_DIRECTORY /usr/include/${d})
    list(APPEND _vantage_ros_include_dirs /usr/include/${d})
  else()
    list(APPEND _vantage_ros_missing "/usr/include/${d}")
  endif()
endforeach()
set(_vantage_ros_libraries "")
foreach(l IN LISTS _vantage_ros_libs)
  find_library(VANTAGE_ROS_LIB_${l} NAMES ${l})
  if(VANTAGE_ROS_LIB_${l})
    list(APPEND _vantage_ros_libraries "${VANTAGE_ROS_LIB_${l}}")
  else()
    list(APPEND _vantage_ros_missing "lib${l}")
  endif()
endforeach()
if(NOT EXISTS /usr/lib/gencpp/gen_cpp.py)
  list(APPEND _vantage_ros_missing "gencpp (python3-gencpp)")
endif()
if(_vantage_ros_missing)
  message(STATUS "ROS 1 bridge (ros/) not built; missing: ${_vantage_ros_missing} (scripts/install-deps.sh installs them)")
  set(VANTAGE_WITH_ROS OFF)
else()
  message(STATUS "ROS 1 bridge (ros/) built")
  add_library(vantage_ros_deps INTERFACE)
  target_include_directories(vantage_ros_deps SYSTEM INTERFACE ${_vantage_ros_include_dirs})
  # Absolute paths only, so that the installed package needs no find_dependency for them.
  target_link_libraries(vantage_ros_deps INTERFACE ${_vantage_ros_libraries})
  install(TARGETS vantage_ros_deps EXPORT VantageTargets)
endif()
