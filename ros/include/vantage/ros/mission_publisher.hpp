#pragma once
// What a mission shows in RViz (`vantage mission --publish`, issue 18), on latched topics in
// the map frame (examples/rviz/vantage.rviz shows them all):
//   /vantage/tour               nav_msgs/Path          stage 1's views in tour order
//   /vantage/views              MarkerArray            the views, numbered
//   /vantage/path               nav_msgs/Path          the path being driven
//   /vantage/paths              MarkerArray            every path driven so far
//   /vantage/scan               PointCloud2            each scan in its own frame vantage_scan_<id>,
//                                                      whose pose goes on /tf_static
//   /vantage/voxels/occupied    PointCloud2            seen-occupied voxel centres
//   /vantage/voxels/frontier    PointCloud2            frontier voxel centres
//   /vantage/nbv                MarkerArray            next-best-view candidates coloured by score,
//                                                      the largest gains as text, the chosen one
//                                                      as an arrow
// Plain types only here: nothing includes ROS.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vantage/storage/point_cloud.hpp"
#include "vantage/storage/pose.hpp"
#include "vantage/storage/site_map.hpp"

namespace vantage::ros {

class MissionPublisher {
 public:
  /// Connects to the ROS master (ROS_MASTER_URI); DeviceError when there is none.
  explicit MissionPublisher(std::string map_frame = "map");
  ~MissionPublisher();
  void tour(const std::vector<Point2>& views);
  void path(const std::vector<Point2>& path);
  void scan(std::int64_t id, const Pose& T_world_scan, const PointCloud& points);
  void voxels(const PointCloud& occupied, const PointCloud& frontier, double voxel_size);
  /// Spheres coloured by score, the ten largest gains as text above their candidates, the
  /// chosen one as an arrow.
  void candidates(const std::vector<Eigen::Vector3d>& where, const std::vector<std::int64_t>& gains,
                  const std::vector<double>& scores, const std::optional<Eigen::Vector3d>& chosen);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vantage::ros
