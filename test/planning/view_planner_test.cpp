// The initial-view planner end to end: the seed's hallway, determinism, the overlap
// rule, targeted resampling and unreachable boundary.
#include <gtest/gtest.h>

#include <cstdio>
#include <numbers>

#include <tbb/task_arena.h>

#include "../../bench/campus_generator.hpp"
#include "planning_maps.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/planning/view_planner.hpp"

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
    std::printf("hallway seed %2llu: %zu views, coverage %.4f%%, %zu candidates (%zu targeted), "
                "%.3f s\n",
                static_cast<unsigned long long>(seed), r.views.size(), 100 * r.coverage,
                r.candidates, r.targeted_candidates, r.time_s);
    ASSERT_TRUE(r.success);
    EXPECT_NEAR(r.boundary_length, 2 * (60 + 12) + 8 * 6.0, 1e-9);
    EXPECT_GE(r.coverage, 1 - 1e-9) << "seed " << seed;
    EXPECT_LE(r.views.size(), 10u) << "seed " << seed;
    EXPECT_NEAR(r.unreachable_length, 0, 1e-12);
  }
}

}  // namespace
}  // namespace vantage::planning
