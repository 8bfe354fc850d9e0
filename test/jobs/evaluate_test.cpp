// vantage evaluate (evaluate_job.hpp): two methods and two seeds on the small test site,
// the tables and the plot; the seed list and bad requests.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "mission_fixtures.hpp"
#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/evaluate_job.hpp"

namespace vantage::jobs {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::TempDir;

EvaluateRequest small_evaluation(const std::string& out) {
  EvaluateRequest r;
  r.out_dir = out;
  r.mission.site = std::string(VANTAGE_SOURCE_DIR) + "/test/data/mission_site";
  r.mission.samples = 300;
  r.mission.scan.h_resolution = r.mission.scan.v_resolution = 0.6 * M_PI / 180;
  r.mission.scan.max_range = 60;
  r.mission.max_views = 8;
  r.seeds = {1, 2};
  r.methods = {"vantage", "seed"};
  r.jobs = 1;
  return r;
}

TEST(Evaluate, RunsEveryMethodAndSeedAndWritesTheTablesAndThePlot) {
  TempDir dir;
  const EvaluateResult r = run_evaluation(small_evaluation(dir.file("eval")));
  EXPECT_EQ(r.failed_runs, 0) << r.markdown;
  for (const char* m : {"vantage-seed1", "vantage-seed2", "seed-seed1", "seed-seed2"})
    EXPECT_TRUE(fs::exists(dir.file("eval/") + m + "/summary.json")) << m;
  const json t = test_fixtures::read_json(dir.file("eval/evaluate.json"));
  ASSERT_EQ(t.at("runs").size(), 4u);
  for (const json& run : t.at("runs")) {
    EXPECT_FALSE(run.contains("error")) << run.dump();
    EXPECT_GT(run.at("views").get<double>(), 0) << run.dump();
    EXPECT_GT(run.at("of_ceiling").get<double>(), 0) << run.dump();
    EXPECT_LE(run.at("coverage").get<double>(), run.at("ceiling").get<double>() + 0.002) << run.dump();
  }
  // The seed's method has no stage 2.
  for (const json& run : t.at("runs"))
    if (run.at("method") == "seed") {
      EXPECT_EQ(run.at("stage2_views").get<int>(), 0) << run.dump();
    }
  for (const char* m : {"vantage", "seed"}) {
    const json& per = t.at("methods").at(m);
    EXPECT_EQ(per.at("of_ceiling").at("runs").get<int>(), 2) << per.dump();
    EXPECT_LE(per.at("of_ceiling").at("worst").get<double>(), per.at("of_ceiling").at("mean").get<double>());
  }
  ASSERT_EQ(t.at("versus_seed_method").size(), 2u);
  EXPECT_TRUE(t.at("versus_seed_method")[0].contains("vantage"));
  std::ifstream md(dir.file("eval/evaluate.md"));
  const std::string text((std::istreambuf_iterator<char>(md)), {});
  EXPECT_EQ(text, r.markdown);
  EXPECT_NE(text.find("| **vantage mean** |"), std::string::npos) << text;
  EXPECT_NE(text.find("Views to reach the coverage the seed's method ends with"), std::string::npos);
  std::ifstream png(dir.file("eval/curves.png"), std::ios::binary);
  char sig[8] = {};
  png.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  // The same command again reads the finished missions instead of running them anew.
  const EvaluateResult again = run_evaluation(small_evaluation(dir.file("eval")));
  EXPECT_EQ(again.table.at("runs"), t.at("runs"));
}

TEST(Evaluate, SeedListsAreRangesAndListsOfWholeNumbers) {
  EXPECT_EQ(parse_seed_list("1-5"), (std::vector<std::uint64_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ(parse_seed_list("3,1,7"), (std::vector<std::uint64_t>{3, 1, 7}));
  EXPECT_EQ(parse_seed_list("1-2,9"), (std::vector<std::uint64_t>{1, 2, 9}));
  for (const char* bad : {"", "1,,2", "a", "1.5", "5-1", "1,1", "1-3,2", "-3", "1-2000"}) {
    try {
      parse_seed_list(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput) << bad;
      EXPECT_NE(std::string(e.what()).find("--seeds"), std::string::npos) << e.what();
    }
  }
}

TEST(Evaluate, BadRequestsNameTheFlag) {
  EvaluateRequest r = small_evaluation("out");
  r.methods = {"vantage", "best"};
  try {
    r.validate();
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'best'"), std::string::npos) << e.what();
  }
  r = small_evaluation("");
  EXPECT_THROW(r.validate(), Error);
  r = small_evaluation("out");
  r.seeds.clear();
  EXPECT_THROW(r.validate(), Error);
}

}  // namespace
}  // namespace vantage::jobs
