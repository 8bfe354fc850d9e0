// The bundled example site (examples/quad) runs through the main job's commands:
// the map loads, stage 1 covers every facade, the tour drives to every reachable view,
// and the simulator builds and scans its scene.
#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace vantage {
namespace {

const std::string kQuad = std::string(VANTAGE_SOURCE_DIR) + "/examples/quad";

TEST(ExampleSite, QuadPlansAFullCoverAndATourOfItsReachableViews) {
  test::TempDir dir;
  const std::string views = dir.file("views.geojson");
  auto r = test::run_vantage("plan-views '" + kQuad + "/site.geojson' --seed 1 -o '" + views +
                             "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto plan = nlohmann::json::parse(r.out);
  EXPECT_EQ(plan["coverage"], 1.0);
  EXPECT_GT(plan["views"], 10);
  r = test::run_vantage("tour '" + kQuad + "/site.geojson' '" + views + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto tour = nlohmann::json::parse(r.out);
  // Only views inside the closed courtyard of hall b-7 cannot be driven to.
  EXPECT_EQ(tour["views"].get<int>() + static_cast<int>(tour["skipped_views"].size()),
            plan["views"].get<int>());
  EXPECT_LE(tour["skipped_views"].size(), 2u);
  EXPECT_GT(tour["length_m"], 500.0);
}

TEST(ExampleSite, QuadSceneBuildsAndScans) {
  test::TempDir dir;
  auto r = test::run_vantage("sim scene '" + kQuad + "' -o '" + dir.file("scene.ply") + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto scene = nlohmann::json::parse(r.out);
  EXPECT_EQ(scene["objects"]["building"], 20);
  EXPECT_GT(scene["objects"]["tree"], 20);
  r = test::run_vantage("sim scan '" + kQuad + "' --at 40,8 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(nlohmann::json::parse(r.out)["points"], 100000);
}

}  // namespace
}  // namespace vantage
