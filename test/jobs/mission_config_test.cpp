// MissionConfig (issue 15, part 7): every key round-trips through its JSON, bad files
// name the file and the key, differences name the key, and on the command line --config
// is read, the flags win over it, a bad file exits 2, and a resume with another
// configuration is refused naming the difference.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/mission_config.hpp"

namespace vantage::jobs {
namespace {

using nlohmann::json;
using test::TempDir;

std::string error_of(MissionConfig& c, const std::string& text) {
  try {
    c.merge_json_text(text, "my.json");
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    return e.what();
  }
  return "";
}

TEST(MissionConfig, EveryKeyRoundTripsThroughItsJson) {
  MissionConfig c;
  c.validate();
  const json defaults = json::parse(c.to_json_text());
  // Change every key, write, read into a fresh config: no difference.
  json changed = defaults;
  for (auto& [group, keys] : changed.items())
    for (auto& [key, v] : keys.items()) {
      if (v.is_boolean()) v = !v.get<bool>();
      else if (v.is_number_integer()) v = v.get<int>() + 1;
      else v = v.get<double>() * 0.5 + (v.get<double>() == 0 ? 0.25 : 0);
    }
  MissionConfig a;
  a.merge_json_text(changed.dump(), "changed.json");
  EXPECT_EQ(json::parse(a.to_json_text()), changed);
  MissionConfig b;
  b.merge_json_text(a.to_json_text(), "again.json");
  EXPECT_TRUE(a.differences(b).empty());
  EXPECT_EQ(MissionConfig{}.differences(a).size(), [&] {
    std::size_t n = 0;
    for (auto& [g, keys] : changed.items()) n += keys.size();
    return n;
  }());
  // The description lists every key once.
  const std::string doc = MissionConfig::describe();
  for (auto& [group, keys] : defaults.items())
    for (auto& [key, v] : keys.items()) EXPECT_NE(doc.find("`" + group + "." + key + "`"), std::string::npos) << key;
}

TEST(MissionConfig, AnEmptyObjectOrAPartialOneKeepsTheDefaults) {
  MissionConfig c;
  c.merge_json_text("{}", "empty.json");
  EXPECT_TRUE(MissionConfig{}.differences(c).empty());
  c.merge_json_text(R"({"stage2": {"candidate_spacing_m": 1}})", "one.json");
  ASSERT_EQ(MissionConfig{}.differences(c).size(), 1u);
  EXPECT_EQ(MissionConfig{}.differences(c)[0], "stage2.candidate_spacing_m: 2.0 -> 1.0");
}

TEST(MissionConfig, BadFilesNameTheFileAndTheKey) {
  MissionConfig c;
  EXPECT_NE(error_of(c, "{not json").find("my.json"), std::string::npos);
  EXPECT_NE(error_of(c, "[1, 2]").find("JSON object"), std::string::npos);
  EXPECT_NE(error_of(c, R"({"stage3": {}})").find("unknown group 'stage3'"), std::string::npos);
  EXPECT_NE(error_of(c, R"({"stage2": 5})").find("stage2 must be an object"), std::string::npos);
  EXPECT_NE(error_of(c, R"({"stage2": {"candidate_spacing": 1}})").find("unknown key 'stage2.candidate_spacing'"),
            std::string::npos);
  EXPECT_NE(error_of(c, R"({"stage2": {"travel_weight": "low"}})").find("stage2.travel_weight must be a number"),
            std::string::npos);
  EXPECT_NE(error_of(c, R"({"stage2": {"facade_prior": 1}})").find("stage2.facade_prior must be true or false"),
            std::string::npos);
  const std::string range = error_of(c, R"({"stage2": {"off_facade_weight": 1.5}})");
  EXPECT_NE(range.find("stage2.off_facade_weight must be in 0..1"), std::string::npos) << range;
  EXPECT_NE(range.find("got 1.5"), std::string::npos) << range;
  EXPECT_NE(error_of(c, R"({"obstacles": {"max_replans": 2.5}})").find("obstacles.max_replans must be a whole number"),
            std::string::npos);
  EXPECT_NE(error_of(c, R"({"stage2": {"max_unscanned_in_row": 1e12}})").find("stage2.max_unscanned_in_row must be in"),
            std::string::npos);
  // A rejected file changes nothing, not even its good keys before the bad one.
  MissionConfig kept;
  error_of(kept, R"({"stage2": {"candidate_spacing_m": 1, "travel_weight": -1}})");
  EXPECT_TRUE(MissionConfig{}.differences(kept).empty());
  // Values set in code are checked too.
  kept.stage2.stall_gain = 7;
  try {
    kept.validate();
    FAIL() << "accepted a stall gain of 7";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("stage2.stall_gain"), std::string::npos) << e.what();
  }
}

std::string site() { return std::string(VANTAGE_SOURCE_DIR) + "/test/data/mission_site"; }

TEST(MissionConfigCli, TheFileIsReadTheFlagsWinAndAResumeWithAnotherOneIsRefused) {
  TempDir dir;
  const std::string config = dir.file("config.json");
  test::write_text(config, R"({"stage2": {"stall_views": 3, "travel_weight": 0.3}, "model": {"mesh_voxel_m": 0.2}})");
  const std::string common =
      site() + " -o " + dir.file("out") + " --voxel 1 --samples 300 --scan-resolution 0.6 --max-views 3 --seed 3";
  const auto first = test::run_vantage("mission " + common + " --stall-views 4 --config " + config + " --json");
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const json s = json::parse(first.out);
  EXPECT_EQ(s.at("config").at("stage2").at("stall_views"), 4);  // the flag, given before --config, wins
  EXPECT_EQ(s.at("config").at("stage2").at("travel_weight"), 0.3);
  EXPECT_EQ(s.at("config").at("model").at("mesh_voxel_m"), 0.2);
  EXPECT_EQ(s.at("model").at("voxel_m"), 0.2);  // and it is what the mission used
  const auto other = test::run_vantage("mission " + common + " --resume --stall-views 4");
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.err.find("another configuration"), std::string::npos) << other.err;
  EXPECT_NE(other.err.find("stage2.travel_weight: 0.3 -> 0.1"), std::string::npos) << other.err;
  const auto same = test::run_vantage("mission " + common + " --resume --stall-views 4 --config " + config);
  EXPECT_EQ(same.exit_code, 0) << same.err;
}

TEST(MissionConfigCli, ABadFileExitsTwoNamingTheKeyAndPrintConfigListsTheKeys) {
  TempDir dir;
  const std::string config = dir.file("bad.json");
  test::write_text(config, R"({"stage2": {"nbv_range": 60}})");
  const auto r = test::run_vantage("mission " + site() + " -o " + dir.file("out") + " --config " + config);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.json"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("stage2.nbv_range"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("out")));
  const auto missing = test::run_vantage("mission " + site() + " -o " + dir.file("out") + " --config " + dir.file("none.json"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("none.json"), std::string::npos) << missing.err;
  const auto print = test::run_vantage("mission --print-config");
  EXPECT_EQ(print.exit_code, 0) << print.err;
  EXPECT_NE(print.out.find("`stage2.facade_prior`"), std::string::npos);
}

}  // namespace
}  // namespace vantage::jobs
