#pragma once
// Re-localization against the map (issue 14, item 4): when the robot stops in front of a
// building that its map shows, the map is not wrong, its pose estimate is. The returns
// of its look at body height are matched to the map's building and obstacle edges by a
// planar point-to-line ICP (Censi, "An ICP variant using a point-to-line metric", ICRA
// 2008, linearised about the estimate), and the correction enters the pose filter.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "vantage/planning/planning_scene.hpp"

namespace vantage::jobs::mission {

struct MapMatchConfig {
  /// Metres: the first correspondence gate; an estimate off by more is not recovered
  /// (GPS between houses can leave it metres off).
  double max_distance = 3.0;
  double min_distance = 0.15; ///< metres: the correspondence distance shrinks to this
  int iterations = 30;
  std::size_t min_inliers = 30;
  double min_sigma = 0.02;    ///< metres: floor of the fitted residual (the scanner's noise)
};

struct MapMatch {
  bool success = false;
  Eigen::Vector3d correction = Eigen::Vector3d::Zero();  ///< dx, dy (m), dheading (rad) about `pivot`
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  std::size_t inliers = 0;
  double rmse = 0;  ///< metres, after the match
  std::string note; ///< why it failed, else empty
};

/// Matches `returns` (points in the world frame of the current estimate) to the map's
/// edges; the correction rotates about `pivot` (the estimated position) and then shifts.
MapMatch match_to_map(const planning::PlanningScene& scene, const std::vector<Point2>& returns,
                      const Point2& pivot, const MapMatchConfig& config = {});

}  // namespace vantage::jobs::mission
