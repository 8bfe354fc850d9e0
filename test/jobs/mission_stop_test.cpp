// A mission stopped on request (options.cancel in process; SIGTERM or SIGINT to the
// command) at every kind of step: in stage 1, in stage 2, in the final pose graph, in
// the mesh's TSDF. Each stop leaves a checkpoint --resume continues from, and the
// resumed mission ends with the views of an uninterrupted one.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <csignal>
#include <cstdio>
#include <fstream>
#include <functional>
#include <set>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "mission_fixtures.hpp"
#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/mission.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage::jobs {
namespace {

using nlohmann::json;
using test::TempDir;
using test_fixtures::read_json;
using test_fixtures::view_list;

std::string site() { return std::string(VANTAGE_SOURCE_DIR) + "/test/data/mission_site"; }

/// The coarse sweeps of mission_test.cpp; scanner failures so that views are skipped
/// (no scan: a null scan_id in the checkpoint; seed 3 skips the first) and registrations
/// fail (a null pose_error) before the stops.
MissionRequest small_request(const std::string& out) {
  MissionRequest r;
  r.site = site();
  r.out_dir = out;
  r.seed = 3;
  r.voxel_size = 1.0;
  r.samples = 300;
  r.scan.h_resolution = r.scan.v_resolution = 0.6 * M_PI / 180;
  r.scan.max_range = 60;
  r.max_views = 10;
  r.inject = "scanner-fail=0.7";
  return r;
}

json checkpoint(const std::string& out_dir) {
  ScanStore store(out_dir + "/site.vantage", StoreOptions{.read_only = true});
  const auto c = store.checkpoint("mission");
  return c ? json::parse(*c) : json();
}

/// Every scanned view has exactly one scan in the store, and no scan is there twice.
void expect_one_scan_per_scanned_view(const std::string& out_dir, const json& summary) {
  ScanStore store(out_dir + "/site.vantage", StoreOptions{.read_only = true});
  std::set<std::string> names;
  for (const ScanInfo& s : store.scans()) EXPECT_TRUE(names.insert(s.meta.name).second) << s.meta.name;
  int scanned = 0;
  for (const auto& v : summary.at("views")) scanned += v.at("status") == "scanned";
  EXPECT_EQ(static_cast<int>(store.scans().size()), scanned);
}

TEST(MissionStop, StoppedInEachKindOfStepResumesToTheViewsOfAnUninterruptedRun) {
  TempDir dir;
  Engine engine({.threads = 2});
  const MissionResult whole = run_mission(engine, small_request(dir.file("whole")));
  ASSERT_TRUE(whole.finished) << whole.stop_reason;
  ASSERT_GT(whole.stage2_views, 0) << "the test needs stage 2";
  const json expected = json::parse(whole.summary_json);
  int skipped = 0;
  for (const auto& v : expected.at("views")) skipped += v.at("status") == "skipped";
  ASSERT_GT(skipped, 0) << "the test needs a view without a scan";
  ASSERT_GT(expected.at("faults").value("registration_failed", 0), 0) << "the test needs a failed registration";

  // Where to stop: (stage, view, what the progress shows), then the phase the stop
  // must leave checkpointed. A cancellation inside a device step lets it finish and
  // abandons the step after it; one in the delivery leaves phase "model".
  struct Stop {
    int stage, view;
    std::string doing, phase;
  };
  const Stop stops[] = {{1, 3, "scanning", "stage1"},
                        {2, 1, "driving", "stage2"},
                        {0, 0, "registering all scans", "model"},
                        {0, 0, "merging the model", "model"}};  // the mesh's TSDF
  const std::string out = dir.file("stopped");
  bool first = true;
  for (const Stop& stop : stops) {
    SCOPED_TRACE("stop at " + std::to_string(stop.stage) + "/" + std::to_string(stop.view) + " " + stop.doing);
    RunOptions options;
    MissionRequest req = small_request(out);
    req.resume = !first;
    first = false;
    bool asked = false;
    req.on_progress = [&](const MissionProgress& p) {
      if (p.stage == stop.stage && p.view == stop.view && p.doing.rfind(stop.doing, 0) == 0 && !asked) {
        asked = true;
        options.cancel.cancel();
      }
    };
    const MissionResult r = run_mission(engine, req, options);
    ASSERT_TRUE(asked);
    EXPECT_FALSE(r.finished);
    EXPECT_NE(r.stop_reason.find("stopped on request"), std::string::npos) << r.stop_reason;
    EXPECT_FALSE(json::parse(r.summary_json).at("finished").get<bool>());
    const json c = checkpoint(out);
    EXPECT_EQ(c.at("phase"), stop.phase) << c.at("phase");
  }
  MissionRequest req = small_request(out);
  req.resume = true;
  const MissionResult r = run_mission(engine, req);
  ASSERT_TRUE(r.finished) << r.stop_reason;
  const json got = json::parse(r.summary_json);
  EXPECT_EQ(view_list(got), view_list(expected));
  EXPECT_EQ(got.at("coverage").at("surface"), expected.at("coverage").at("surface"));
  EXPECT_EQ(got.at("pose_errors").at("scans"), expected.at("pose_errors").at("scans"));
  EXPECT_EQ(checkpoint(out).at("phase"), "done");
  expect_one_scan_per_scanned_view(out, got);
}

TEST(MissionStop, ADamagedCheckpointInTheStoreIsBadInputNamingTheKey) {
  TempDir dir;
  Engine engine({.threads = 2});
  MissionRequest req = small_request(dir.file("out"));
  req.max_views = 3;
  RunOptions options;
  req.on_progress = [&](const MissionProgress& p) {
    if (p.stage == 1 && p.view == 3) options.cancel.cancel();
  };
  ASSERT_FALSE(run_mission(engine, req, options).finished);
  const json good = checkpoint(dir.file("out"));
  ASSERT_TRUE(good.at("views").at(0).at("scan_id").is_null());  // the skipped first view
  const std::pair<std::function<void(json&)>, const char*> cases[] = {
      {[](json& j) { j["views"][0]["scan_id"] = "x"; }, "views[0].scan_id must be an integer, not a string"},
      {[](json& j) { j["filter"]["extra"]["snapshot"][2] = "x"; }, "filter.extra.snapshot[2] must be a number"},
      {[](json& j) { j["filter"]["extra"].erase("marks"); }, "filter.extra.marks is missing"},
  };
  req.resume = true;
  req.on_progress = {};
  for (const auto& [damage, expected] : cases) {
    json bad = good;
    damage(bad);
    {
      ScanStore store(dir.file("out/site.vantage"));
      store.put_checkpoint("mission", bad.dump());
    }
    try {
      run_mission(engine, req);
      ADD_FAILURE() << "no error for " << expected;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
    EXPECT_EQ(checkpoint(dir.file("out")), bad);  // the store as it was: nothing written
  }
  {
    ScanStore store(dir.file("out/site.vantage"));
    store.put_checkpoint("mission", good.dump());
  }
  EXPECT_TRUE(run_mission(engine, req).finished);
}

/// `vantage ARGS`, with `signal` sent once when a line of its stderr contains
/// `trigger`. Returns the exit status (128 + N when the signal N ended it) and stderr.
struct Signalled {
  int status = -1;
  bool sent = false;
  std::string err;
};

Signalled run_and_signal(const std::string& args, const std::string& trigger, int signal) {
  const std::string cmd = "exec '" + std::string(VANTAGE_CLI_PATH) + "' " + args;
  int fds[2];
  if (::pipe(fds) != 0) return {};
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fds[1], STDERR_FILENO);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, STDOUT_FILENO);
    ::close(fds[0]);
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(fds[1]);
  Signalled out;
  FILE* in = ::fdopen(fds[0], "r");
  char* line = nullptr;
  std::size_t cap = 0;
  while (::getline(&line, &cap, in) > 0) {
    out.err += line;
    if (!out.sent && std::string(line).find(trigger) != std::string::npos) {
      ::kill(pid, signal);
      out.sent = true;
    }
  }
  std::free(line);
  std::fclose(in);
  int status = 0;
  ::waitpid(pid, &status, 0);
  out.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return out;
}

TEST(MissionStop, SigtermAndSigintStopAfterTheStepAndResumeFinishesWithTheSameViews) {
  TempDir dir;
  const std::string common =
      site() + " --seed 3 --voxel 1 --samples 300 --scan-resolution 0.6 --max-views 10 --inject scanner-fail=0.7";
  const auto whole = test::run_vantage("mission " + common + " -o " + dir.file("whole") + " --json");
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  const json expected = json::parse(whole.out);

  const std::string out = " -o " + dir.file("stopped");
  // SIGTERM in stage 1 (during a drive): the robot ends the step, the mission stops,
  // exit 128 + 15; the message says how to continue.
  const Signalled term = run_and_signal("mission " + common + out, "stage 1, view 3", SIGTERM);
  ASSERT_TRUE(term.sent) << term.err;
  EXPECT_EQ(term.status, 143) << term.err;
  EXPECT_NE(term.err.find("mission stopped after its current step"), std::string::npos) << term.err;
  EXPECT_EQ(checkpoint(dir.file("stopped")).at("phase"), "stage1");
  // SIGINT in the final pose graph: the delivery stops, phase "model" stays.
  const Signalled intr = run_and_signal("mission " + common + out + " --resume", "model: registering all scans", SIGINT);
  ASSERT_TRUE(intr.sent) << intr.err;
  EXPECT_EQ(intr.status, 130) << intr.err;
  EXPECT_NE(intr.err.find("mission stopped after its current step"), std::string::npos) << intr.err;
  EXPECT_EQ(intr.err.find("cancelled"), std::string::npos) << intr.err;
  EXPECT_EQ(checkpoint(dir.file("stopped")).at("phase"), "model");
  EXPECT_FALSE(std::filesystem::exists(dir.file("stopped/summary.json")));

  const auto done = test::run_vantage("mission " + common + out + " --resume --json");
  ASSERT_EQ(done.exit_code, 0) << done.err;
  const json got = json::parse(done.out);
  EXPECT_TRUE(got.at("finished").get<bool>());
  EXPECT_EQ(view_list(got), view_list(expected));
  expect_one_scan_per_scanned_view(dir.file("stopped"), got);
}

}  // namespace
}  // namespace vantage::jobs
