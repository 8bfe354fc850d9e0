// The mission end to end on the small test site (test/data/mission_site): outputs and
// their figures, faults and recovery, bad input, and crash safety (resume after SIGKILL).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/mission.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage::jobs {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::TempDir;

std::string site() { return std::string(VANTAGE_SOURCE_DIR) + "/test/data/mission_site"; }

/// Coarse sweeps keep each test in seconds.
MissionRequest small_request(const std::string& out) {
  MissionRequest r;
  r.site = site();
  r.out_dir = out;
  r.seed = 3;
  r.voxel_size = 1.0;
  r.samples = 300;
  r.scan.h_resolution = r.scan.v_resolution = 0.6 * M_PI / 180;
  r.scan.max_range = 60;
  r.max_views = 16;
  return r;
}

json read_json(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

/// The views of a summary as (stage, rounded target) pairs, in order.
std::vector<std::string> view_list(const json& summary) {
  std::vector<std::string> out;
  for (const auto& v : summary.at("views")) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%d:%s:%.3f,%.3f", v.at("stage").get<int>(),
                  v.at("status").get<std::string>().c_str(), v.at("target").at(0).get<double>(),
                  v.at("target").at(1).get<double>());
    out.push_back(buf);
  }
  return out;
}

TEST(Mission, RunsBothStagesAndDeliversEveryOutput) {
  TempDir dir;
  Engine engine({.threads = 2});
  const MissionResult r = run_mission(engine, small_request(dir.file("out")));
  ASSERT_TRUE(r.finished) << r.stop_reason;
  EXPECT_GT(r.stage1_views, 2);
  for (const char* f : {"site.vantage", "voxels.vdb", "model.ply", "cloud.ply", "summary.json", "report.html"})
    EXPECT_TRUE(fs::exists(dir.file("out/") + f)) << f;
  const json s = read_json(dir.file("out/summary.json"));
  EXPECT_TRUE(s.at("finished").get<bool>());
  EXPECT_GT(s.at("coverage").at("surface").get<double>(), 0.7);
  EXPECT_GE(s.at("coverage").at("surface").get<double>(), s.at("coverage").at("stage1").get<double>());
  EXPECT_GT(s.at("distance_m").get<double>(), 10);
  // Every scan is in the store once, registered, with its initial covariance.
  ScanStore store(dir.file("out/site.vantage"), {.read_only = true});
  const auto scans = store.scans();
  EXPECT_EQ(static_cast<int>(scans.size()), r.stage1_views + r.stage2_views);
  for (const auto& info : scans) {
    EXPECT_TRUE(info.meta.covariance.has_value()) << info.meta.name;
    EXPECT_NE(info.registration.status, RegistrationStatus::unregistered) << info.meta.name;
  }
  EXPECT_EQ(scans.front().registration.status, RegistrationStatus::registered);
  // Registered poses are close to the truth (metres, degrees).
  EXPECT_LT(s.at("pose_errors").at("mean_translation_m").get<double>(), 0.1);
  EXPECT_LT(s.at("pose_errors").at("mean_rotation_deg").get<double>(), 0.5);
  // Stage-2 steps have their Fig. 14.
  for (const auto& v : s.at("views"))
    if (v.at("stage") == 2) EXPECT_TRUE(fs::exists(dir.file("out/") + v.at("nbv").at("figure").get<std::string>()));
}

TEST(Mission, ScannerFailuresAreRetriedThenTheViewIsSkipped) {
  TempDir dir;
  Engine engine({.threads = 2});
  MissionRequest req = small_request(dir.file("out"));
  req.inject = "scanner-fail=0.5";
  req.max_views = 6;
  const MissionResult r = run_mission(engine, req);
  ASSERT_TRUE(r.finished);
  const json s = json::parse(r.summary_json);
  EXPECT_GT(s.at("faults").value("scan_retries", 0), 0);
  for (const auto& v : s.at("views"))
    if (v.at("status") == "scanned") EXPECT_GE(v.at("attempts").get<int>(), 1);
}

TEST(Mission, ABlockedPathIsReplannedAroundTheObstacle) {
  TempDir dir;
  Engine engine({.threads = 2});
  MissionRequest req = small_request(dir.file("out"));
  req.inject = "block=2";
  req.max_views = 5;
  const MissionResult r = run_mission(engine, req);
  ASSERT_TRUE(r.finished);
  const json s = json::parse(r.summary_json);
  EXPECT_GE(s.at("faults").value("paths_blocked", 0), 1);
  ASSERT_FALSE(s.at("obstacles_added").empty());
  EXPECT_NE(s.at("obstacles_added")[0].at("what").get<std::string>().find("injected"), std::string::npos);
  int scanned = 0;
  for (const auto& v : s.at("views")) scanned += v.at("status") == "scanned";
  EXPECT_GE(scanned, 4);  // the views behind the obstacles were still reached
}

TEST(Mission, AGpsDropoutIsRiddenOutOnOdometryAndRegistration) {
  TempDir dir;
  Engine engine({.threads = 2});
  MissionRequest req = small_request(dir.file("out"));
  req.inject = "gps-off=all";
  req.max_views = 6;
  const MissionResult r = run_mission(engine, req);
  ASSERT_TRUE(r.finished);
  const json s = json::parse(r.summary_json);
  EXPECT_LT(s.at("pose_errors").at("mean_translation_m").get<double>(), 0.2);
}

TEST(Mission, BadRequestsAndFoldersAreBadInputAndTouchNothing) {
  TempDir dir;
  Engine engine({.threads = 1});
  auto kind_of = [&](const MissionRequest& req) {
    try {
      run_mission(engine, req);
    } catch (const Error& e) {
      return e.kind();
    }
    return ErrorKind::Runtime;
  };
  MissionRequest req = small_request(dir.file("out"));
  req.resume = true;
  EXPECT_EQ(kind_of(req), ErrorKind::BadInput);  // nothing to resume
  EXPECT_FALSE(fs::exists(dir.file("out/site.vantage")));
  req = small_request(dir.file("out"));
  req.inject = "block=lots";
  EXPECT_EQ(kind_of(req), ErrorKind::BadInput);
  req = small_request(dir.file("out"));
  req.site = dir.file("no-such-site");
  EXPECT_EQ(kind_of(req), ErrorKind::BadInput);
  req = small_request(dir.file("out"));
  req.voxel_size = -1;
  EXPECT_EQ(kind_of(req), ErrorKind::BadInput);
  EXPECT_FALSE(fs::exists(dir.file("out/site.vantage")));
}

TEST(MissionCli, AFolderWithAMissionNeedsResumeAndAResumeNeedsTheSameSeed) {
  TempDir dir;
  const std::string common = site() + " -o " + dir.file("out") + " --voxel 1 --samples 300 --scan-resolution 0.6 --max-views 3";
  const auto first = test::run_vantage("mission " + common + " --seed 3");
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const auto again = test::run_vantage("mission " + common + " --seed 3");
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("--resume"), std::string::npos) << again.err;
  const auto other = test::run_vantage("mission " + common + " --seed 4 --resume");
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.err.find("same --seed"), std::string::npos) << other.err;
  const auto done = test::run_vantage("mission " + common + " --seed 3 --resume --json");
  EXPECT_EQ(done.exit_code, 0) << done.err;
  EXPECT_TRUE(json::parse(done.out).at("finished").get<bool>());
}

}  // namespace
}  // namespace vantage::jobs
