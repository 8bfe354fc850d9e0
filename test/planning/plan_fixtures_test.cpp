// The example maps are the geometry the planner tests and benchmark build in code:
// examples/hallway/site.geojson is test::hallway(), examples/campus/site.geojson is
// fixtures::make_campus() less its generated site.
#include <gtest/gtest.h>

#include <map>

#include "../../bench/campus_generator.hpp"
#include "planning_maps.hpp"
#include "vantage/planning/view_planner.hpp"
#include "vantage/storage/site_map_io.hpp"

namespace vantage {
namespace {

double perimeter(const Polygon2& p) {
  double sum = 0;
  auto ring = [&](const Ring2& r) {
    for (std::size_t i = 0; i < r.size(); ++i) sum += (r[(i + 1) % r.size()] - r[i]).norm();
  };
  ring(p.outer);
  for (const Ring2& h : p.holes) ring(h);
  return sum;
}

TEST(PlanFixtures, HallwayFileIsTheSeedsTestRegion) {
  const SiteMap file =
      read_site_map(std::string(VANTAGE_SOURCE_DIR) + "/examples/hallway/site.geojson");
  const SiteMap code = test::hallway();
  ASSERT_EQ(file.features.size(), code.features.size());
  for (std::size_t i = 0; i < code.features.size(); ++i) {
    EXPECT_EQ(file.features[i].kind, code.features[i].kind);
    EXPECT_FALSE(file.features[i].generated);
    EXPECT_NEAR(area(file.features[i].polygon), area(code.features[i].polygon), 1e-9);
    EXPECT_NEAR(perimeter(file.features[i].polygon), perimeter(code.features[i].polygon), 1e-9);
  }
  planning::InitialViewConfig config;
  config.samples = 200;
  const planning::InitialViewResult a = planning::plan_initial_views(file, config);
  const planning::InitialViewResult b = planning::plan_initial_views(code, config);
  EXPECT_NEAR(a.boundary_length, b.boundary_length, 1e-9);
  EXPECT_EQ(a.views.size(), b.views.size());
}

TEST(PlanFixtures, CampusFileIsTheGeneratedCampus) {
  const SiteMap file =
      read_site_map(std::string(VANTAGE_SOURCE_DIR) + "/examples/campus/site.geojson");
  const SiteMap code = fixtures::make_campus();
  std::map<std::string, const MapFeature*> by_id;
  for (const MapFeature& f : file.features) by_id[f.id] = &f;
  std::size_t compared = 0;
  for (const MapFeature& f : code.features) {
    if (f.generated) continue;
    ASSERT_TRUE(by_id.count(f.id)) << f.id;
    const MapFeature& g = *by_id[f.id];
    EXPECT_EQ(g.kind, f.kind) << f.id;
    EXPECT_EQ(g.polygon.holes.size(), f.polygon.holes.size()) << f.id;
    EXPECT_NEAR(area(g.polygon), area(f.polygon), 0.01) << f.id;  // 0.1 mm in the file
    EXPECT_NEAR(perimeter(g.polygon), perimeter(f.polygon), 0.01) << f.id;
    ++compared;
  }
  EXPECT_GT(compared, 300u);
  EXPECT_GT(fixtures::obstacle_vertices(code), 4000u);
  EXPECT_TRUE(file.warnings.empty()) << file.warnings.front();
}

}  // namespace
}  // namespace vantage
