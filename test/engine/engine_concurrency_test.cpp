// Parallelism and resource classes: independent jobs overlap, io jobs run while every
// cpu lane is busy, one device job at a time, parallel loops stay in the job's arena.
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>

#include "engine_test_util.hpp"

namespace vantage::test {
namespace {

class EngineOverlap : public ::testing::TestWithParam<int> {};

// Each job waits for all the others to have started: only possible if `threads` cpu
// jobs really run at once (at 4 threads on a 2-core machine too).
TEST_P(EngineOverlap, IndependentJobsRunAtTheSameTime) {
  const int threads = GetParam();
  Engine engine({.threads = threads});
  std::atomic<int> arrived{0}, saw_all{0};
  JobGraph graph;
  for (int i = 0; i < threads; ++i) {
    graph.add(numbered("wait", i), ResourceClass::cpu, {}, [&](JobContext&) {
      ++arrived;
      if (wait_until([&] { return arrived.load() == threads; })) ++saw_all;
    });
  }
  ASSERT_TRUE(engine.run(graph).ok());
  EXPECT_EQ(saw_all.load(), threads);
}

INSTANTIATE_TEST_SUITE_P(Threads, EngineOverlap, ::testing::Values(2, 4), threads_name);

class EngineResources : public ::testing::TestWithParam<int> {};

TEST_P(EngineResources, IoJobRunsWhileEveryCpuThreadIsBusy) {
  const int threads = GetParam();
  Engine engine({.threads = threads, .io_threads = 1});
  std::atomic<int> cpu_started{0}, cpu_saw_io{0};
  std::atomic<bool> io_done{false};
  JobGraph graph;
  for (int i = 0; i < threads; ++i) {
    graph.add(numbered("busy", i), ResourceClass::cpu, {}, [&](JobContext&) {
      ++cpu_started;
      if (wait_until([&] { return io_done.load(); })) ++cpu_saw_io;
    });
  }
  graph.add("io", ResourceClass::io, {}, [&](JobContext&) {
    EXPECT_TRUE(wait_until([&] { return cpu_started.load() == threads; }));
    io_done = true;
  });
  ASSERT_TRUE(engine.run(graph).ok());
  EXPECT_EQ(cpu_saw_io.load(), threads);
}

TEST_P(EngineResources, AtMostOneDeviceJobRunsAtATime) {
  Engine engine({.threads = GetParam(), .io_threads = 4});
  std::atomic<int> active{0}, most{0}, ran{0};
  std::atomic<bool> io_overlapped{false};
  JobGraph graph;
  JobId previous = 0;
  for (int i = 0; i < 40; ++i) {
    std::vector<JobId> deps;
    if (i % 5 == 4) deps.push_back(previous);  // some device jobs also wait on others
    previous = graph.add(numbered("dev", i), ResourceClass::device, deps, [&](JobContext&) {
      const int now = ++active;
      int seen = most.load();
      while (now > seen && !most.compare_exchange_weak(seen, now)) {
      }
      std::this_thread::sleep_for(std::chrono::microseconds(300));
      --active;
      ++ran;
    });
  }
  // The device queue must not hold io jobs back: this one sees a device job running.
  graph.add("io", ResourceClass::io, {}, [&](JobContext&) {
    io_overlapped = wait_until([&] { return active.load() > 0; });
  });
  const RunReport report = engine.run(graph);
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(ran.load(), 40);
  EXPECT_EQ(most.load(), 1);
  EXPECT_TRUE(io_overlapped.load());
}

TEST_P(EngineResources, ParallelLoopsRunInTheJobsArena) {
  const int threads = GetParam();
  Engine engine({.threads = threads, .io_threads = 3});
  std::atomic<int> cpu_concurrency{0}, io_concurrency{0};
  std::atomic<long> sum{0};
  JobGraph graph;
  graph.add("cpu", ResourceClass::cpu, {}, [&](JobContext&) {
    cpu_concurrency = tbb::this_task_arena::max_concurrency();
    tbb::parallel_for(0, 1000, [&](int i) { sum += i; });
  });
  graph.add("io", ResourceClass::io, {},
            [&](JobContext&) { io_concurrency = tbb::this_task_arena::max_concurrency(); });
  ASSERT_TRUE(engine.run(graph).ok());
  EXPECT_EQ(cpu_concurrency.load(), threads);
  EXPECT_EQ(io_concurrency.load(), 3);
  EXPECT_EQ(sum.load(), 999L * 1000 / 2);

  int execute_concurrency = 0;
  engine.execute([&] { execute_concurrency = tbb::this_task_arena::max_concurrency(); });
  EXPECT_EQ(execute_concurrency, threads);
}

// A job waiting inside its own parallel loop must neither start another job on the
// same thread nor run another job's loop chunks there (that work would be charged to
// its CPU time and delay it behind unrelated work).
TEST_P(EngineResources, JobsNeverNestOrRunEachOthersLoopsOnOneThread) {
  Engine engine({.threads = GetParam()});
  static thread_local int current_job = -1;
  std::atomic<int> nested{0}, foreign_chunks{0};
  JobGraph graph;
  for (int i = 0; i < 24; ++i) {
    graph.add(numbered("loop", i), ResourceClass::cpu, {}, [&, i](JobContext&) {
      if (current_job != -1) ++nested;
      current_job = i;
      tbb::parallel_for(0, 32, [&, i](int) {
        if (current_job != -1 && current_job != i) ++foreign_chunks;
        std::this_thread::sleep_for(std::chrono::microseconds(100));
      });
      current_job = -1;
    });
  }
  ASSERT_TRUE(engine.run(graph).ok());
  EXPECT_EQ(nested.load(), 0);
  EXPECT_EQ(foreign_chunks.load(), 0);
}

INSTANTIATE_TEST_SUITE_P(Threads, EngineResources, kThreadCounts, threads_name);

}  // namespace
}  // namespace vantage::test
