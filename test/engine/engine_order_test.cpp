// Dependency order, the 10,000-job stress run, and identical results at 1, 2, 4 threads.
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <atomic>

#include "engine_test_util.hpp"

namespace vantage::test {
namespace {

class EngineOrder : public ::testing::TestWithParam<int> {};

TEST_P(EngineOrder, RandomDagsRunEveryDependencyBeforeItsDependent) {
  Engine engine({.threads = GetParam()});
  std::mt19937 rng(20240601);
  constexpr std::size_t kJobs = 50;
  for (int dag = 0; dag < 200; ++dag) {
    const auto deps = random_dag(kJobs, 4, kJobs, rng);
    std::atomic<int> sequence{0};
    std::vector<int> started(kJobs, -1), ended(kJobs, -1);
    JobGraph graph;
    for (std::size_t i = 0; i < kJobs; ++i) {
      // Mix the classes so order also holds across the cpu and io arenas.
      const auto resource = static_cast<ResourceClass>(rng() % 3);
      graph.add(numbered("job", i), resource, deps[i], [&, i](JobContext&) {
        started[i] = sequence++;
        ended[i] = sequence++;
      });
    }
    const RunReport report = engine.run(graph);
    ASSERT_TRUE(report.ok()) << "dag " << dag;
    ASSERT_EQ(report.count(JobOutcome::succeeded), kJobs);
    for (std::size_t i = 0; i < kJobs; ++i) {
      ASSERT_GE(started[i], 0) << "job " << i << " never ran in dag " << dag;
      for (JobId d : deps[i]) {
        ASSERT_LT(ended[d], started[i]) << "dag " << dag << ": job " << i
                                        << " started before its dependency " << d << " ended";
      }
    }
  }
}

TEST_P(EngineOrder, StressRunOfTenThousandSmallJobsAllSucceed) {
  Engine engine({.threads = GetParam()});
  std::mt19937 rng(7);
  constexpr std::size_t kJobs = 10'000;
  const auto deps = random_dag(kJobs, 3, 200, rng);
  std::vector<std::atomic<bool>> done(kJobs);
  std::atomic<std::size_t> ran{0}, order_violations{0};
  JobGraph graph;
  for (std::size_t i = 0; i < kJobs; ++i) {
    graph.add(numbered("s", i), ResourceClass::cpu, deps[i], [&, i](JobContext&) {
      for (JobId d : deps[i]) {
        if (!done[d].load()) ++order_violations;
      }
      done[i].store(true);
      ++ran;
    });
  }
  const RunReport report = engine.run(graph);
  EXPECT_TRUE(report.ok());
  EXPECT_EQ(report.count(JobOutcome::succeeded), kJobs);
  EXPECT_EQ(ran.load(), kJobs);
  EXPECT_EQ(order_violations.load(), 0u);
  ASSERT_EQ(report.jobs.size(), kJobs);
  for (std::size_t i = 0; i < kJobs; ++i) EXPECT_EQ(report.jobs[i].id, i);
}

TEST_P(EngineOrder, LongChainRunsInOrder) {
  Engine engine({.threads = GetParam()});
  constexpr std::size_t kJobs = 2'000;
  std::vector<std::size_t> order;
  JobGraph graph;
  for (std::size_t i = 0; i < kJobs; ++i) {
    std::vector<JobId> deps;
    if (i > 0) deps.push_back(i - 1);
    graph.add(numbered("c", i), ResourceClass::cpu, deps,
              [&order, i](JobContext&) { order.push_back(i); });
  }
  ASSERT_TRUE(engine.run(graph).ok());
  ASSERT_EQ(order.size(), kJobs);
  for (std::size_t i = 0; i < kJobs; ++i) ASSERT_EQ(order[i], i);
}

INSTANTIATE_TEST_SUITE_P(Threads, EngineOrder, kThreadCounts, threads_name);

// Every job combines its dependencies' values and runs a parallel reduction of its
// own: the result must not depend on the thread count or on scheduling.
std::vector<std::uint64_t> dag_values(int threads) {
  std::mt19937 rng(99);
  constexpr std::size_t kJobs = 400;
  const auto deps = random_dag(kJobs, 3, 40, rng);
  std::vector<std::uint64_t> value(kJobs, 0);
  auto compute = [&](std::size_t i) {
    std::uint64_t v = mix(i);
    for (JobId d : deps[i]) v = mix(v ^ value[d]);
    const std::uint64_t sum = tbb::parallel_reduce(
        tbb::blocked_range<std::uint64_t>(0, 2'000), std::uint64_t{0},
        [v](const tbb::blocked_range<std::uint64_t>& r, std::uint64_t acc) {
          for (std::uint64_t k = r.begin(); k != r.end(); ++k) acc += mix(v + k);
          return acc;
        },
        std::plus<>());
    value[i] = v + sum;
  };
  if (threads == 0) {  // the serial reference, no engine
    for (std::size_t i = 0; i < kJobs; ++i) compute(i);
    return value;
  }
  Engine engine({.threads = threads});
  JobGraph graph;
  for (std::size_t i = 0; i < kJobs; ++i) {
    graph.add(numbered("v", i), ResourceClass::cpu, deps[i],
              [&compute, i](JobContext&) { compute(i); });
  }
  EXPECT_TRUE(engine.run(graph).ok());
  return value;
}

TEST(EngineDeterminism, IdenticalResultsAtOneTwoAndFourThreads) {
  const auto serial = dag_values(0);
  EXPECT_EQ(dag_values(1), serial);
  EXPECT_EQ(dag_values(2), serial);
  EXPECT_EQ(dag_values(4), serial);
}

}  // namespace
}  // namespace vantage::test
