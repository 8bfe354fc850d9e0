// The mission end to end on the small test site (test/data/mission_site): outputs and
// their figures, faults and recovery, bad input, and crash safety (resume after SIGKILL).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <set>
#include <thread>

#include <sys/wait.h>

#include "mission_fixtures.hpp"
#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/mission.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage::jobs {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::TempDir;
using test_fixtures::read_json;
using test_fixtures::view_list;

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

TEST(Mission, RunsBothStagesAndDeliversEveryOutput) {
  TempDir dir;
  Engine engine({.threads = 2});
  MissionRequest req = small_request(dir.file("out"));
  req.compare_baseline = true;
  const MissionResult r = run_mission(engine, req);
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
  // Per axis too (issue 15's height target is on each axis).
  for (const char* axis : {"x", "y", "z"}) {
    const double p95 = s.at("pose_errors").at("p95_abs_m").at(axis).get<double>();
    EXPECT_GE(p95, 0.0) << axis;
    EXPECT_LE(p95, s.at("pose_errors").at("max_translation_m").get<double>() + 1e-12) << axis;
  }
  // Every scanned view asked which region it is in (images + WiFi, at 15 h against
  // noon references) and mostly got it right.
  for (const auto& v : s.at("views"))
    if (v.at("status") == "scanned") {
      EXPECT_TRUE(v.at("region").is_object()) << v.dump();
    }
  EXPECT_GT(s.at("regions").at("checked").get<int>(), 0);
  EXPECT_GE(s.at("regions").at("accuracy").get<double>(), 0.7);
  EXPECT_TRUE(fs::exists(dir.file("out/regions.db")));
  // The mesh against the true surfaces (the seed's goal: centimetres).
  EXPECT_LT(s.at("model").at("error_mean_m").get<double>(), 0.03);
  EXPECT_GT(s.at("model").at("batch_registration").at("edges").get<int>(), 0);
  // The baselines of the same run: stage 1 alone covers less than both stages.
  const json& b = s.at("baseline");
  EXPECT_LT(b.at("stage1_only").at("coverage").get<double>(), s.at("coverage").at("surface").get<double>());
  EXPECT_EQ(b.at("stage1_only").at("views").get<int>(), r.stage1_views);
  EXPECT_GT(b.at("seed_method").at("views").get<int>(), 0);
  EXPECT_GT(b.at("seed_method").at("coverage").get<double>(), 0.3);
  EXPECT_GT(b.at("seed_method").at("distance_m").get<double>(), 0);
  // Stage-2 steps have their Fig. 14.
  for (const auto& v : s.at("views"))
    if (v.at("stage") == 2) {
      EXPECT_TRUE(fs::exists(dir.file("out/") + v.at("nbv").at("figure").get<std::string>()));
    }
}

TEST(Mission, TheCoverageCeilingBoundsTheCoverageAndIsCachedPerSite) {
  TempDir dir;
  Engine engine({.threads = 2});
  MissionRequest req = small_request(dir.file("a"));
  req.max_views = 4;
  req.cache_dir = dir.file("cache");
  ASSERT_TRUE(run_mission(engine, req).finished);
  const json a = read_json(dir.file("a/summary.json")).at("coverage");
  const double ceiling = a.at("ceiling").get<double>();
  EXPECT_GT(ceiling, 0.8);
  EXPECT_LE(ceiling, 1.0);
  // What the scans capture at their true poses is capturable (patches of a 5 cm
  // tolerance next to a corner may count one way and not the other: 0.2 points).
  EXPECT_LE(a.at("surface_true_poses").get<double>(), ceiling + 0.002);
  EXPECT_NEAR(a.at("of_ceiling").get<double>(), a.at("surface").get<double>() / ceiling, 1e-12);
  const json& method = a.at("ceiling_method");
  EXPECT_TRUE(method.at("cached").is_null());
  EXPECT_TRUE(method.at("converged").get<bool>()) << method.dump();
  EXPECT_GE(method.at("levels").size(), 2u);
  // The same site and settings with another seed's mission: read from the cache.
  req.out_dir = dir.file("b");
  req.seed = 4;
  ASSERT_TRUE(run_mission(engine, req).finished);
  const json b = read_json(dir.file("b/summary.json")).at("coverage");
  EXPECT_EQ(b.at("ceiling").get<double>(), ceiling);
  EXPECT_TRUE(b.at("ceiling_method").at("cached").is_string()) << b.at("ceiling_method").dump();
  // A damaged cache file (not JSON, or JSON of the wrong shape) is recomputed, not an error.
  int round = 0;
  for (const char* damage : {"{not json", R"({"key": 5, "version": "1", "capturable": [], "method": 2})"}) {
    for (const auto& f : fs::directory_iterator(dir.file("cache"))) std::ofstream(f.path()) << damage;
    req.out_dir = dir.file("c" + std::to_string(++round));
    ASSERT_TRUE(run_mission(engine, req).finished) << damage;
    const json c = read_json(req.out_dir + "/summary.json").at("coverage");
    EXPECT_EQ(c.at("ceiling").get<double>(), ceiling) << damage;
    EXPECT_TRUE(c.at("ceiling_method").at("cached").is_null()) << damage;
  }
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
    if (v.at("status") == "scanned") {
      EXPECT_GE(v.at("attempts").get<int>(), 1);
    }
}

// A scanner that never returns: no view is scanned, and the mission still ends with its
// summary and report, saying so, instead of failing on an empty cloud (seen when every
// view of a mission was skipped).
TEST(Mission, AMissionThatTakesNoScanStillDeliversItsSummaryAndReport) {
  TempDir dir;
  Engine engine({.threads = 2});
  MissionRequest req = small_request(dir.file("out"));
  req.inject = "scanner-fail=1";
  const MissionResult r = run_mission(engine, req);
  ASSERT_TRUE(r.finished);
  const json s = json::parse(r.summary_json);
  for (const auto& v : s.at("views")) EXPECT_NE(v.at("status"), "scanned");
  EXPECT_NE(s.at("stop_reason").get<std::string>().find("not scanned"), std::string::npos) << s.at("stop_reason");
  EXPECT_TRUE(s.at("outputs").at("points").is_null());
  EXPECT_FALSE(fs::exists(dir.file("out/cloud.ply")));
  EXPECT_TRUE(fs::exists(dir.file("out/report.html")));
  EXPECT_EQ(s.at("coverage").at("surface").get<double>(), 0.0);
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

TEST(Mission, AGpsDropoutIsRiddenOutOnOdometryTheMapAndRegistration) {
  TempDir dir;
  Engine engine({.threads = 2});
  MissionRequest req = small_request(dir.file("out"));
  req.inject = "gps-off=100:500";  // robot seconds: most of stage 1
  req.max_views = 10;
  const MissionResult r = run_mission(engine, req);
  ASSERT_TRUE(r.finished);
  const json s = json::parse(r.summary_json);
  // On odometry alone the scans' initial poses drifted by decimetres (0.24-0.72 m on
  // this run before the map fix); each scan's returns matched to the map's walls keep
  // them at centimetres, and registration keeps them there.
  int scanned = 0;
  double initial = 0;
  for (const auto& v : s.at("views")) {
    if (v.at("status") != "scanned" || !v.at("pose_error_initial").is_object()) continue;
    ++scanned;
    const double e = v.at("pose_error_initial").at("translation_m").get<double>();
    EXPECT_LT(e, 0.2) << v.dump();
    initial += e;
  }
  ASSERT_GE(scanned, 6);
  EXPECT_LT(initial / scanned, 0.06);
  EXPECT_GE(s.at("faults").value("map_fixes", 0), scanned / 2);
  EXPECT_LT(s.at("pose_errors").at("mean_translation_m").get<double>(), 0.1);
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

TEST(MissionCli, KilledAtRandomPointsResumesToTheSameViewsWithNoScanLostOrTakenTwice) {
  TempDir dir;
  const std::string common = site() + " --seed 3 --voxel 1 --samples 300 --scan-resolution 0.6 --max-views 10";
  const auto whole = test::run_vantage("mission " + common + " -o " + dir.file("whole") + " --json");
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  const json expected = json::parse(whole.out);
  const double wall = expected.at("time_s").at("total").get<double>();

  // SIGKILL after a random share of the uninterrupted run's time, then --resume, again
  // and again until a run finishes (each run at least gets past its set-up).
  std::mt19937 rng(20261213);
  std::uniform_real_distribution<double> share(0.05, 0.6);
  int kills = 0;
  bool finished = false;
  for (int round = 0; round < 12 && !finished; ++round) {
    const bool first = round == 0;
    const std::string args = "mission " + common + " -o " + dir.file("killed") + (first ? "" : " --resume");
    const double after = round < 8 ? std::max(0.3, share(rng) * wall) : 600.0;
    char cmd[64];
    std::snprintf(cmd, sizeof cmd, "timeout -s KILL %.2f ", after);
    const std::string err = dir.file("round.err");
    const int status =
        std::system((std::string(cmd) + "'" + VANTAGE_CLI_PATH + "' " + args + " >/dev/null 2>'" + err + "'").c_str());
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (code == 137) {
      ++kills;
      ASSERT_TRUE(test_fixtures::store_lock_released(dir.file("killed/site.vantage")))
          << "round " << round << ": the killed mission's store lock was not released in 10 s";
      continue;
    }
    std::ifstream in(err);
    const std::string said((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_EQ(code, 0) << "round " << round << ": " << args << "\n" << said.substr(said.size() > 2000 ? said.size() - 2000 : 0);
    finished = true;
  }
  ASSERT_TRUE(finished);
  EXPECT_GE(kills, 1);
  const json got = read_json(dir.file("killed/summary.json"));
  EXPECT_EQ(view_list(got), view_list(expected));
  // Every scanned view has exactly one scan in the store, and no scan is there twice.
  ScanStore store(dir.file("killed/site.vantage"), StoreOptions{.read_only = true});
  std::set<std::string> names;
  for (const ScanInfo& s : store.scans()) EXPECT_TRUE(names.insert(s.meta.name).second) << s.meta.name;
  int scanned = 0;
  for (const auto& v : got.at("views")) scanned += v.at("status") == "scanned";
  EXPECT_EQ(static_cast<int>(store.scans().size()), scanned);
}

}  // namespace
}  // namespace vantage::jobs
