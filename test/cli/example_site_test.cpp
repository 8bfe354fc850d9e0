// The bundled example sites (examples/quad, examples/oldtown) run through the main job's
// commands: the map loads, stage 1 covers every facade the streets see, the tour drives to
// every view, and the simulator builds and scans its scene.
#include <nlohmann/json.hpp>

#include <fstream>
#include <iterator>

#include "test_support.hpp"

namespace vantage {
namespace {

const std::string kQuad = std::string(VANTAGE_SOURCE_DIR) + "/examples/quad";
const std::string kOldTown = std::string(VANTAGE_SOURCE_DIR) + "/examples/oldtown";

TEST(ExampleSite, QuadPlansAFullCoverAndATourOfItsReachableViews) {
  test::TempDir dir;
  const std::string views = dir.file("views.geojson");
  auto r = test::run_vantage("plan-views '" + kQuad + "/site.geojson' --seed 1 -o '" + views +
                             "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto plan = nlohmann::json::parse(r.out);
  // Everything the streets see is covered; the walls of hall b-7's closed courtyard are
  // what no reachable position sees.
  EXPECT_EQ(plan["reachable_coverage"], 1.0);
  EXPECT_GT(plan["coverage"], 0.98);
  EXPECT_GT(plan["unreachable_length_m"], 0.0);
  EXPECT_GT(plan["views"], 10);
  r = test::run_vantage("tour '" + kQuad + "/site.geojson' '" + views + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto tour = nlohmann::json::parse(r.out);
  // Every view is where the robot can drive.
  EXPECT_EQ(tour["views"].get<int>(), plan["views"].get<int>());
  EXPECT_EQ(tour["skipped_views"].size(), 0u);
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

// The second site: passages into a courtyard, a U, a terrace of touching houses, a
// cloister's closed court and a free-standing tower.
TEST(ExampleSite, OldTownPlansAFullCoverWhereReachableAndItsSceneScans) {
  test::TempDir dir;
  const std::string views = dir.file("views.geojson");
  auto r = test::run_vantage("plan-views '" + kOldTown + "/site.geojson' --seed 1 --robot-radius 1.2 -o '" +
                             views + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto plan = nlohmann::json::parse(r.out);
  EXPECT_EQ(plan["reachable_coverage"], 1.0);
  // The cloister's court (30 + 14 m each way) is what no reachable position sees; the
  // courtyard behind the 4 and 5 m passages is reached.
  EXPECT_NEAR(plan["unreachable_length_m"].get<double>(), 88.0, 1e-6);
  r = test::run_vantage("tour '" + kOldTown + "/site.geojson' '" + views + "' --robot-radius 1.2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto tour = nlohmann::json::parse(r.out);
  EXPECT_EQ(tour["views"].get<int>(), plan["views"].get<int>());
  EXPECT_EQ(tour["skipped_views"].size(), 0u);
  r = test::run_vantage("sim scene '" + kOldTown + "' -o '" + dir.file("scene.ply") + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto scene = nlohmann::json::parse(r.out);
  EXPECT_GE(scene["objects"]["building"], 11);  // the terrace is one block or five
  EXPECT_GE(scene["objects"]["column"], 2);      // the two porticoes, and generated ones
  r = test::run_vantage("sim scan '" + kOldTown + "' --at 90,82 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(nlohmann::json::parse(r.out)["points"], 100000);
}

TEST(ExampleSite, ScanStoredAndIntegratedGivesAVdbThatOpenVdbToolsRead) {
  if (std::system("command -v vdb_print >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "vdb_print missing (Debian package libopenvdb-tools, in scripts/install-deps.sh)";
  test::TempDir dir;
  const std::string scan = dir.file("scan.ply"), store = dir.file("site.vantage");
  const std::string grid = dir.file("voxels.vdb");
  ASSERT_EQ(test::run_vantage("sim scan '" + kQuad + "' --at 40,8 -o '" + scan + "'").exit_code, 0);
  ASSERT_EQ(test::run_vantage("store import '" + store + "' '" + scan + "' --pose 40,8,1,0,0,0,1")
                .exit_code,
            0);
  auto r = test::run_vantage("integrate '" + store + "' -o '" + grid + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["occupied"], 500);
  EXPECT_GT(j["empty"], j["occupied"]);
  const std::string listing = dir.file("listing.txt");
  ASSERT_EQ(std::system(("vdb_print -l '" + grid + "' > '" + listing + "' 2>&1").c_str()), 0);
  std::ifstream in(listing);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("vantage_states"), std::string::npos) << text;
  EXPECT_NE(text.find("Max value: 2"), std::string::npos) << text;
}

}  // namespace
}  // namespace vantage
