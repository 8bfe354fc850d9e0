// The seed's method's plan for --compare-baseline: only where the robot can drive, so its
// tour holds every view (on the Oulu crop, seed 1, the plan on the whole map put the tour's
// first view in a pocket the robot cannot leave, and the baseline scanned 6 views of 160).
#include <gtest/gtest.h>

#include "../../jobs/src/mission_baseline.hpp"
#include "vantage/storage/polygon2.hpp"

namespace vantage::jobs::mission {
namespace {

/// An 80 x 60 m site with a courtyard block: its courtyard (20 x 16 m) has no way in.
SiteMap courtyard_site() {
  SiteMap map;
  MapFeature site;
  site.kind = FeatureKind::site;
  site.id = "site";
  site.polygon.outer = {{0, 0}, {80, 0}, {80, 60}, {0, 60}};
  MapFeature block;
  block.kind = FeatureKind::building;
  block.id = "block";
  block.height = 12.0;
  block.polygon.outer = {{20, 15}, {60, 15}, {60, 45}, {20, 45}};
  block.polygon.holes = {{{30, 22}, {30, 38}, {50, 38}, {50, 22}}};
  map.features = {site, block};
  return map;
}

TEST(SeedMethodBaseline, PlansOnlyWhereTheRobotDrivesAndToursEveryView) {
  const SiteMap map = courtyard_site();
  MissionRequest request;
  const planning::InitialViewConfig cfg = stage1_view_config(request);
  // On the whole map the seed's method puts views into the courtyard, to see its walls.
  planning::InitialViewConfig as_written = cfg;
  seed_method_views(as_written, request);
  int inside = 0;
  for (const auto& v : planning::plan_initial_views(map, as_written).views)
    inside += in_ring(map.features[1].polygon.holes[0], v.position);
  EXPECT_GT(inside, 0);
  const SeedPlan plan = plan_seed_method(map, cfg, request);
  ASSERT_FALSE(plan.views.empty());
  EXPECT_EQ(plan.samples, static_cast<std::size_t>(request.config.stage1.seed_samples));
  for (const Point2& v : plan.views) EXPECT_FALSE(in_ring(map.features[1].polygon.holes[0], v)) << v.transpose();
  EXPECT_TRUE(plan.tour.skipped.empty());
  EXPECT_EQ(plan.tour.order.size(), plan.views.size());
}

}  // namespace
}  // namespace vantage::jobs::mission
