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
/// The returns of `scan` (taken now) between the ground's bumps (or `above` metres over
/// the robot's ground, when given) and the robot's height and within `reach` metres, in
/// the world frame of the pose estimate.
std::vector<Point2> returns_at_body_height(const Context& ctx, const hw::ScanResult& scan, double reach,
                                           double above = -1);

/// Metres: returns nearer than this to the map's walls are the map's own however sure
/// the estimate is (the scanner's noise and the walls' own thickness of detail).
inline constexpr double kOnWall = 0.1;

/// How near the map's walls (metres) a return must lie to count as the map's own: three
/// standard deviations of the estimate's position, between kOnWall and `map_margin_m`.
/// With GPS holding the estimate to centimetres, a column 0.3 m in front of a wall is
/// news; on odometry alone between houses, where the estimate may be off by decimetres,
/// it may be the wall itself.
double map_margin(const MissionConfig::Obstacles& c, const Eigen::Matrix2d& position_covariance);

/// What a look (`seen`, every return at body height in the estimate's frame) says about
/// the point that blocked the robot (`touched`, reached driving along `dir`): the map
/// itself when nothing off the map's walls (farther than `margin`) lies around it and it
/// is on the map's edge, else the obstacle's footprint: the convex hull of the returns
/// linked to it (within max_reach_m of it), grown by the stopping distance, or a square
/// beyond it when nothing was seen there. `note` is kept (a failed look's reason).
///
/// The footprint never holds the robot: it stands at `robot` (the estimate), so the
/// footprint is cut by the line `keep` metres from it, facing the point that blocked. A
/// robot put down beside a tree whose crown reached body height was inside the
/// footprint of its first look, and no path started for the rest of the mission.
SensedObstacle classify_look(const planning::Roadmap& roadmap, const MissionConfig::Obstacles& c,
                             double stop_margin, std::vector<Point2> seen, const Point2& touched,
                             const Point2& dir, double margin, std::string note = {},
                             const Point2* robot = nullptr, double keep = 0);
/// The part of a convex ring on the side of the line through `at` (normal `n`, pointing
/// into the part kept) where (p - at) . n >= 0.
Ring2 clip_convex(const Ring2& ring, const Point2& at, const Point2& n);

/// The point that blocked the robot, in the world frame of the estimate: where it
/// believes it stopped plus what it measured.
Point2 touched_point(const Context& ctx, const hw::FollowResult& blocked);

/// Looks at what blocked the robot (a coarse sweep of its scanner, from where it stands)
/// and classifies it (classify_look) with the margin the estimate's uncertainty allows,
/// or kOnWall when `again` (the robot was stopped at this point before, and matching the
/// map did not explain it). The footprint is in the map frame of the pose estimate.
SensedObstacle sense_obstacle(Context& ctx, const hw::FollowResult& blocked, bool again = false);

/// Andrew's monotone chain: counter-clockwise, no repeated point, no collinear vertex.
Ring2 convex_hull(std::vector<Point2> pts);
/// A convex ring grown outwards by at least `margin` everywhere.
Ring2 grow_convex(const Ring2& hull, double margin);

}  // namespace vantage::jobs::mission
