// End to end on the bundled example site (examples/quad, 13 regions): the simulated
// robot builds the reference database at noon, and queries under another lighting are
// localized by images, by WiFi and by both (issue 6, "Interface and evaluation"). Small
// panoramas, a coarse reference grid and few queries keep it to seconds; the full-size
// figures are in bench/README.md ("Topological localization").
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>

#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/hw/sim_models.hpp"
#include "vantage/hw/site_scene.hpp"
#include "vantage/jobs/localize_job.hpp"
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
                                     "' --spacing 6 --width 128 --height 32 --seed 3 --json");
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
  for (const auto& [name, n] : build_["per_region"].items()) EXPECT_GE(n.get<int>(), 40) << name;
  const auto db = localization::read_localization_db(db_);
  EXPECT_EQ(db.regions.size(), 13u);
  EXPECT_EQ(db.image_width, 128);
  EXPECT_EQ(db.time_of_day, 12.0);
  EXPECT_EQ(db.samples.size(), build_["samples"].get<std::size_t>());
}

TEST_F(TopoEval, CombinedBeatsEachMethodUnderOvercastLight) {
  const auto r = test::run_vantage("localize eval '" + kQuad + "' --db '" + db_ +
                                   "' --lighting overcast --samples 8 --seed 11 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const double image = j["image"]["accuracy"], wifi = j["wifi"]["accuracy"], both = j["combined"]["accuracy"];
  EXPECT_GT(both, image);
  EXPECT_GT(both, wifi);
  EXPECT_GE(both, 0.88);   // 0.904 here; 0.96 with the default 4 m grid (bench/README.md)
  EXPECT_GE(image, 0.6);   // 0.77: the sky-aware normalisation holds under a grey sky
  ASSERT_EQ(j["regions"].size(), 13u);
  EXPECT_EQ(j["queries"], 13 * 8);
  // The confusion matrix: 13 x 13, rows sum to the queries per region, the diagonal
  // holds the combined method's hits.
  ASSERT_EQ(j["confusion"].size(), 13u);
  int diagonal = 0;
  for (std::size_t t = 0; t < 13; ++t) {
    int row = 0;
    for (int v : j["confusion"][t]) row += v;
    EXPECT_EQ(row, 8);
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


TEST_F(TopoEval, RegionLocalizerAnswersOneCapture) {
  // What a mission asks at a view: one panorama and one WiFi scan at (54, 101), in
  // the region "west", under overcast light, heading 30 deg.
  const hw::SiteInput site = hw::load_site(kQuad);
  const hw::Scene scene(hw::build_scene_mesh(site.map, site.scene));
  hw::CameraModel camera;
  camera.width = 128;
  camera.height = 32;
  camera.overcast = 1;
  Pose T = Pose::Identity();
  T.translation() = Eigen::Vector3d(54, 101, scene.ground_height(54, 101) + camera.mount_height);
  T.linear() = Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const hw::RgbImage img = hw::render_panorama(scene, T, camera);
  const auto heard = hw::simulate_wifi(scene, {54, 101, scene.ground_height(54, 101) + 1.0}, {}, 99);
  jobs::RegionLocalizerSettings settings;
  settings.learn_fusion = false;
  const jobs::RegionLocalizer loc(localization::read_localization_db(db_), settings);
  const auto a = loc.localize(img, heard);
  EXPECT_EQ(a.name, "west");
  EXPECT_GT(a.probability, 0.5);
  double sum = 0;
  for (double p : a.combined.probability) sum += p;
  EXPECT_NEAR(sum, 1.0, 1e-9);
  hw::RgbImage wrong = img;
  wrong.width = 64;
  EXPECT_THROW(loc.localize(wrong, heard), Error);
}

TEST_F(TopoEval, QueryCliNamesTheRegionAndHowSure) {
  const auto r = test::run_vantage("localize query '" + kQuad + "' --db '" + db_ +
                                   "' --at 210,195,90 --image-weight 1 --wifi-weight 1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["true"], "north-east");
  EXPECT_EQ(j["region"], "north-east");
  EXPECT_GT(j["probability"].get<double>(), 0.5);
  EXPECT_EQ(j["probabilities"].size(), 13u);
  const auto bad = test::run_vantage("localize query '" + kQuad + "' --db '" + db_ + "' --at 30,30");
  EXPECT_EQ(bad.exit_code, 2);  // inside hall b-0
  EXPECT_NE(bad.err.find("free space"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace vantage
