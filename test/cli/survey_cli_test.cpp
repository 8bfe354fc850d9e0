// `vantage sim survey`: a store scanned from a grid without driving, the initial poses a
// field crew has, the true poses beside it; refused cleanly when it would overwrite or
// when a given view is not in free space.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_support.hpp"

namespace vantage {
namespace {

using test::run_vantage;
using test::TempDir;

const std::string kQuad = std::string(VANTAGE_SOURCE_DIR) + "/examples/quad";

std::string q(const std::string& s) { return "'" + s + "'"; }

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return nlohmann::json::parse(ss.str());
}

const std::string kFast = " --spacing 40 --scan-resolution 1";

TEST(SurveyCli, ScansEveryFreeGridPointWithACrewsInitialPoses) {
  TempDir dir;
  const auto store = dir.file("survey.vantage");
  auto r = run_vantage("sim survey " + q(kQuad) + " -o " + q(store) + kFast + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto truth = read_json(store + ".truth.json");
  ASSERT_GT(j["scans"].get<int>(), 10);
  EXPECT_LE(j["scans"].get<int>(), j["positions_planned"].get<int>());
  EXPECT_EQ(truth["scans"].size(), j["scans"].get<std::size_t>());
  r = run_vantage("store ls " + q(store) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["scans"].size(), j["scans"].get<std::size_t>());
  EXPECT_FALSE(std::filesystem::exists(store + ".partial"));
  double worst_xy = 0, sum_xy = 0;
  for (const auto& s : truth["scans"]) {
    const auto& t = s["T_world_scan_true"];
    const auto& i = s["T_world_scan_initial"];
    const double dxy = std::hypot(t[3].get<double>() - i[3].get<double>(), t[7].get<double>() - i[7].get<double>());
    worst_xy = std::max(worst_xy, dxy);
    sum_xy += dxy;
    // Level estimates of a level scanner; heights within a metre (the ground is uneven).
    EXPECT_NEAR(i[11].get<double>(), t[11].get<double>(), 1.0);
    EXPECT_NEAR(i[10].get<double>(), 1.0, 1e-3);
    // The planned position: within 5 placement sigmas of the truth.
    EXPECT_LT(std::hypot(t[3].get<double>() - s["planned"][0].get<double>(),
                         t[7].get<double>() - s["planned"][1].get<double>()),
              1.5);
  }
  // Errors are there (a crew does not know the truth) and realistic (GPS, placement).
  EXPECT_GT(sum_xy / static_cast<double>(truth["scans"].size()), 0.01);
  EXPECT_LT(worst_xy, 3.0);
}

TEST(SurveyCli, TheSameSeedGivesTheSameSurvey) {
  TempDir dir;
  ASSERT_EQ(run_vantage("sim survey " + q(kQuad) + " -o " + q(dir.file("a.vantage")) + kFast).exit_code, 0);
  ASSERT_EQ(run_vantage("sim survey " + q(kQuad) + " -o " + q(dir.file("b.vantage")) + kFast).exit_code, 0);
  ASSERT_EQ(run_vantage("sim survey " + q(kQuad) + " -o " + q(dir.file("c.vantage")) + kFast + " --seed 2").exit_code,
            0);
  auto a = read_json(dir.file("a.vantage.truth.json"));
  auto b = read_json(dir.file("b.vantage.truth.json"));
  auto c = read_json(dir.file("c.vantage.truth.json"));
  EXPECT_EQ(a["scans"], b["scans"]);
  EXPECT_NE(a["scans"], c["scans"]);
}

TEST(SurveyCli, AnExistingStoreOrAViewInABuildingIsRefusedAndNothingIsLeft) {
  TempDir dir;
  const auto store = dir.file("there.vantage");
  test::write_text(store, "not a store");
  auto r = run_vantage("sim survey " + q(kQuad) + " -o " + q(store) + kFast);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("there.vantage"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("already exists"), std::string::npos) << r.err;

  // The quad's first building's first vertex nudged inside: the second view.
  const auto site = read_json(kQuad + "/site.geojson");
  const nlohmann::json* ring = nullptr;
  for (const auto& f : site["features"])
    if (f["properties"].value("kind", "building") == "building" && f["geometry"]["type"] == "Polygon") {
      ring = &f["geometry"]["coordinates"][0];
      break;
    }
  ASSERT_NE(ring, nullptr);
  double cx = 0, cy = 0;
  for (std::size_t k = 0; k + 1 < ring->size(); ++k) {
    cx += (*ring)[k][0].get<double>() / static_cast<double>(ring->size() - 1);
    cy += (*ring)[k][1].get<double>() / static_cast<double>(ring->size() - 1);
  }
  const auto views = dir.file("views.geojson");
  test::write_text(views, nlohmann::json{{"type", "FeatureCollection"},
                                         {"features",
                                          {{{"type", "Feature"},
                                            {"geometry", {{"type", "Point"}, {"coordinates", {2, 2}}}},
                                            {"properties", nlohmann::json::object()}},
                                           {{"type", "Feature"},
                                            {"geometry", {{"type", "Point"}, {"coordinates", {cx, cy}}}},
                                            {"properties", nlohmann::json::object()}}}}}
                              .dump());
  const auto out = dir.file("views.vantage");
  r = run_vantage("sim survey " + q(kQuad) + " -o " + q(out) + " --views " + q(views));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("views.geojson"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("feature 1"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(out + ".partial"));
  EXPECT_FALSE(std::filesystem::exists(out + ".truth.json"));
}

}  // namespace
}  // namespace vantage
