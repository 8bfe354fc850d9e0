#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "test_support.hpp"

namespace vantage::hw {
namespace {

using vantage::test::run_vantage;
using vantage::test::TempDir;
using vantage::test::write_text;

const std::string kSite = R"({"type": "FeatureCollection", "features": [
 {"type": "Feature", "id": "hall", "properties": {"kind": "building", "height": 12},
  "geometry": {"type": "Polygon", "coordinates": [[[10, -5], [20, -5], [20, 5], [10, 5], [10, -5]]]}}]})";

TEST(SimCli, ScanWritesAPlyAndJsonSummary) {
  TempDir dir;
  write_text(dir.file("site.geojson"), kSite);
  write_text(dir.file("scene.json"), R"({"seed": 3, "trees": [{"id": "oak", "at": [0, 8]}]})");
  const auto r = run_vantage("sim scan " + dir.path().string() + " --at 0,0,90 --h-res 1 --v-res 1 -o " +
                             dir.file("scan.ply") + " --truth " + dir.file("truth.json") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["rays"], 360 * 106);
  EXPECT_GT(j["points"].get<int>(), 1000);
  EXPECT_EQ(j["frame"], "scanner");
  EXPECT_GT(j["triangles"].get<int>(), 100);
  const auto T = j["T_world_scan_true"].get<std::vector<double>>();
  ASSERT_EQ(T.size(), 16u);
  EXPECT_NEAR(T[3], 0.0, 1e-9);    // x
  EXPECT_NEAR(T[11], 1.0, 1e-9);   // z: scanner 1 m above flat ground
  EXPECT_NEAR(T[4], 1.0, 1e-9);    // heading 90 deg: robot x is world y
  EXPECT_TRUE(std::filesystem::exists(dir.file("scan.ply")));
  std::ifstream truth_file(dir.file("truth.json"));
  const auto truth = nlohmann::json::parse(truth_file);
  ASSERT_EQ(truth["scans"].size(), 1u);
  EXPECT_EQ(truth["scans"][0]["T_world_scan"].get<std::vector<double>>(), T);
}

TEST(SimCli, SceneAndImageOutputs) {
  TempDir dir;
  write_text(dir.file("map.geojson"), kSite);
  auto r = run_vantage("sim scene " + dir.file("map.geojson") + " -o " + dir.file("scene.ply") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["objects"]["building"], 1);
  std::ifstream ply(dir.file("scene.ply"));
  std::string first;
  std::getline(ply, first);
  EXPECT_EQ(first, "ply");
  r = run_vantage("sim image " + dir.file("map.geojson") + " --at 0,0 --width 64 --height 16 --time-of-day 9 -o " +
                  dir.file("pano.png"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream png(dir.file("pano.png"), std::ios::binary);
  char sig[4] = {};
  png.read(sig, 4);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
}

TEST(SimCli, BadInputExitsTwoAndNamesTheProblem) {
  TempDir dir;
  write_text(dir.file("site.geojson"), kSite);
  auto r = run_vantage("sim scan " + dir.file("site.geojson") + " --at 15,0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("inside building 'hall'"), std::string::npos) << r.err;
  r = run_vantage("sim scan " + dir.file("site.geojson") + " --at 1,x");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--at"), std::string::npos) << r.err;
  r = run_vantage("sim scan " + dir.file("nope") + " --at 0,0");
  EXPECT_EQ(r.exit_code, 2);
  write_text(dir.file("scene.json"), R"({"vehicles": [{"at": [1]}]})");
  r = run_vantage("sim scene " + dir.path().string() + " -o " + dir.file("s.ply"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("vehicles[0]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("scene.json"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("s.ply")));
  r = run_vantage("sim image " + dir.file("site.geojson") + " --at 0,0 --overcast 2 -o " + dir.file("p.png"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--overcast"), std::string::npos) << r.err;
}

TEST(SimCli, InjectedScannerFailureExitsOne) {
  TempDir dir;
  write_text(dir.file("site.geojson"), kSite);
  const auto r = run_vantage("sim scan " + dir.file("site.geojson") + " --at 0,0 --h-res 2 --v-res 2 --inject scanner-fail=1");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("scanner: hardware error"), std::string::npos) << r.err;
}

TEST(SimCli, ScanIsDeterministicForASeed) {
  TempDir dir;
  write_text(dir.file("site.geojson"), kSite);
  const std::string base = "sim scan " + dir.file("site.geojson") + " --at 0,0 --h-res 1 --v-res 1 --seed 5 -o ";
  ASSERT_EQ(run_vantage(base + dir.file("a.xyz")).exit_code, 0);
  ASSERT_EQ(run_vantage("--threads 1 " + base + dir.file("b.xyz")).exit_code, 0);
  std::ifstream a(dir.file("a.xyz")), b(dir.file("b.xyz"));
  const std::string ta((std::istreambuf_iterator<char>(a)), {}), tb((std::istreambuf_iterator<char>(b)), {});
  EXPECT_FALSE(ta.empty());
  EXPECT_EQ(ta, tb);
}

}  // namespace
}  // namespace vantage::hw
