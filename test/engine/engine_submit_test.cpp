// Dynamic submission: running jobs add jobs to the graph being run.
#include <tbb/parallel_for.h>

#include <atomic>
#include <functional>
#include <map>
#include <mutex>

#include "engine_test_util.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::test {
namespace {

class EngineSubmit : public ::testing::TestWithParam<int> {};

TEST_P(EngineSubmit, SubmittedChainRunsAfterItsDepsIncludingFinishedAndRunningJobs) {
  Engine engine({.threads = GetParam()});
  std::atomic<int> sequence{0};
  std::mutex mu;
  std::map<std::string, std::pair<int, int>> span;  // name -> (start, end) sequence numbers
  auto record = [&](const std::string& name, auto body) {
    const int start = sequence++;
    body();
    const int end = sequence++;
    std::lock_guard lock(mu);
    span[name] = {start, end};
  };
  std::vector<JobId> submitted;
  JobGraph graph;
  const JobId early = graph.add("early", ResourceClass::cpu, {},
                                [&](JobContext&) { record("early", [] {}); });
  const JobId root = graph.add("root", ResourceClass::cpu, {early}, [&](JobContext& ctx) {
    record("root", [&] {
      // c1 depends on a finished job, c2 on the running submitter itself.
      const JobId c1 = ctx.submit({"c1", [&](JobContext&) { record("c1", [] {}); }, {early}});
      const JobId c2 = ctx.submit({"c2", [&](JobContext&) { record("c2", [] {}); }, {c1, ctx.id()},
                                   ResourceClass::io});
      const JobId c3 = ctx.submit({"c3",
                                   [&](JobContext& inner) {
                                     record("c3", [&] {
                                       submitted.push_back(inner.submit(
                                           {"c4", [&](JobContext&) { record("c4", [] {}); },
                                            {inner.id()}}));
                                     });
                                   },
                                   {c2}, ResourceClass::device});
      submitted.insert(submitted.begin(), {c1, c2, c3});
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    });
  });
  const RunReport report = engine.run(graph);
  ASSERT_TRUE(report.ok());
  ASSERT_EQ(report.jobs.size(), 6u);
  EXPECT_EQ(graph.size(), 2u);
  const std::vector<std::string> names{"early", "root", "c1", "c2", "c3", "c4"};
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(report.jobs[i].id, i);
    EXPECT_EQ(report.jobs[i].name, names[i]);
    EXPECT_EQ(report.jobs[i].outcome, JobOutcome::succeeded);
  }
  EXPECT_EQ(submitted, (std::vector<JobId>{2, 3, 4, 5}));
  EXPECT_LT(span["early"].second, span["c1"].first);
  EXPECT_LT(span["root"].second, span["c2"].first);  // waited for the running submitter
  EXPECT_LT(span["c1"].second, span["c2"].first);
  EXPECT_LT(span["c2"].second, span["c3"].first);
  EXPECT_LT(span["c3"].second, span["c4"].first);
  EXPECT_EQ(report.jobs[root].outcome, JobOutcome::succeeded);
}

TEST_P(EngineSubmit, JobSubmittedOnAFailedJobIsSkipped) {
  Engine engine({.threads = GetParam()});
  std::atomic<bool> failer_threw{false}, orphan_ran{false};
  JobGraph graph;
  const JobId failer = graph.add("failer", ResourceClass::cpu, {}, [&](JobContext&) {
    failer_threw = true;
    throw runtime_failure("broken");
  });
  // An io job, so it runs beside the failer at any cpu thread count; by the time it
  // submits, the failer has (almost surely) finished: both paths must skip.
  graph.add("watcher", ResourceClass::io, {}, [&](JobContext& ctx) {
    wait_until([&] { return failer_threw.load(); });
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const JobId orphan = ctx.submit({"orphan", [&](JobContext&) { orphan_ran = true; }, {failer}});
    ctx.submit({"orphan_child", [&](JobContext&) { orphan_ran = true; }, {orphan}});
    ctx.submit({"sibling", [](JobContext&) {}, {}});
  });
  graph.add("spawner", ResourceClass::cpu, {}, [&](JobContext& ctx) {
    // The dep has not even run yet here.
    const JobId bad = ctx.submit({"bad", [](JobContext&) { throw std::runtime_error("no"); }, {}});
    ctx.submit({"after_bad", [&](JobContext&) { orphan_ran = true; }, {bad}});
  });
  const RunReport report = engine.run(graph);
  ASSERT_EQ(report.jobs.size(), 8u);
  EXPECT_FALSE(orphan_ran.load());
  std::map<std::string, JobOutcome> outcome;
  for (const JobReport& job : report.jobs) outcome[job.name] = job.outcome;
  EXPECT_EQ(outcome["failer"], JobOutcome::failed);
  EXPECT_EQ(outcome["watcher"], JobOutcome::succeeded);
  EXPECT_EQ(outcome["orphan"], JobOutcome::skipped);
  EXPECT_EQ(outcome["orphan_child"], JobOutcome::skipped);
  EXPECT_EQ(outcome["sibling"], JobOutcome::succeeded);
  EXPECT_EQ(outcome["bad"], JobOutcome::failed);
  EXPECT_EQ(outcome["after_bad"], JobOutcome::skipped);
}

TEST_P(EngineSubmit, ManyThreadsSubmitAtOnceFromAParallelLoop) {
  Engine engine({.threads = GetParam()});
  constexpr int kJobs = 300;
  std::atomic<int> ran{0};
  std::vector<JobId> ids(kJobs);
  JobGraph graph;
  graph.add("fan_out", ResourceClass::cpu, {}, [&](JobContext& ctx) {
    tbb::parallel_for(0, kJobs, [&](int i) {
      ids[i] = ctx.submit({numbered("p", i), [&](JobContext&) { ++ran; }, {ctx.id()}});
    });
  });
  const RunReport report = engine.run(graph);
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(ran.load(), kJobs);
  ASSERT_EQ(report.jobs.size(), std::size_t{kJobs} + 1);
  for (int i = 0; i < kJobs; ++i) EXPECT_EQ(report.jobs[ids[i]].name, numbered("p", i));
}

TEST_P(EngineSubmit, RecursiveSubmissionIsWaitedFor) {
  Engine engine({.threads = GetParam()});
  constexpr int kDepth = 500;
  std::atomic<int> deepest{0};
  std::function<void(JobContext&, int)> step = [&](JobContext& ctx, int level) {
    deepest = level;
    if (level < kDepth) {
      ctx.submit({numbered("level", level + 1),
                  [&step, level](JobContext& next) { step(next, level + 1); }, {ctx.id()}});
    }
  };
  JobGraph graph;
  graph.add("level0", ResourceClass::cpu, {}, [&](JobContext& ctx) { step(ctx, 0); });
  const RunReport report = engine.run(graph);
  EXPECT_TRUE(report.ok());
  EXPECT_EQ(deepest.load(), kDepth);
  EXPECT_EQ(report.count(JobOutcome::succeeded), std::size_t{kDepth} + 1);
}

TEST_P(EngineSubmit, SubmitWithUnknownDependencyFailsTheSubmitter) {
  Engine engine({.threads = GetParam()});
  JobGraph graph;
  graph.add("submitter", ResourceClass::cpu, {},
            [](JobContext& ctx) { ctx.submit({"ghost_child", [](JobContext&) {}, {42}}); });
  const RunReport report = engine.run(graph);
  ASSERT_EQ(report.jobs.size(), 1u);
  EXPECT_EQ(report.jobs[0].outcome, JobOutcome::failed);
  EXPECT_EQ(report.jobs[0].error,
            "job 'ghost_child': depends on job 42, which is not in the graph (graph size 1)");
}

INSTANTIATE_TEST_SUITE_P(Threads, EngineSubmit, kThreadCounts, threads_name);

}  // namespace
}  // namespace vantage::test
