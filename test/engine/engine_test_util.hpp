#pragma once
// Helpers shared by the engine tests: seeded random DAGs, bounded waits, the thread
// counts every parameterised suite runs at.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "vantage/engine/engine.hpp"

namespace vantage::test {

/// Thread counts of the parameterised suites (Taskflow tests at 1, 2, 3, ... workers).
inline const auto kThreadCounts = ::testing::Values(1, 2, 4);

inline std::string threads_name(const ::testing::TestParamInfo<int>& info) {
  return std::to_string(info.param) + "threads";
}

/// deps[i] holds up to max_deps distinct ids among the `window` jobs before i.
inline std::vector<std::vector<JobId>> random_dag(std::size_t jobs, std::size_t max_deps,
                                                  std::size_t window, std::mt19937& rng) {
  std::vector<std::vector<JobId>> deps(jobs);
  for (std::size_t i = 1; i < jobs; ++i) {
    const std::size_t lo = i > window ? i - window : 0;
    std::uniform_int_distribution<std::size_t> pick(lo, i - 1);
    std::uniform_int_distribution<std::size_t> count(0, max_deps);
    std::set<JobId> chosen;
    for (std::size_t k = count(rng); k > 0; --k) chosen.insert(pick(rng));
    deps[i].assign(chosen.begin(), chosen.end());
  }
  return deps;
}

/// Polls `pred` until it holds or `timeout` passes; returns its last value. Timeouts are
/// generous: they only keep a broken engine from hanging the suite.
template <class Pred>
bool wait_until(Pred pred, std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return pred();
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return true;
}

/// prefix + i; built in place because `"lit" + std::to_string(i)` trips g++ 12's bogus
/// -Wrestrict warning (GCC PR 105329).
inline std::string numbered(std::string prefix, std::size_t i) {
  prefix += std::to_string(i);
  return prefix;
}

/// A deterministic 64-bit mix (splitmix64's finaliser).
inline std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

}  // namespace vantage::test
