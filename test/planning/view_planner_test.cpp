// The initial-view planner end to end: the seed's hallway, determinism, the overlap
// rule, targeted resampling and unreachable boundary.
#include "vantage/planning/view_planner.hpp"

#include <gtest/gtest.h>

#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdio>
#include <numbers>

#include "../../bench/campus_generator.hpp"
#include "planning_maps.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::planning {
namespace {

using test::polygon_feature;
using test::rect;

// Seed section 4.1: 200 samples give 8-10 views at 100 % coverage of the hallway;
// Vantage must reach 100 % with at most 10 views for every seed.
TEST(InitialViews, HallwayIsFullyCoveredWithAtMostTenViewsForSeedsOneToTen) {
  const SiteMap map = test::hallway();
  InitialViewConfig config;
  config.samples = 200;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    config.seed = seed;
    const InitialViewResult r = plan_initial_views(map, config);
    std::printf(
        "hallway seed %2llu: %zu views, coverage %.4f%%, %zu candidates (%zu targeted), "
        "%.3f s\n",
        static_cast<unsigned long long>(seed), r.views.size(), 100 * r.coverage, r.candidates,
        r.targeted_candidates, r.time_s);
    ASSERT_TRUE(r.success);
    EXPECT_NEAR(r.boundary_length, 2 * (60 + 12) + 8 * 6.0, 1e-9);
    EXPECT_GE(r.coverage, 1 - 1e-9) << "seed " << seed;
    EXPECT_LE(r.views.size(), 10u) << "seed " << seed;
    EXPECT_NEAR(r.unreachable_length, 0, 1e-12);
  }
}

}  // namespace
}  // namespace vantage::planning

namespace vantage::planning {
namespace {

double covered_on(const InitialViewResult& r, std::uint32_t edge) {
  double sum = 0;
  for (const PlannedView& v : r.views)
    for (const EdgePiece& p : v.covered)
      if (p.edge == edge) sum += p.length();
  return sum;
}

TEST(InitialViews, SameViewsAtOneAndTwoThreads) {
  fixtures::CampusOptions small;
  small.cols = small.rows = 5;
  const SiteMap map = fixtures::make_campus(small);
  InitialViewConfig config;
  config.samples = 300;
  config.seed = 3;
  InitialViewResult one, two;
  tbb::task_arena(1).execute([&] { one = plan_initial_views(map, config); });
  tbb::task_arena(2).execute([&] { two = plan_initial_views(map, config); });
  ASSERT_EQ(one.views.size(), two.views.size());
  EXPECT_EQ(one.candidates, two.candidates);
  for (std::size_t i = 0; i < one.views.size(); ++i) {
    EXPECT_EQ(one.views[i].position, two.views[i].position) << "view " << i;
    EXPECT_EQ(one.views[i].new_length, two.views[i].new_length) << "view " << i;
  }
  EXPECT_EQ(one.covered_length, two.covered_length);
}

TEST(InitialViews, OverlapRuleHoldsForEveryLaterView) {
  InitialViewConfig config;
  config.samples = 200;
  config.overlap = 3.0;
  const InitialViewResult r = plan_initial_views(test::hallway(), config);
  ASSERT_GE(r.views.size(), 2u);
  for (std::size_t i = 1; i < r.views.size(); ++i)
    EXPECT_GE(r.views[i].overlap_length, 3.0) << "view " << i;
  EXPECT_GE(r.coverage, 0.99);
}

// A dog-leg pocket in a facade: its far end is visible only from inside the pocket,
// where the robot fits in a strip of 0.6 m x 5 m out of a 660 m^2 site.
SiteMap pocket_map() {
  SiteMap map;
  map.features.push_back(polygon_feature(FeatureKind::site, rect(0, 0, 30, 22)));
  map.features.push_back(polygon_feature(FeatureKind::building, {{10, 8},
                                                                 {14, 8},
                                                                 {14, 11},
                                                                 {18, 11},
                                                                 {18, 9.4},
                                                                 {15.6, 9.4},
                                                                 {15.6, 8},
                                                                 {20, 8},
                                                                 {20, 14},
                                                                 {10, 14}}));
  return map;
}

TEST(InitialViews, TargetedResamplingReachesARecessRandomSamplingMisses) {
  const SiteMap map = pocket_map();
  const PlanningScene scene(map, 0.5, 100);
  std::uint32_t end_wall = 0;  // the pocket's far end, x = 18
  for (std::uint32_t i = 0; i < scene.edges().size(); ++i)
    if (std::abs(scene.edges()[i].a.x() - 18) < 1e-9 &&
        std::abs(scene.edges()[i].b.x() - 18) < 1e-9)
      end_wall = i;
  InitialViewConfig config;
  config.samples = 40;
  config.targeted_rounds = 0;  // the seed's method
  const InitialViewResult plain = plan_initial_views(scene, config);
  EXPECT_LT(covered_on(plain, end_wall), 1.6 - 1e-6);
  EXPECT_LT(plain.coverage, 1.0);
  config.targeted_rounds = 3;
  const InitialViewResult targeted = plan_initial_views(scene, config);
  std::printf("pocket: random only %.2f%%, targeted %.2f%% (reachable %.2f%%), %zu views\n",
              100 * plain.coverage, 100 * targeted.coverage, 100 * targeted.reachable_coverage,
              targeted.views.size());
  EXPECT_NEAR(covered_on(targeted, end_wall), 1.6, 1e-6);
  EXPECT_GT(targeted.targeted_candidates, 0u);
  EXPECT_GE(targeted.reachable_coverage, 1 - 1e-9);
}

TEST(InitialViews, WallsInAGapNarrowerThanTheRobotAreUnreachable) {
  // Two buildings 0.6 m apart; the robot (0.5 m radius) cannot enter. With a 70 deg
  // grazing limit a wall in the gap is seen only within 0.6 tan(70) = 1.65 m of the gap's
  // ends, so about 10 - 2 x 1.65 m of each of the two gap walls is unreachable.
  SiteMap map;
  map.features.push_back(polygon_feature(FeatureKind::site, rect(0, 0, 20, 20)));
  map.features.push_back(polygon_feature(FeatureKind::building, rect(5, 5, 15, 10)));
  map.features.push_back(polygon_feature(FeatureKind::building, rect(5, 10.6, 15, 15)));
  InitialViewConfig config;
  config.samples = 300;
  const InitialViewResult r = plan_initial_views(map, config);
  std::printf("gap: coverage %.2f%%, reachable %.2f%%, unreachable %.2f m\n", 100 * r.coverage,
              100 * r.reachable_coverage, r.unreachable_length);
  EXPECT_GT(r.unreachable_length, 2 * 6.0);
  EXPECT_LT(r.unreachable_length, 2 * 7.5);
  for (const EdgePiece& p : r.unreachable) {
    const BoundaryEdge& e = r.boundary[p.edge];
    const double y = e.a.y();
    EXPECT_TRUE(std::abs(e.a.y() - e.b.y()) < 1e-9 &&
                (std::abs(y - 10) < 1e-9 || std::abs(y - 10.6) < 1e-9))
        << "unreachable piece off the gap walls";
  }
  EXPECT_GE(r.reachable_coverage, 1 - 1e-9);
  EXPECT_LT(r.coverage, 0.95);
}

TEST(InitialViews, CourtyardInsideMinRangeIsUnreachable) {
  // A 2 m x 2 m courtyard: nowhere in it is 3 m from its walls, and nothing outside
  // sees in. No site feature: the site is the bounding box grown by the range.
  SiteMap map;
  map.features.push_back(
      polygon_feature(FeatureKind::building, rect(5, 5, 15, 15), {rect(9, 9, 11, 11)}));
  InitialViewConfig config;
  config.samples = 200;
  config.scanner.min_range = 3;
  config.scanner.max_range = 30;
  const InitialViewResult r = plan_initial_views(map, config);
  EXPECT_NEAR(r.boundary_length, 48, 1e-9);
  EXPECT_NEAR(r.unreachable_length, 8, 1e-9);
  EXPECT_NEAR(r.covered_length, 40, 1e-6);
  EXPECT_NEAR(r.reachable_coverage, 1, 1e-9);
  EXPECT_NEAR(r.coverage, 40.0 / 48.0, 1e-6);
}

// Issue 15, 6(a): walls drawn as an obstacle ring around the site polygon. The ring's
// hole coincides with the site outline; counted twice, the copy hidden behind the other
// stayed uncovered (55.6 % "reachable coverage" with every reachable wall covered).
TEST(InitialViews, ABoundaryTwoFeaturesShareCountsOnce) {
  SiteMap map;
  map.features.push_back(polygon_feature(FeatureKind::site, rect(0, 0, 60, 40)));
  // Clockwise hole, as GeoJSON writers draw it; a piece of a second wall shares 10 m of it.
  Ring2 hole = rect(0, 0, 60, 40);
  std::reverse(hole.begin(), hole.end());
  map.features.push_back(polygon_feature(FeatureKind::obstacle, rect(-1, -1, 61, 41), {hole}));
  map.features.push_back(polygon_feature(FeatureKind::obstacle, rect(20, 40, 30, 41)));
  map.features.push_back(polygon_feature(FeatureKind::building, rect(20, 15, 40, 25)));
  InitialViewConfig config;
  config.samples = 300;
  const InitialViewResult r = plan_initial_views(map, config);
  std::printf("ring: coverage %.2f%%, reachable %.2f%%, boundary %.2f m, unreachable %.2f m\n", 100 * r.coverage,
              100 * r.reachable_coverage, r.boundary_length, r.unreachable_length);
  // The yard's wall (200 m) once, the hall (60 m) and the ring's outside (208 m, facing
  // away from the yard: unreachable). The second wall's sides lie inside the ring and its
  // top on the ring's outside: nothing of it is boundary of its own.
  EXPECT_NEAR(r.boundary_length, 200 + 60 + 208, 1e-6);
  EXPECT_NEAR(r.unreachable_length, 208, 1e-6);
  EXPECT_GE(r.reachable_coverage, 1 - 1e-9);
}

// Issue 15, 6(b): two buildings that touch along a wall and a third that overlaps one of
// them are one solid; the shared wall and the buried edges are no boundary to cover.
TEST(InitialViews, SharedAndBuriedWallsOfTouchingBuildingsDissolve) {
  SiteMap map;
  map.features.push_back(polygon_feature(FeatureKind::site, rect(0, 0, 50, 40)));
  map.features.push_back(polygon_feature(FeatureKind::building, rect(10, 10, 20, 20)));
  map.features.push_back(polygon_feature(FeatureKind::building, rect(20, 10, 30, 20)));  // shares x = 20
  map.features.push_back(polygon_feature(FeatureKind::building, rect(25, 15, 35, 25)));  // overlaps the second
  InitialViewConfig config;
  config.samples = 300;
  const InitialViewResult r = plan_initial_views(map, config);
  // The union's outline: the 20 x 10 block and the 10 x 10 one less the 5 + 5 m of each
  // inside the other (60 + 40 - 20 m), and the site's 180 m.
  EXPECT_NEAR(r.boundary_length, 180 + 60 + 40 - 20, 1e-6);
  EXPECT_NEAR(r.unreachable_length, 0, 1e-9);
  EXPECT_GE(r.reachable_coverage, 1 - 1e-9);
}

TEST(InitialViews, SmallCampusIsCoveredWhereReachable) {
  fixtures::CampusOptions small;
  small.cols = small.rows = 6;
  const SiteMap map = fixtures::make_campus(small);
  InitialViewConfig config;
  config.samples = 400;
  config.targeted_rounds = 0;
  const InitialViewResult seed_method = plan_initial_views(map, config);
  config.targeted_rounds = 3;
  const InitialViewResult r = plan_initial_views(map, config);
  std::printf(
      "small campus: %zu vertices, seed method %.2f%%, Vantage %.2f%% (reachable %.2f%%), "
      "%zu views\n",
      fixtures::obstacle_vertices(map), 100 * seed_method.coverage, 100 * r.coverage,
      100 * r.reachable_coverage, r.views.size());
  EXPECT_GT(r.coverage, seed_method.coverage);
  EXPECT_GE(r.reachable_coverage, 0.999);
}

TEST(InitialViewConfig, ValidateNamesTheBadField) {
  auto message = [](const InitialViewConfig& c) {
    try {
      c.validate();
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput);
      return std::string(e.what());
    }
    return std::string("valid");
  };
  InitialViewConfig c;
  EXPECT_EQ(message(c), "valid");
  c.samples = 0;
  EXPECT_NE(message(c).find("samples"), std::string::npos);
  c = {};
  c.robot_radius = -1;
  EXPECT_NE(message(c).find("robot_radius"), std::string::npos);
  c = {};
  c.overlap_weight = 2;
  EXPECT_NE(message(c).find("overlap_weight"), std::string::npos);
  c = {};
  c.scanner.fov = 7;
  EXPECT_NE(message(c).find("scanner.fov"), std::string::npos);
  c = {};
  c.targeted.chunk = 0;
  EXPECT_NE(message(c).find("targeted.chunk"), std::string::npos);
}

TEST(InitialViews, NoFreeSpaceIsBadInput) {
  InitialViewConfig config;
  config.robot_radius = 7;  // wider than the hallway
  try {
    plan_initial_views(test::hallway(), config);
    FAIL() << "expected a BadInput error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("no free space"), std::string::npos) << e.what();
  }
}

TEST(InitialViews, CancellationStopsThePlanner) {
  PlanHooks hooks;
  hooks.cancelled = [] { return true; };
  try {
    plan_initial_views(test::hallway(), InitialViewConfig{}, hooks);
    FAIL() << "expected a Cancelled error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Cancelled);
  }
}

}  // namespace
}  // namespace vantage::planning
