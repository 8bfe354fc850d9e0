// Greedy set cover over boundary length, lazy evaluation, overlap rule and pruning.
#include "vantage/planning/set_cover.hpp"

#include <gtest/gtest.h>

#include <random>

#include "cover_fixtures.hpp"

namespace vantage::planning {
namespace {

using test::cand;

TEST(IntervalSet, MergesAndMeasures) {
  IntervalSet s;
  s.add(0, 1);
  s.add(2, 3);
  s.add(0.5, 2.5);
  ASSERT_EQ(s.intervals().size(), 1u);
  EXPECT_DOUBLE_EQ(s.length(), 3.0);
  s.add(5, 6);
  EXPECT_DOUBLE_EQ(s.covered(2.5, 5.5), 1.0);
  EXPECT_DOUBLE_EQ(s.uncovered(2.5, 5.5), 2.0);
  std::vector<EdgePiece> gaps;
  s.gaps(7, -1, 7, gaps);
  ASSERT_EQ(gaps.size(), 3u);
  EXPECT_EQ(gaps[1].edge, 7u);
  EXPECT_DOUBLE_EQ(gaps[1].lo, 3.0);
  EXPECT_DOUBLE_EQ(gaps[1].hi, 5.0);
}

TEST(GreedyCover, PicksTheLargestGainFirstThenWhatIsLeft) {
  const std::vector<Candidate> cands = {
      cand({{0, 0, 5}}),   // 5 m
      cand({{0, 3, 10}}),  // 7 m: the largest
      cand({{1, 0, 2}}),   // 2 m
      cand({{0, 4, 6}}),   // inside the others
  };
  const auto steps = greedy_cover(cands, 2, CoverOptions{});
  ASSERT_EQ(steps.size(), 3u);
  EXPECT_EQ(steps[0].candidate, 1u);
  EXPECT_DOUBLE_EQ(steps[0].new_length, 7.0);
  EXPECT_EQ(steps[1].candidate, 0u);
  EXPECT_DOUBLE_EQ(steps[1].new_length, 3.0);  // [0, 3]
  EXPECT_DOUBLE_EQ(steps[1].overlap_length, 2.0);
  EXPECT_EQ(steps[2].candidate, 2u);
}

TEST(GreedyCover, StopsBelowMinGain) {
  const std::vector<Candidate> cands = {cand({{0, 0, 5}}), cand({{1, 0, 0.05}})};
  CoverOptions opt;
  opt.min_gain = 0.1;
  EXPECT_EQ(greedy_cover(cands, 2, opt).size(), 1u);
  opt.min_gain = 0.01;
  EXPECT_EQ(greedy_cover(cands, 2, opt).size(), 2u);
}

// The lazy priority queue must choose exactly what re-evaluating everything chooses.
TEST(GreedyCover, LazyEvaluationMatchesNaiveGreedy) {
  std::mt19937_64 rng(11);
  const std::vector<Candidate> cands = test::random_candidates(rng, 200, 6, 10, 20);
  CoverOptions opt;
  opt.min_gain = 0;
  const auto lazy = greedy_cover(cands, 10, opt);
  std::vector<IntervalSet> covered(10);
  std::vector<char> used(cands.size(), 0);
  for (const CoverStep& step : lazy) {
    double best = -1;
    std::size_t arg = 0;
    for (std::size_t i = 0; i < cands.size(); ++i) {
      if (used[i]) continue;
      double gain = 0;
      for (const EdgePiece& p : cands[i].pieces) gain += covered[p.edge].uncovered(p.lo, p.hi);
      if (gain > best) {
        best = gain;
        arg = i;
      }
    }
    ASSERT_EQ(step.candidate, arg);
    EXPECT_NEAR(step.new_length, best, 1e-9);
    used[arg] = 1;
    for (const EdgePiece& p : cands[arg].pieces) covered[p.edge].add(p.lo, p.hi);
  }
  double left = 0;  // nothing more to gain when the greedy stops
  for (std::size_t i = 0; i < cands.size(); ++i)
    for (const EdgePiece& p : cands[i].pieces) left += covered[p.edge].uncovered(p.lo, p.hi);
  EXPECT_LT(left, 1e-6);
}

TEST(GreedyCover, OverlapRuleMakesEveryLaterViewSeeCoveredBoundary) {
  const std::vector<Candidate> cands = {
      cand({{0, 0, 5}}),             // A: no overlap with B
      cand({{1, 0, 6}}),             // B: the largest
      cand({{1, 4, 6}, {0, 0, 3}}),  // D: 2 m overlap with B
  };
  CoverOptions plain;
  const auto free_steps = greedy_cover(cands, 2, plain);
  ASSERT_EQ(free_steps.size(), 2u);  // B then A, D adds nothing new
  EXPECT_EQ(free_steps[1].candidate, 0u);
  EXPECT_DOUBLE_EQ(free_steps[1].overlap_length, 0.0);

  CoverOptions opt;
  opt.overlap = 1.0;
  const auto steps = greedy_cover(cands, 2, opt);
  ASSERT_EQ(steps.size(), 3u);
  EXPECT_EQ(steps[0].candidate, 1u);
  EXPECT_EQ(steps[1].candidate, 2u);  // A is not registrable yet
  EXPECT_EQ(steps[2].candidate, 0u);  // now A overlaps D's [0, 3]
  for (std::size_t i = 1; i < steps.size(); ++i) EXPECT_GE(steps[i].overlap_length, 1.0);
  // Pruning must not drop D: A alone would not overlap.
  EXPECT_EQ(prune_redundant(cands, steps, 2, opt).size(), 3u);
}

TEST(PruneRedundant, DropsAViewTheOthersCover) {
  const std::vector<Candidate> cands = {
      cand({{0, 0, 6}}),   // chosen first
      cand({{0, 5, 10}}),  // second
      cand({{0, 0, 2}, {0, 9, 10}, {1, 0, 5}}),
  };
  // Greedy takes 2, 0, 1 and each adds something only it sees: none is dropped.
  const auto steps = greedy_cover(cands, 2, CoverOptions{});
  EXPECT_EQ(prune_redundant(cands, steps, 2, CoverOptions{}).size(), steps.size());
  // A view entirely inside the union of two others is dropped.
  const std::vector<Candidate> more = {cand({{0, 0, 4}}), cand({{0, 6, 10}}), cand({{0, 3, 7}}),
                                       cand({{0, 3.5, 6.5}})};
  const std::vector<CoverStep> order = replay_cover(more, {3, 0, 1, 2}, 1);
  const auto pruned = prune_redundant(more, order, 1, CoverOptions{});
  ASSERT_EQ(pruned.size(), 3u);
  for (const CoverStep& s : pruned) EXPECT_NE(s.candidate, 2u);  // inside 0, 1 and 3
  double total = 0;
  for (const CoverStep& s : pruned) total += s.new_length;
  EXPECT_DOUBLE_EQ(total, 10.0);
}

}  // namespace
}  // namespace vantage::planning
