// What the robot makes of a look at what blocked it (jobs/src/mission_obstacle.cpp): the
// map's own wall seen from an estimate that is off, or an unmapped thing to put on the map.
// The case that looped on the quad (seed 2, the seed's method): a portico's column half a
// metre in front of a mapped wall, with GPS holding the estimate to centimetres.
#include <gtest/gtest.h>

#include <cmath>

#include "../../jobs/src/mission_obstacle.hpp"
#include "vantage/planning/roadmap.hpp"

namespace vantage::jobs {
namespace {

/// A long wall along y = 0 (a building south of it) in a 60 m site.
planning::Roadmap wall_site() {
  SiteMap map;
  MapFeature b;
  b.kind = FeatureKind::building;
  b.id = "b";
  b.polygon.outer = {{-25, -10}, {25, -10}, {25, 0}, {-25, 0}};
  MapFeature site;
  site.kind = FeatureKind::site;
  site.polygon.outer = {{-30, -30}, {30, -30}, {30, 30}, {-30, 30}};
  map.features = {b, site};
  return planning::Roadmap::build(map, {.robot_radius = 1.2});
}

/// Returns on the wall from x0 to x1 (10 cm apart) and, when `column`, on the near half of
/// a column of radius 0.25 m centred 0.2 m in front of the wall at x = 0 (its face
/// 0.45 m out), as seen from the
/// north.
std::vector<Point2> look(double x0, double x1, bool column) {
  std::vector<Point2> out;
  for (double x = x0; x <= x1; x += 0.1)
    if (!column || std::abs(x) > 0.3) out.emplace_back(x, 0.0);
  if (column)
    for (int k = 0; k <= 12; ++k) {
      const double a = M_PI * k / 12;
      out.emplace_back(0.25 * std::cos(a), 0.2 + 0.25 * std::sin(a));
    }
  return out;
}

bool contains(const Ring2& ring, const Point2& p) {
  bool in = false;
  for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++)
    if ((ring[i].y() > p.y()) != (ring[j].y() > p.y()) &&
        p.x() < (ring[j].x() - ring[i].x()) * (p.y() - ring[i].y()) / (ring[j].y() - ring[i].y()) + ring[i].x())
      in = !in;
  return in;
}

const MissionConfig::Obstacles kDefaults{};

TEST(MapMargin, FollowsTheEstimatesUncertaintyBetweenTheWallAndTheConfiguredMargin) {
  EXPECT_DOUBLE_EQ(mission::map_margin(kDefaults, Eigen::Matrix2d::Identity() * 0.03 * 0.03), mission::kOnWall);
  EXPECT_NEAR(mission::map_margin(kDefaults, Eigen::Matrix2d::Identity() * 0.1 * 0.1), 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(mission::map_margin(kDefaults, Eigen::Matrix2d::Identity()), kDefaults.map_margin_m);
  // The largest direction counts: a long wall leaves the estimate uncertain along it.
  Eigen::Matrix2d along;
  along << 0.01, 0.0099, 0.0099, 0.01;
  EXPECT_GT(mission::map_margin(kDefaults, along), 0.4);
}

TEST(ClassifyLook, AColumnHalfAMetreInFrontOfAWallIsAnObstacleWhenTheEstimateIsSure) {
  const planning::Roadmap roadmap = wall_site();
  const Point2 touched(0, 0.45), dir(0, -1);  // the robot drove south onto the column
  const auto sure = mission::classify_look(roadmap, kDefaults, 0.75, look(-8, 8, true), touched, dir,
                                           mission::map_margin(kDefaults, Eigen::Matrix2d::Identity() * 1e-3));
  ASSERT_FALSE(sure.map_itself) << sure.note;
  EXPECT_GE(sure.cluster, 3u);
  EXPECT_TRUE(contains(sure.outline, Point2(0, 0.3)));  // the column's face
  // Bounded and kept off the wall: the wall's own returns are not part of it.
  for (const Point2& p : sure.outline) EXPECT_LT(std::abs(p.x()), 1.5) << p.transpose();
}

TEST(ClassifyLook, TheSameLookFromAnUncertainEstimateIsTheMapsOwnWall) {
  const planning::Roadmap roadmap = wall_site();
  const auto unsure = mission::classify_look(roadmap, kDefaults, 0.75, look(-8, 8, true), Point2(0, 0.45),
                                             Point2(0, -1), kDefaults.map_margin_m);
  EXPECT_TRUE(unsure.map_itself);
  EXPECT_TRUE(unsure.outline.empty());
}

TEST(ClassifyLook, AWallAloneIsTheMapsOwnEvenWhenTheEstimateIsSure) {
  const planning::Roadmap roadmap = wall_site();
  auto wall = look(-8, 8, false);
  for (std::size_t i = 0; i < wall.size(); ++i) wall[i].y() += (i % 2 ? 0.02 : -0.02);  // the scanner's noise
  const auto seen = mission::classify_look(roadmap, kDefaults, 0.75, wall, Point2(0, 0.05), Point2(0, -1),
                                           mission::kOnWall);
  EXPECT_TRUE(seen.map_itself) << seen.cluster;
}

TEST(ClassifyLook, NothingSeenOffTheMapInTheOpenIsAFallbackSquare) {
  const planning::Roadmap roadmap = wall_site();
  const auto seen = mission::classify_look(roadmap, kDefaults, 0.75, {}, Point2(0, 10), Point2(1, 0),
                                           mission::kOnWall, "look failed (scanner timeout)");
  EXPECT_FALSE(seen.map_itself);
  ASSERT_EQ(seen.outline.size(), 4u);
  EXPECT_TRUE(contains(seen.outline, Point2(1, 10)));
  EXPECT_EQ(seen.note, "look failed (scanner timeout)");
}

// The quad, seed 3, planner range 60 m: the robot was put down beside something the map
// does not show; its first look's footprint held the robot, and no path started again.
TEST(ClassifyLook, TheFootprintNeverHoldsTheRobot) {
  const planning::Roadmap roadmap = wall_site();
  std::vector<Point2> around;  // a crown at body height all round the robot at (0, 10)
  for (int k = 0; k < 72; ++k) {
    const double a = 2 * M_PI * k / 72;
    around.emplace_back(0.8 * std::cos(a), 10 + 0.8 * std::sin(a));
  }
  const Point2 robot(0, 10), touched(0.8, 10);
  const auto seen = mission::classify_look(roadmap, kDefaults, 0.75, around, touched, Point2(1, 0),
                                           mission::kOnWall, {}, &robot, 0.6);
  ASSERT_FALSE(seen.outline.empty());
  EXPECT_FALSE(contains(seen.outline, robot));
  for (const Point2& p : seen.outline) EXPECT_GE(p.x(), 0.6 - 1e-9) << p.transpose();
  // The fallback square beyond a stop is cut the same way.
  const auto square = mission::classify_look(roadmap, kDefaults, 0.75, {}, Point2(0.95, 10), Point2(1, 0),
                                             mission::kOnWall, {}, &robot, 0.6);
  ASSERT_FALSE(square.outline.empty());
  EXPECT_FALSE(contains(square.outline, robot));
  EXPECT_TRUE(contains(square.outline, Point2(2, 10)));
}

TEST(ClipConvex, KeepsThePartOnTheNormalsSide) {
  const Ring2 square = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  const Ring2 half = mission::clip_convex(square, Point2(1, 0), Point2(1, 0));
  ASSERT_EQ(half.size(), 4u);
  for (const Point2& p : half) EXPECT_GE(p.x(), 1 - 1e-12);
  EXPECT_TRUE(mission::clip_convex(square, Point2(3, 0), Point2(1, 0)).empty());
  EXPECT_EQ(mission::clip_convex(square, Point2(-1, 0), Point2(1, 0)).size(), 4u);
}

}  // namespace
}  // namespace vantage::jobs
