#pragma once
// What a person watching a mission wants to see (`vantage mission --publish`, issue 18):
// called on the mission's thread after each step, with plain types (world frame, metres).
// The CLI publishes them over ROS for RViz (ros/mission_publisher.hpp); the mission knows
// nothing of ROS. Every method does nothing by default.
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "vantage/storage/point_cloud.hpp"
#include "vantage/storage/pose.hpp"
#include "vantage/storage/site_map.hpp"

namespace vantage::jobs {

class MissionObserver {
 public:
  virtual ~MissionObserver() = default;
  /// Stage 1's planned views in tour order.
  virtual void planned(const std::vector<Point2>& /*tour*/) {}
  /// A path the robot is about to drive.
  virtual void driving(const std::vector<Point2>& /*path*/) {}
  /// A scan taken: its store id, its pose (registered, else the fused estimate) and its
  /// points in the scanner frame.
  virtual void scanned(std::int64_t /*id*/, const Pose& /*T_world_scan*/, const PointCloud& /*points*/) {}
  /// The voxel model after a scan: the centres of its seen-occupied voxels and of its
  /// frontier (seen-empty voxels beside unseen ones).
  virtual void model(const PointCloud& /*occupied*/, const PointCloud& /*frontier*/, double /*voxel_size*/) {}
  /// A next-best-view decision: the candidates with their gains (the targets each resolves,
  /// the seed's tally) and scores (the gain with the travel and overlap terms), and the one
  /// chosen.
  virtual void next_best_view(const std::vector<Eigen::Vector3d>& /*candidates*/,
                              const std::vector<std::int64_t>& /*gains*/, const std::vector<double>& /*scores*/,
                              const std::optional<Eigen::Vector3d>& /*chosen*/) {}
};

}  // namespace vantage::jobs
