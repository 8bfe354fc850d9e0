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

/// For an estimate metres off, beyond match_to_map's first gate (no path starts from it:
/// it lies inside a building; Higashimurayama, 5.9 m after a lane without GPS):
/// match_to_map from every shift of a grid within `radius` of the estimate, and of those
/// that end where the robot can stand, the one with the most returns on the walls, when no
/// match elsewhere (more than `step` away) comes within `ambiguity` of its count: terraced
/// houses repeat, and a match one house along is no fix. (Higashimurayama: the best match
/// put all 5,872 returns on walls, the next, 15.7 m away, 4,871.)
struct WideMatchConfig {
  double radius = 10;       ///< metres
  double step = 2;          ///< metres between the grid's shifts
  double ambiguity = 0.95;  ///< a second match with this share of the best's returns: no fix
  MapMatchConfig match{.max_distance = 1.5};
};
MapMatch wide_match_to_map(const planning::PlanningScene& scene, const std::vector<Point2>& returns,
                           const Point2& pivot, const WideMatchConfig& config = {});

}  // namespace vantage::jobs::mission
