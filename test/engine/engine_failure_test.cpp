// A job that throws fails and skips its dependents; cancellation stops a graph promptly.
#include <atomic>
#include <stdexcept>

#include "engine_test_util.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::test {
namespace {

using std::chrono::milliseconds;

JobOutcome outcome_of(const RunReport& report, const std::string& name) {
  for (const JobReport& job : report.jobs) {
    if (job.name == name) return job.outcome;
  }
  ADD_FAILURE() << "no job named " << name;
  return JobOutcome::pending;
}

class EngineFailure : public ::testing::TestWithParam<int> {};

TEST_P(EngineFailure, DependentsAreSkippedTransitivelyAndOtherBranchesFinish) {
  Engine engine({.threads = GetParam()});
  std::atomic<int> ran_after_failure{0}, ran_unrelated{0};
  JobGraph graph;
  const JobId a = graph.add("parse", ResourceClass::cpu, {}, [](JobContext&) {
    throw bad_input("value out of range", ErrorLocation{.file = "site.geojson", .line = 12});
  });
  const JobId b = graph.add("b", ResourceClass::io, {a}, [&](JobContext&) { ++ran_after_failure; });
  graph.add("c", ResourceClass::cpu, {b}, [&](JobContext&) { ++ran_after_failure; });
  const JobId d = graph.add("d", ResourceClass::cpu, {}, [&](JobContext&) { ++ran_unrelated; });
  graph.add("e", ResourceClass::cpu, {d, b}, [&](JobContext&) { ++ran_after_failure; });
  graph.add("f", ResourceClass::cpu, {d}, [&](JobContext&) { ++ran_unrelated; });

  const RunReport report = engine.run(graph);
  EXPECT_FALSE(report.ok());
  EXPECT_FALSE(report.cancelled);
  EXPECT_EQ(outcome_of(report, "parse"), JobOutcome::failed);
  EXPECT_EQ(outcome_of(report, "b"), JobOutcome::skipped);
  EXPECT_EQ(outcome_of(report, "c"), JobOutcome::skipped);
  EXPECT_EQ(outcome_of(report, "e"), JobOutcome::skipped);
  EXPECT_EQ(outcome_of(report, "d"), JobOutcome::succeeded);
  EXPECT_EQ(outcome_of(report, "f"), JobOutcome::succeeded);
  EXPECT_EQ(ran_after_failure.load(), 0);
  EXPECT_EQ(ran_unrelated.load(), 2);
  EXPECT_EQ(report.first_failed_job, "parse");
  EXPECT_EQ(report.jobs[a].error, "site.geojson:12: value out of range");
  EXPECT_EQ(report.jobs[b].metrics.thread, -1);

  try {
    report.rethrow_if_failed();
    FAIL() << "rethrow_if_failed() returned";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_EQ(e.where().job, "parse");
    EXPECT_EQ(e.where().file, "site.geojson");
    EXPECT_EQ(e.where().line, 12);
    EXPECT_EQ(e.detail(), "value out of range");
    EXPECT_STREQ(e.what(), "job 'parse', site.geojson:12: value out of range");
  }
}

TEST_P(EngineFailure, OtherExceptionsBecomeRuntimeErrorsNamingTheJob) {
  Engine engine({.threads = GetParam()});
  JobGraph graph;
  graph.add("write", ResourceClass::io, {}, [](JobContext&) { throw std::runtime_error("disk full"); });
  RunReport report = engine.run(graph);
  EXPECT_EQ(report.jobs[0].error, "disk full");
  try {
    report.rethrow_if_failed();
    FAIL() << "rethrow_if_failed() returned";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Runtime);
    EXPECT_EQ(e.where().job, "write");
    EXPECT_EQ(e.detail(), "disk full");
  }

  JobGraph odd;
  odd.add("odd", ResourceClass::cpu, {}, [](JobContext&) { throw 7; });
  report = engine.run(odd);
  EXPECT_EQ(report.jobs[0].outcome, JobOutcome::failed);
  EXPECT_EQ(report.jobs[0].error, "unknown exception");
  EXPECT_THROW(report.rethrow_if_failed(), Error);
}

TEST_P(EngineFailure, FirstErrorIsTheFirstFailureInTime) {
  Engine engine({.threads = GetParam()});
  std::atomic<bool> early_thrown{false};
  JobGraph graph;
  // "late" is an io job so that it runs beside "early" even at one cpu thread.
  graph.add("late", ResourceClass::io, {}, [&](JobContext&) {
    wait_until([&] { return early_thrown.load(); });
    std::this_thread::sleep_for(milliseconds(100));
    throw runtime_failure("late failure");
  });
  graph.add("early", ResourceClass::cpu, {}, [&](JobContext&) {
    early_thrown = true;
    throw runtime_failure("early failure");
  });
  const RunReport report = engine.run(graph);
  EXPECT_EQ(report.count(JobOutcome::failed), 2u);
  EXPECT_EQ(report.first_failed_job, "early");
}

TEST_P(EngineFailure, CancelledGraphStopsPromptly) {
  Engine engine({.threads = GetParam()});
  RunOptions options;
  options.progress_interval = milliseconds(5);
  options.on_progress = [&options](const ProgressSnapshot& s) {
    if (s.jobs_running > 0 && s.elapsed_s > 0.05) options.cancel.cancel();
  };
  std::atomic<int> started{0}, dependents_ran{0};
  JobGraph graph;
  std::vector<JobId> long_jobs;
  for (int i = 0; i < 6; ++i) {
    // Each would take 20 s if it did not poll the token.
    long_jobs.push_back(graph.add(numbered("long", i),
                                  i % 2 ? ResourceClass::io : ResourceClass::cpu, {},
                                  [&](JobContext& ctx) {
                                    ++started;
                                    const auto end = std::chrono::steady_clock::now() +
                                                     std::chrono::seconds(20);
                                    while (std::chrono::steady_clock::now() < end) {
                                      ctx.throw_if_cancelled();
                                      std::this_thread::sleep_for(milliseconds(1));
                                    }
                                  }));
  }
  graph.add("merge", ResourceClass::cpu, long_jobs, [&](JobContext&) { ++dependents_ran; });
  graph.add("after", ResourceClass::device, {long_jobs[0]}, [&](JobContext&) { ++dependents_ran; });

  const RunReport report = engine.run(graph, options);
  EXPECT_LT(report.wall_time_s, 10.0);
  EXPECT_TRUE(report.cancelled);
  EXPECT_FALSE(report.ok());
  EXPECT_FALSE(report.first_error);
  EXPECT_GE(started.load(), 1);
  EXPECT_EQ(dependents_ran.load(), 0);
  EXPECT_EQ(report.count(JobOutcome::cancelled), graph.size());
  try {
    report.rethrow_if_failed();
    FAIL() << "rethrow_if_failed() returned";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Cancelled);
    EXPECT_STREQ(e.what(), "cancelled");
  }
}

TEST_P(EngineFailure, CancelledBeforeTheRunNothingStarts) {
  Engine engine({.threads = GetParam()});
  RunOptions options;
  options.cancel.cancel();
  std::atomic<int> ran{0};
  JobGraph graph;
  const JobId a = graph.add("a", ResourceClass::cpu, {}, [&](JobContext&) { ++ran; });
  graph.add("b", ResourceClass::device, {a}, [&](JobContext&) { ++ran; });
  graph.add("c", ResourceClass::io, {}, [&](JobContext&) { ++ran; });
  const RunReport report = engine.run(graph, options);
  EXPECT_EQ(ran.load(), 0);
  EXPECT_EQ(report.count(JobOutcome::cancelled), 3u);
  EXPECT_TRUE(report.cancelled);
}

// on_progress throwing cancels the jobs; run() rethrows only after they have ended.
TEST_P(EngineFailure, ProgressCallbackThatThrowsCancelsAndRethrowsAfterJobsEnd) {
  Engine engine({.threads = GetParam()});
  std::atomic<int> running{0};
  RunOptions options;
  options.progress_interval = milliseconds(5);
  options.on_progress = [&](const ProgressSnapshot& s) {
    if (s.jobs_running > 0) throw std::runtime_error("terminal closed");
  };
  JobGraph graph;
  for (int i = 0; i < 3; ++i) {
    graph.add(numbered("poll", i), ResourceClass::cpu, {}, [&](JobContext& ctx) {
      ++running;
      EXPECT_TRUE(wait_until([&] { return ctx.cancelled(); }));
      std::this_thread::sleep_for(milliseconds(20));
      --running;
    });
  }
  EXPECT_THROW(engine.run(graph, options), std::runtime_error);
  EXPECT_EQ(running.load(), 0);
}

INSTANTIATE_TEST_SUITE_P(Threads, EngineFailure, kThreadCounts, threads_name);

}  // namespace
}  // namespace vantage::test
