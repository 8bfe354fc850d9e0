#pragma once
// Where a blocked drive's obstacle is when the base does not say (move_base's ABORTED
// carries only a text): the nearest return of the latest scan that stands in the robot's
// way (ros_robot.cpp). Plain types only.
#include <optional>

#include "vantage/storage/point_cloud.hpp"
#include "vantage/storage/site_map.hpp"

namespace vantage::ros {

struct BodyShape {
  double half_width = 0.5;    ///< metres either side of the robot's axis
  double clearance = 0.15;    ///< returns lower than this above the ground do not block
  double body_height = 1.2;   ///< nor returns higher than this
  double reach = 5.0;         ///< metres ahead of the robot's centre that count
};

/// The nearest point of `base_points` (base frame: x forward, z up from the ground under
/// the robot) ahead of the robot (x > 0, within `reach`), within `half_width` of its axis
/// and between `clearance` and `body_height` high, as (x, y) in the base frame; nullopt
/// when none stands in the way.
std::optional<Point2> obstacle_ahead(const PointCloud& base_points, const BodyShape& shape);

}  // namespace vantage::ros
