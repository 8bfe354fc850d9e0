// End to end on the bundled example site (examples/quad, 13 regions): the simulated
// robot builds the reference database at noon, and queries under another lighting are
// localized by images, by WiFi and by both (issue 6, "Interface and evaluation"). Small
// panoramas, a coarse reference grid and few queries keep it to seconds; the full-size
// figures are in bench/README.md ("Topological localization").
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>

#include "test_support.hpp"
#include "vantage/localization/localization_db.hpp"

namespace vantage {
namespace {

const std::string kQuad = std::string(VANTAGE_SOURCE_DIR) + "/examples/quad";

class TopoEval : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    db_ = dir_->file("quad.db");
    const auto r = test::run_vantage("localize build-db '" + kQuad + "' -o '" + db_ +
                                     "' --spacing 8 --width 128 --height 32 --seed 3 --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    build_ = nlohmann::json::parse(r.out);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static test::TempDir* dir_;
  static std::string db_;
  static nlohmann::json build_;
};
test::TempDir* TopoEval::dir_ = nullptr;
std::string TopoEval::db_;
nlohmann::json TopoEval::build_;

TEST_F(TopoEval, DatabaseCoversAllThirteenRegions) {
  EXPECT_EQ(build_["regions"], 13);
  EXPECT_EQ(build_["access_points"], 20);
  for (const auto& [name, n] : build_["per_region"].items()) EXPECT_GE(n.get<int>(), 20) << name;
  const auto db = localization::read_localization_db(db_);
  EXPECT_EQ(db.regions.size(), 13u);
  EXPECT_EQ(db.image_width, 128);
  EXPECT_EQ(db.time_of_day, 12.0);
  EXPECT_EQ(db.samples.size(), build_["samples"].get<std::size_t>());
}

TEST_F(TopoEval, CombinedBeatsEachMethodUnderOvercastLight) {
  const auto r = test::run_vantage("localize eval '" + kQuad + "' --db '" + db_ +
                                   "' --lighting overcast --samples 6 --seed 11 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const double image = j["image"]["accuracy"], wifi = j["wifi"]["accuracy"], both = j["combined"]["accuracy"];
  EXPECT_GT(both, image);
  EXPECT_GT(both, wifi);
  EXPECT_GE(both, 0.85);
  EXPECT_GE(image, 0.5);  // the sky-aware normalisation holds under a grey sky
  ASSERT_EQ(j["regions"].size(), 13u);
  EXPECT_EQ(j["queries"], 13 * 6);
  // The confusion matrix: 13 x 13, rows sum to the queries per region, the diagonal
  // holds the combined method's hits.
  ASSERT_EQ(j["confusion"].size(), 13u);
  int diagonal = 0;
  for (std::size_t t = 0; t < 13; ++t) {
    int row = 0;
    for (int v : j["confusion"][t]) row += v;
    EXPECT_EQ(row, 6);
    diagonal += j["confusion"][t][t].get<int>();
  }
  EXPECT_EQ(diagonal, j["combined"]["correct"].get<int>());
  EXPECT_GT(j["combined"]["mean_confidence"].get<double>(), j["image"]["mean_confidence"].get<double>());
}

TEST_F(TopoEval, SameSeedSameAnswerAtAnyThreadCount) {
  const std::string args = "localize eval '" + kQuad + "' --db '" + db_ +
                           "' --lighting dawn --samples 2 --seed 5 --image-weight 1 --wifi-weight 1 --json";
  auto a = nlohmann::json::parse(test::run_vantage(args + " --threads 1").out);
  auto b = nlohmann::json::parse(test::run_vantage(args + " --threads 2").out);
  for (auto* j : {&a, &b}) j->erase("time_s");
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace vantage
