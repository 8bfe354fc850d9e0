// smallest_cover: the fewest views that image what a greedy cover images, against an
// exhaustive search on small random instances, on a case where greedy is known to lose,
// and on the quad's stage 1.
#include <gtest/gtest.h>

#include <random>

#include "cover_fixtures.hpp"

#include "vantage/storage/site_map_io.hpp"
#include "vantage/planning/set_cover.hpp"
#include "vantage/planning/view_planner.hpp"

namespace vantage::planning {
namespace {

using test::cand;

std::vector<std::size_t> chosen(const std::vector<CoverStep>& steps) {
  std::vector<std::size_t> c;
  for (const CoverStep& s : steps) c.push_back(s.candidate);
  std::sort(c.begin(), c.end());
  return c;
}

/// Whether `steps` image all that `reference` images (to a micrometre).
bool covers(const std::vector<CoverStep>& steps, const std::vector<CoverStep>& reference, std::size_t edges) {
  const auto got = covered_sets(steps, edges);
  const auto want = covered_sets(reference, edges);
  for (std::size_t e = 0; e < edges; ++e) {
    std::vector<EdgePiece> missing;
    for (const auto& iv : want[e].intervals()) got[e].gaps(static_cast<std::uint32_t>(e), iv.lo, iv.hi, missing);
    for (const EdgePiece& p : missing)
      if (p.length() > 1e-6) return false;
  }
  return true;
}

/// The fewest candidates that image all the greedy cover images, by trying every subset.
std::size_t brute_force_minimum(const std::vector<Candidate>& cands, const std::vector<CoverStep>& greedy,
                                std::size_t edges) {
  std::size_t best = greedy.size();
  for (std::uint32_t mask = 1; mask < (1u << cands.size()); ++mask) {
    const auto n = static_cast<std::size_t>(__builtin_popcount(mask));
    if (n >= best) continue;
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < cands.size(); ++i)
      if (mask & (1u << i)) order.push_back(i);
    if (covers(replay_cover(cands, order, edges), greedy, edges)) best = n;
  }
  return best;
}

TEST(SmallestCover, TwoHalvesInsteadOfTheGreedyMiddleAndBothEnds) {
  // Greedy takes the middle 8 m first, then needs both ends: 3 views; the halves are 2.
  const std::vector<Candidate> cands{cand({{0, 0, 6}}), cand({{0, 6, 12}}), cand({{0, 2, 10}})};
  const auto greedy = greedy_cover(cands, 1, {});
  ASSERT_EQ(greedy.size(), 3u);
  SmallestCoverStats stats;
  const auto small = smallest_cover(cands, greedy, 1, {}, &stats);
  EXPECT_EQ(chosen(small), (std::vector<std::size_t>{0, 1}));
  EXPECT_TRUE(covers(small, greedy, 1));
  EXPECT_EQ(stats.views_before, 3u);
  EXPECT_EQ(stats.views_after, 2u);
  EXPECT_TRUE(stats.optimal);  // [0, 2] and [10, 12] share no candidate: no cover has fewer than 2
  EXPECT_GE(small[0].new_length, small[1].new_length);  // greedy order
}

TEST(SmallestCover, FindsTheMinimumOfSmallRandomInstances) {
  std::mt19937_64 rng(5);
  int fewer_than_greedy = 0;
  for (int instance = 0; instance < 150; ++instance) {
    const std::vector<Candidate> cands = test::random_candidates(rng, 14, 3, 4, 10);
    CoverOptions opt;
    opt.min_gain = 0;
    const auto greedy = greedy_cover(cands, 4, opt);
    SmallestCoverOptions so;
    so.seed = static_cast<std::uint64_t>(instance);
    SmallestCoverStats stats;
    const auto small = smallest_cover(cands, greedy, 4, so, &stats);
    ASSERT_TRUE(covers(small, greedy, 4)) << "instance " << instance;
    ASSERT_EQ(small.size(), brute_force_minimum(cands, greedy, 4)) << "instance " << instance;
    EXPECT_LE(stats.lower_bound, static_cast<double>(small.size())) << "instance " << instance;
    fewer_than_greedy += small.size() < greedy.size();
  }
  EXPECT_GT(fewer_than_greedy, 10);  // the instances do exercise the search
}

SiteMap quad() { return read_site_map(std::string(VANTAGE_SOURCE_DIR) + "/examples/quad/site.geojson"); }

TEST(SmallestCover, SameInputSameCover) {
  const PlanningScene scene(quad(), 0.6, 40);
  InitialViewConfig cfg;
  cfg.scanner.max_range = 40;
  cfg.robot_radius = 0.6;
  const auto a = plan_initial_views(scene, cfg);
  const auto b = plan_initial_views(scene, cfg);
  ASSERT_EQ(a.views.size(), b.views.size());
  for (std::size_t i = 0; i < a.views.size(); ++i) EXPECT_EQ(a.views[i].position, b.views[i].position);
}

TEST(SmallestCover, StageOneOnTheQuadNeedsFewerViewsForTheSameBoundary) {
  const PlanningScene scene(quad(), 0.6, 40);
  InitialViewConfig cfg;
  cfg.scanner.max_range = 40;
  cfg.robot_radius = 0.6;
  for (std::uint64_t seed : {1, 2, 3}) {
    cfg.seed = seed;
    cfg.smallest_cover = false;
    const auto greedy = plan_initial_views(scene, cfg);
    cfg.smallest_cover = true;
    const auto small = plan_initial_views(scene, cfg);
    EXPECT_LT(small.views.size(), greedy.views.size()) << "seed " << seed;
    EXPECT_GE(small.covered_length, greedy.covered_length - 1e-4) << "seed " << seed;
    EXPECT_EQ(small.smallest.views_before, greedy.views.size());
    EXPECT_EQ(small.smallest.views_after, small.views.size());
  }
}

}  // namespace
}  // namespace vantage::planning
