// What a run reports: progress snapshots, per-job metrics, the Chrome trace, and the
// configuration and graph checks.
#include <time.h>

#include <nlohmann/json.hpp>
#include <tbb/info.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>

#include "engine_test_util.hpp"
#include "test_support.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::test {
namespace {

using std::chrono::milliseconds;

class EngineReport : public ::testing::TestWithParam<int> {};

TEST_P(EngineReport, ProgressSnapshotsSumUnitsAndNameRunningJobs) {
  Engine engine({.threads = GetParam()});
  std::atomic<bool> saw_partial{false};
  std::vector<ProgressSnapshot> snapshots;
  RunOptions options;
  options.progress_interval = milliseconds(2);
  options.on_progress = [&](const ProgressSnapshot& s) {
    snapshots.push_back(s);
    if (s.units_done == 40 && s.units_total == 100 && s.jobs_running == 1 &&
        s.running == std::vector<std::string>{"scan"}) {
      saw_partial = true;
    }
  };
  JobGraph graph;
  const JobId scan = graph.add("scan", ResourceClass::io, {}, [&](JobContext& ctx) {
    ctx.set_total(100);
    ctx.add_done(40);
    // Hold the job until the callback has seen its partial progress.
    EXPECT_TRUE(wait_until([&] { return saw_partial.load(); }));
    ctx.add_done(60);
  });
  for (int i = 0; i < 2; ++i) {
    graph.add(numbered("tally", i), ResourceClass::cpu, {scan}, [](JobContext& ctx) {
      ctx.set_total(10);
      for (int k = 0; k < 10; ++k) ctx.add_done(1);
    });
  }
  const RunReport report = engine.run(graph, options);
  ASSERT_TRUE(report.ok());
  EXPECT_TRUE(saw_partial.load());
  ASSERT_FALSE(snapshots.empty());
  for (std::size_t i = 1; i < snapshots.size(); ++i) {
    EXPECT_GE(snapshots[i].units_done, snapshots[i - 1].units_done);
    EXPECT_GE(snapshots[i].jobs_finished, snapshots[i - 1].jobs_finished);
  }
  const ProgressSnapshot& last = snapshots.back();  // the final call, after every job
  EXPECT_EQ(last.units_done, 120u);
  EXPECT_EQ(last.units_total, 120u);
  EXPECT_EQ(last.jobs_total, 3u);
  EXPECT_EQ(last.jobs_finished, 3u);
  EXPECT_EQ(last.jobs_running, 0u);
  EXPECT_TRUE(last.running.empty());
}

double own_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

TEST_P(EngineReport, MetricsRecordTimesUnitsAndWorkerLanes) {
  const int threads = GetParam();
  Engine engine({.threads = threads, .io_threads = 2});
  JobGraph graph;
  const JobId spin = graph.add("spin", ResourceClass::cpu, {}, [](JobContext& ctx) {
    ctx.set_total(5);
    const double start = own_cpu_seconds();
    volatile std::uint64_t sink = 0;
    while (own_cpu_seconds() - start < 0.03) sink = sink + 1;
    ctx.add_done(5);
  });
  const JobId io = graph.add("io", ResourceClass::io, {spin}, [](JobContext&) {
    std::this_thread::sleep_for(milliseconds(20));
  });
  const JobId fail = graph.add("fail", ResourceClass::cpu, {}, [](JobContext&) { throw 1; });
  const JobId skipped = graph.add("skipped", ResourceClass::cpu, {fail}, [](JobContext&) {});
  const RunReport report = engine.run(graph);

  const JobMetrics& s = report.jobs[spin].metrics;
  EXPECT_GE(s.cpu_time_s, 0.03);
  EXPECT_GE(s.wall_time_s, s.cpu_time_s - 0.002);
  EXPECT_EQ(s.units_done, 5u);
  EXPECT_EQ(s.units_total, 5u);
  EXPECT_GE(s.thread, 0);
  EXPECT_LT(s.thread, threads);

  const JobMetrics& i = report.jobs[io].metrics;
  EXPECT_GE(i.wall_time_s, 0.019);
  EXPECT_LT(i.cpu_time_s, i.wall_time_s);  // asleep, not computing
  EXPECT_GE(i.start_s, s.start_s + s.wall_time_s);
  EXPECT_GE(i.thread, threads);
  EXPECT_LT(i.thread, threads + 2);
  EXPECT_GE(report.wall_time_s, i.start_s + i.wall_time_s);

  EXPECT_GE(report.jobs[fail].metrics.thread, 0);
  EXPECT_EQ(report.jobs[skipped].metrics.thread, -1);
  EXPECT_EQ(report.jobs[skipped].metrics.wall_time_s, 0.0);

  RunOptions options;
  options.measure_cpu_time = false;
  const RunReport unmeasured = engine.run(graph, options);
  EXPECT_EQ(unmeasured.jobs[spin].metrics.cpu_time_s, 0.0);
  EXPECT_GE(unmeasured.jobs[spin].metrics.wall_time_s, 0.03);
}

INSTANTIATE_TEST_SUITE_P(Threads, EngineReport, kThreadCounts, threads_name);

TEST(EngineTrace, TraceFileIsChromeJsonWithOneCompleteEventPerJobThatRan) {
  TempDir dir;
  const std::string path = dir.file("trace.json");
  const std::string odd_name = "say \"hi\"\n\\ tab\t \x01 caf\xC3\xA9 bad\xFF";
  Engine engine({.threads = 2, .io_threads = 1});
  JobGraph graph;
  const JobId a = graph.add(odd_name, ResourceClass::cpu, {}, [](JobContext& ctx) {
    ctx.set_total(3);
    ctx.add_done(3);
  });
  graph.add("load", ResourceClass::io, {a}, [](JobContext&) {});
  const JobId bad = graph.add("bad", ResourceClass::device, {}, [](JobContext&) { throw 1; });
  graph.add("never", ResourceClass::cpu, {bad}, [](JobContext&) {});
  RunOptions options;
  options.trace_path = path;
  const RunReport report = engine.run(graph, options);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));

  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  const nlohmann::json trace = nlohmann::json::parse(in);  // throws on invalid JSON
  std::map<std::string, nlohmann::json> jobs;
  std::vector<std::string> lanes;
  for (const auto& e : trace.at("traceEvents")) {
    if (e.at("ph") == "X") {
      EXPECT_EQ(e.at("pid"), 1);
      EXPECT_GE(e.at("dur").get<double>(), 0.0);
      EXPECT_TRUE(jobs.emplace(e.at("name").get<std::string>(), e).second) << "duplicate event";
    } else if (e.at("ph") == "M" && e.at("name") == "thread_name") {
      lanes.push_back(e.at("args").at("name").get<std::string>());
    }
  }
  EXPECT_EQ(lanes, (std::vector<std::string>{"cpu worker 0", "cpu worker 1", "io worker 0"}));
  ASSERT_EQ(jobs.size(), 3u);  // "never" was skipped: it has no event
  const std::string decoded = "say \"hi\"\n\\ tab\t \x01 caf\xC3\xA9 bad\xEF\xBF\xBD";
  ASSERT_TRUE(jobs.count(decoded));
  const auto& first = jobs[decoded];
  EXPECT_EQ(first.at("cat"), "cpu");
  EXPECT_EQ(first.at("tid"), report.jobs[a].metrics.thread);
  EXPECT_EQ(first.at("args").at("outcome"), "succeeded");
  EXPECT_EQ(first.at("args").at("units_done"), 3);
  EXPECT_EQ(first.at("args").at("units_total"), 3);
  EXPECT_NEAR(first.at("ts").get<double>(), report.jobs[a].metrics.start_s * 1e6, 0.01);
  EXPECT_EQ(jobs["load"].at("cat"), "io");
  EXPECT_GE(jobs["load"].at("tid").get<int>(), 2);
  EXPECT_GE(jobs["load"].at("ts").get<double>(),
            first.at("ts").get<double>() + first.at("dur").get<double>() - 0.01);
  EXPECT_EQ(jobs["bad"].at("cat"), "device");
  EXPECT_EQ(jobs["bad"].at("args").at("outcome"), "failed");
  EXPECT_EQ(jobs["bad"].at("args").at("error"), "unknown exception");
}

TEST(EngineTrace, UnwritableTracePathFailsBeforeAnyJobRuns) {
  TempDir dir;
  Engine engine({.threads = 1});
  bool ran = false;
  JobGraph graph;
  graph.add("job", ResourceClass::cpu, {}, [&](JobContext&) { ran = true; });
  RunOptions options;
  options.trace_path = dir.file("missing/folder/trace.json");
  try {
    engine.run(graph, options);
    FAIL() << "run() did not throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_EQ(e.where().file, options.trace_path);
  }
  EXPECT_FALSE(ran);
}

TEST(EngineConfigTest, ValidateNamesTheBadField) {
  try {
    EngineConfig{.threads = -1}.validate();
    FAIL() << "validate() accepted threads = -1";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_STREQ(e.what(), "EngineConfig.threads must be >= 0, got -1");
  }
  try {
    Engine engine({.threads = 1, .io_threads = 0});
    FAIL() << "Engine accepted io_threads = 0";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_STREQ(e.what(), "EngineConfig.io_threads must be >= 1, got 0");
  }
  EXPECT_NO_THROW(EngineConfig{}.validate());
}

TEST(EngineConfigTest, ZeroThreadsMeansAllCores) {
  Engine engine;
  EXPECT_EQ(engine.threads(), tbb::info::default_concurrency());
  EXPECT_EQ(engine.io_threads(), 2);
}

TEST(EngineGraph, AddRejectsAnUnknownDependency) {
  JobGraph graph;
  graph.add("first", ResourceClass::cpu, {}, {});
  try {
    graph.add("second", ResourceClass::cpu, {5}, {});
    FAIL() << "add() accepted dep 5";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_EQ(e.where().job, "second");
    EXPECT_EQ(e.detail(), "depends on job 5, which is not in the graph (graph size 1)");
  }
  EXPECT_EQ(graph.size(), 1u);
}

TEST(EngineGraph, EmptyFunctionsAreNoOpJobsAndAGraphRunsTwice) {
  Engine engine({.threads = 2});
  int count = 0;
  JobGraph graph;
  const JobId join = graph.add("join", ResourceClass::cpu, {}, {});
  graph.add("count", ResourceClass::cpu, {join}, [&](JobContext&) { ++count; });
  EXPECT_TRUE(engine.run(graph).ok());
  EXPECT_TRUE(engine.run(graph).ok());
  EXPECT_EQ(count, 2);
  EXPECT_EQ(JobGraph{}.size(), 0u);
  JobGraph empty;
  EXPECT_TRUE(engine.run(empty).jobs.empty());
}

TEST(EngineGraph, RunFromInsideAJobIsRefused) {
  Engine engine({.threads = 2});
  JobGraph inner;
  JobGraph graph;
  graph.add("outer", ResourceClass::cpu, {}, [&](JobContext&) { engine.run(inner); });
  const RunReport report = engine.run(graph);
  EXPECT_EQ(report.jobs[0].outcome, JobOutcome::failed);
  EXPECT_EQ(report.jobs[0].error, "Engine::run() called while this engine is running a graph");
}

}  // namespace
}  // namespace vantage::test
