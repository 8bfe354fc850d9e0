// `vantage integrate` and `vantage nbv` end to end on a store of simulated scans (a short
// mission on the test site makes it): the .vdb, the JSON summary, the Fig. 14 PNG, the
// localization terms (GPS sky view, WiFi coverage), and bad input that exits 2.
#include <nlohmann/json.hpp>

#include <filesystem>

#include "test_support.hpp"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::run_vantage;
using test::TempDir;

std::string q(const std::string& s) { return "'" + s + "'"; }
std::string site() { return std::string(VANTAGE_SOURCE_DIR) + "/test/data/mission_site"; }

/// Two scans of the test site in `dir`/m/site.vantage.
std::string make_store(const TempDir& dir) {
  const auto r = run_vantage("mission " + q(site()) + " -o " + q(dir.file("m")) +
                             " --seed 3 --voxel 1 --samples 300 --scan-resolution 0.6 --max-views 2");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return dir.file("m/site.vantage");
}

TEST(NbvCli, IntegrateWritesAGridAndNbvPrintsTheDecisionAndTheFigure) {
  TempDir dir;
  const std::string store = make_store(dir), map = site() + "/site.geojson";
  auto r = run_vantage("integrate " + q(store) + " --voxel 1 -o " + q(dir.file("v.vdb")) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir.file("v.vdb")));
  r = run_vantage("nbv " + q(store) + " " + q(map) + " --grid " + q(dir.file("v.vdb")) + " --max-range 60 --png " +
                  q(dir.file("fig.png")) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j.at("best").size(), 3u);
  EXPECT_GT(j.at("gain").get<long long>(), 0);
  EXPECT_GT(j.at("frontier").get<long long>(), 0);
  EXPECT_GT(j.at("candidates").get<long long>(), 0);
  EXPECT_TRUE(j.contains("score") && j.contains("time_s"));
  EXPECT_GT(fs::file_size(dir.file("fig.png")), 100u);

  // The localization terms: each changes only the score, never the gain of a candidate.
  for (const std::string& extra : {std::string(" --gps 1"), " --wifi 1 --site " + q(site())}) {
    const auto t = run_vantage("nbv " + q(store) + " " + q(map) + " --grid " + q(dir.file("v.vdb")) +
                               " --max-range 60 --json" + extra);
    ASSERT_EQ(t.exit_code, 0) << extra << ": " << t.err;
    const json k = json::parse(t.out);
    EXPECT_LE(k.at("gain").get<long long>(), j.at("gain").get<long long>()) << extra;
    EXPECT_EQ(k.at("frontier"), j.at("frontier")) << extra;
    EXPECT_GT(k.at("score").get<double>(), j.at("score").get<double>()) << extra;  // the term adds to it
  }
}

TEST(NbvCli, BadInputExitsTwoAndNamesTheProblem) {
  TempDir dir;
  const std::string store = make_store(dir), map = site() + "/site.geojson";
  auto r = run_vantage("nbv " + q(store) + " " + q(map) + " --wifi 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--site"), std::string::npos) << r.err;
  r = run_vantage("nbv " + q(store) + " " + q(map) + " --gps 1 --wifi 1 --site " + q(site()));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("exclusive"), std::string::npos) << r.err;
  r = run_vantage("nbv " + q(dir.file("none.vantage")) + " " + q(map));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("none.vantage"), std::string::npos) << r.err;
  r = run_vantage("nbv " + q(store) + " " + q(map) + " --candidate-step 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("candidate-step"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace vantage
