#pragma once
// An unmapped obstacle that blocked the robot, as the robot sees it (mission_obstacle.cpp).
#include <string>

#include "mission_context.hpp"

namespace vantage::jobs::mission {

struct SensedObstacle {
  /// What stopped the robot is on its map (a building or obstacle it shows): not news,
  /// but a pose estimate that is off; `outline` is then empty (issue 14, item 4).
  bool map_itself = false;
  Ring2 outline;            ///< footprint grown by the stopping distance, counter-clockwise
  std::size_t returns = 0;  ///< returns of the look at body height, off the map
  std::size_t cluster = 0;  ///< of those, the ones that make up the obstacle
  std::string note;         ///< why a fallback square was used, else empty
  /// Every return of the look at body height (world frame of the estimate): what a
  /// scan-to-map match aligns.
  std::vector<Point2> seen;
  /// The point that blocked the robot: where it believes it stopped plus what it
  /// measured, in the world frame of the estimate.
  Point2 touched = Point2::Zero();
};

/// Metres: a point this near the map's edges (in the estimate's frame) is on the map;
/// the pose margin of drive_clearance and some.
inline constexpr double kOnMapEdge = 0.6;

/// A coarse sweep of the scanner (1 degree, 10 m) from where the robot stands: the
/// returns between the ground's bumps and the robot's height, in the world frame of the
/// pose estimate. DeviceError when the scanner fails.
std::vector<Point2> look_at_body_height(Context& ctx);
/// The returns of `scan` (taken now) between the ground's bumps and the robot's height
/// and within `reach` metres, in the world frame of the pose estimate.
std::vector<Point2> returns_at_body_height(const Context& ctx, const hw::ScanResult& scan, double reach);

/// Looks at what blocked the robot (a coarse sweep of its scanner, from where it stands)
/// and returns the obstacle's footprint in the map frame of the pose estimate. When the
/// look fails or sees nothing there, a square beyond the point that blocked it. The
/// footprint is bounded: the part of a large cluster within kMaxObstacleReach of the
/// point that blocked.
SensedObstacle sense_obstacle(Context& ctx, const hw::FollowResult& blocked);

/// Andrew's monotone chain: counter-clockwise, no repeated point, no collinear vertex.
Ring2 convex_hull(std::vector<Point2> pts);
/// A convex ring grown outwards by at least `margin` everywhere.
Ring2 grow_convex(const Ring2& hull, double margin);

}  // namespace vantage::jobs::mission
