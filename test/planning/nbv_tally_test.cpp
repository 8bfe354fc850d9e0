// The next-best-view tally (seed section 5): fast == brute force on random scenes at 1, 2
// and 4 threads, and each constraint on hand-built cases.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <numbers>
#include <random>

#include "vantage/planning/nbv.hpp"

namespace vantage::planning {
namespace {

using mapping::VoxelState;

DenseVolume filled(Index3 dims, VoxelState s) {
  DenseVolume v;
  v.dims = dims;
  v.states.assign(static_cast<std::size_t>(dims.prod()), s);
  return v;
}

DenseVolume random_volume(std::mt19937_64& rng, Index3 dims, double p_empty, double p_occ) {
  DenseVolume v = filled(dims, VoxelState::unseen);
  v.origin = Index3(-3, 2, 0);
  std::uniform_real_distribution<double> u(0, 1);
  for (auto& s : v.states) {
    const double x = u(rng);
    s = x < p_empty ? VoxelState::empty : (x < p_empty + p_occ ? VoxelState::occupied : VoxelState::unseen);
  }
  return v;
}

std::vector<Index3> layer_cells(const DenseVolume& v, int layer) {
  std::vector<Index3> c;
  for (int y = 0; y < v.dims.y(); ++y)
    for (int x = 0; x < v.dims.x(); ++x) c.push_back(v.origin + Index3(x, y, layer));
  return c;
}

TEST(NbvTally, FastEqualsBruteForceOnRandomScenes) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 6; ++trial) {
    const DenseVolume v = random_volume(rng, {26, 21, 7}, 0.82 + 0.02 * trial, 0.04);
    const auto targets = mapping::frontier(v);
    const auto cands = layer_cells(v, 1);
    NbvConfig cfg;
    cfg.min_range = trial % 2 ? 0.0 : 2.5;
    cfg.max_range = 6.0 + 3 * trial;
    if (trial >= 2) cfg.max_grazing = 1.1;
    cfg.grazing_weight = trial >= 4;
    const Tally brute = tally_brute_force(v, targets, cands, cfg);
    std::int64_t total = 0;
    for (auto c : brute.count) total += c;
    EXPECT_GT(total, 0) << trial;
    for (int threads : {1, 2, 4}) {
      Tally fast;
      tbb::task_arena(threads).execute([&] { fast = tally_fast(v, targets, cands, cfg); });
      EXPECT_EQ(fast.count, brute.count) << "trial " << trial << ", " << threads << " threads";
      EXPECT_EQ(fast.weighted, brute.weighted) << "trial " << trial << ", " << threads << " threads";
    }
  }
}

// Walls: unseen boxes (half of them with seen walls on two sides) in seen-empty space, so that most targets have
// one open face (the tally's rows then skip the side behind it), candidates every second
// or third cell, and long rays that neighbouring candidates share (the occluder cache).
TEST(NbvTally, FastEqualsBruteForceAmongBoxesWithSparseCandidates) {
  std::mt19937_64 rng(29);
  std::uniform_int_distribution<int> pos(0, 40), size(2, 9), height(2, 10);
  for (int trial = 0; trial < 4; ++trial) {
    DenseVolume v = filled({48, 44, 12}, VoxelState::empty);
    v.origin = Index3(5, -7, 0);
    for (int x = 0; x < 48; ++x)
      for (int y = 0; y < 44; ++y) v.set(v.origin + Index3(x, y, 0), VoxelState::occupied);  // the ground
    for (int k = 0; k < 14; ++k) {
      const Index3 lo(pos(rng), pos(rng), 0), hi = lo + Index3(size(rng), size(rng), height(rng));
      for (int z = 0; z <= std::min(hi.z(), 11); ++z)
        for (int y = lo.y(); y <= std::min(hi.y(), 43); ++y)
          for (int x = lo.x(); x <= std::min(hi.x(), 47); ++x) {
            const bool skin = x == lo.x() || x == hi.x();  // seen walls on two sides: frontier on the others
            v.set(v.origin + Index3(x, y, z), skin && trial % 2 ? VoxelState::occupied : VoxelState::unseen);
          }
    }
    const auto targets = mapping::frontier(v);
    const int step = 2 + trial % 2;
    std::vector<Index3> cands;
    for (const Index3& c : layer_cells(v, 1))
      if (c.x() % step == 0 && c.y() % step == 0) cands.push_back(c);
    NbvConfig cfg;
    cfg.max_range = 20.0 + 8 * trial;
    if (trial >= 2) {
      cfg.max_grazing = 1.2;
      cfg.min_elevation = -0.8;
      cfg.max_elevation = 1.0;
    }
    const Tally brute = tally_brute_force(v, targets, cands, cfg);
    std::int64_t total = 0;
    for (auto c : brute.count) total += c;
    EXPECT_GT(total, 1000) << trial;
    for (int threads : {1, 2}) {
      Tally fast;
      tbb::task_arena(threads).execute([&] { fast = tally_fast(v, targets, cands, cfg); });
      EXPECT_EQ(fast.count, brute.count) << "trial " << trial << ", " << threads << " threads";
      EXPECT_EQ(fast.weighted, brute.weighted) << "trial " << trial << ", " << threads << " threads";
    }
  }
}

TEST(NbvTally, OcclusionByOccupiedAndByUnseen) {
  DenseVolume v = filled({10, 3, 3}, VoxelState::empty);
  const Index3 t(0, 1, 1), c(9, 1, 1);
  v.set(t, VoxelState::unseen);
  NbvConfig cfg;
  cfg.min_range = 0;
  EXPECT_EQ(tally_brute_force(v, {t}, {c}, cfg).count[0], 1);
  EXPECT_EQ(tally_fast(v, {t}, {c}, cfg).count[0], 1);
  for (VoxelState s : {VoxelState::occupied, VoxelState::unseen}) {
    v.set({5, 1, 1}, s);
    EXPECT_EQ(tally_brute_force(v, {t}, {c}, cfg).count[0], 0) << to_string(s);
    EXPECT_EQ(tally_fast(v, {t}, {c}, cfg).count[0], 0) << to_string(s);
    v.set({5, 1, 1}, VoxelState::empty);
  }
  v.set(c, VoxelState::occupied);  // endpoints are excluded
  EXPECT_EQ(tally_fast(v, {t}, {c}, cfg).count[0], 1);
}

TEST(NbvTally, RayThroughAVoxelEdgeIsBlockedByEitherSide) {
  DenseVolume v = filled({4, 3, 3}, VoxelState::empty);
  // Seen from c, t's open face is +x (d = (3, 2, 0) lies furthest out of it), so the
  // ray runs from (1, 0, 1) to c and passes the edges at (1.5, 0.5) and (2.5, 1.5).
  const Index3 t(0, 0, 1), c(3, 2, 1);
  v.set(t, VoxelState::unseen);
  NbvConfig cfg;
  cfg.min_range = 0;
  EXPECT_EQ(tally_fast(v, {t}, {c}, cfg).count[0], 1);
  for (const Index3& side : {Index3(2, 0, 1), Index3(1, 1, 1), Index3(3, 1, 1), Index3(2, 1, 1)}) {
    v.set(side, VoxelState::occupied);
    EXPECT_EQ(tally_brute_force(v, {t}, {c}, cfg).count[0], 0) << side.transpose();
    EXPECT_EQ(tally_fast(v, {t}, {c}, cfg).count[0], 0) << side.transpose();
    v.set(side, VoxelState::empty);
  }
  v.set({3, 0, 1}, VoxelState::occupied);  // not touched
  EXPECT_EQ(tally_fast(v, {t}, {c}, cfg).count[0], 1);
}

TEST(NbvTally, AWallSeenSteeplyFromBelowIsNotHiddenByItsOwnNextVoxel) {
  // A wall at x = 10 (unseen from x 10 on), empty air in front of it. A target 30 m up
  // seen from 12 m in front: 68 deg above the horizontal, so a ray from the target's
  // centre would cross the wall's voxel below it first. It leaves through the open
  // face instead, and only a real occluder in the air hides it.
  DenseVolume v = filled({12, 1, 34}, VoxelState::empty);
  for (int z = 0; z < 34; ++z)
    for (int x = 10; x < 12; ++x) v.set({x, 0, z}, VoxelState::unseen);
  const Index3 t(10, 0, 31), c(0, 0, 1);
  NbvConfig cfg;
  cfg.min_range = 0;
  cfg.max_grazing = 75 * M_PI / 180;
  EXPECT_EQ(tally_brute_force(v, {t}, {c}, cfg).count[0], 1);
  EXPECT_EQ(tally_fast(v, {t}, {c}, cfg).count[0], 1);
  v.set({5, 0, 16}, VoxelState::occupied);  // on the line of sight
  EXPECT_EQ(tally_brute_force(v, {t}, {c}, cfg).count[0], 0);
  EXPECT_EQ(tally_fast(v, {t}, {c}, cfg).count[0], 0);
}

TEST(NbvTally, RangeConstraint) {
  DenseVolume v = filled({12, 3, 3}, VoxelState::empty);
  v.voxel_size = 0.5;
  const Index3 t(0, 1, 1), c(10, 1, 1);  // 5 m apart
  v.set(t, VoxelState::unseen);
  NbvConfig cfg;
  cfg.min_range = 1.0;
  cfg.max_range = 5.0;
  EXPECT_EQ(tally_fast(v, {t}, {c}, cfg).count[0], 1);  // bounds are inclusive
  cfg.max_range = 4.9;
  EXPECT_EQ(tally_fast(v, {t}, {c}, cfg).count[0], 0);
  EXPECT_EQ(tally_brute_force(v, {t}, {c}, cfg).count[0], 0);
  cfg.max_range = 10;
  cfg.min_range = 5.1;
  EXPECT_EQ(tally_fast(v, {t}, {c}, cfg).count[0], 0);
  EXPECT_EQ(tally_brute_force(v, {t}, {c}, cfg).count[0], 0);
}

TEST(NbvTally, GrazingAngleFromTheUnseenEmptyBoundary) {
  // Unseen for x <= 1 plus the target at x = 2: the estimated surface normal is +x.
  DenseVolume v = filled({12, 12, 3}, VoxelState::empty);
  for (int z = 0; z < 3; ++z)
    for (int y = 0; y < 12; ++y)
      for (int x = 0; x <= 1; ++x) v.set({x, y, z}, VoxelState::unseen);
  const Index3 t(2, 5, 1), straight(10, 5, 1), oblique(4, 11, 1);  // 0 and 71.6 degrees
  v.set(t, VoxelState::unseen);
  NbvConfig cfg;
  cfg.min_range = 0;
  const double deg = std::numbers::pi / 180;
  cfg.max_grazing = 60 * deg;
  for (bool fast : {false, true}) {
    auto run = [&] { return fast ? tally_fast(v, {t}, {straight, oblique}, cfg) : tally_brute_force(v, {t}, {straight, oblique}, cfg); };
    cfg.max_grazing = 60 * deg;
    cfg.grazing_weight = false;
    EXPECT_EQ(run().count, (std::vector<std::int64_t>{1, 0}));
    cfg.max_grazing = 80 * deg;
    EXPECT_EQ(run().count, (std::vector<std::int64_t>{1, 1}));
    cfg.max_grazing = std::numbers::pi / 2;
    cfg.grazing_weight = true;
    const Tally w = run();
    EXPECT_EQ(w.count, (std::vector<std::int64_t>{1, 1}));
    EXPECT_EQ(w.weighted[0], 1000000);
    EXPECT_NEAR(w.weighted[1] * 1e-6, std::cos(std::atan2(6.0, 2.0)), 1e-6);
  }
}

TEST(NextBestView, TravelLocalizationOverlapAndTermination) {
  // Two candidates that see the same single target; the weights decide between them.
  DenseVolume v = filled({21, 5, 3}, VoxelState::empty);
  v.set({10, 2, 1}, VoxelState::unseen);
  const std::vector<Index3> cands = {{2, 2, 1}, {18, 2, 1}};
  NbvConfig cfg;
  cfg.min_range = 0;
  cfg.min_gain = 0;
  NbvResult r = next_best_view(v, cands, cfg);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.tally.count[0], r.tally.count[1]);
  EXPECT_EQ(r.best, 0u);  // tie: the lowest index
  cfg.travel_weight = 1.0;
  cfg.from = Point2(19.0, 2.0);
  EXPECT_EQ(next_best_view(v, cands, cfg).best, 1u);
  cfg.travel_weight = 0;
  cfg.localization_weight = 1.0;
  EXPECT_EQ(next_best_view(v, cands, cfg, [](const Point2& p) { return p.x() < 10 ? 0.2 : 0.9; }).best, 1u);
  EXPECT_EQ(next_best_view(v, cands, cfg, [](const Point2& p) { return p.x() < 10 ? 0.9 : 0.2; }).best, 0u);
  cfg.localization_weight = 0;
  // Overlap: seen surface at x = 0, hidden from the right candidate by the target.
  v.set({0, 1, 1}, VoxelState::occupied);
  v.set({0, 2, 1}, VoxelState::occupied);
  cfg.overlap_weight = 1.0;
  const NbvResult o = next_best_view(v, {{18, 2, 1}, {2, 2, 1}}, cfg);
  EXPECT_EQ(o.best, 1u);
  EXPECT_EQ(o.best, next_best_view(v, {{18, 2, 1}, {2, 2, 1}}, cfg, {}, true).best);
  cfg.min_gain = 1000;
  EXPECT_TRUE(next_best_view(v, cands, cfg).done);
}

TEST(NbvTally, FieldOfViewAndTargetWeightsFastEqualsBruteForce) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 4; ++trial) {
    const DenseVolume v = random_volume(rng, {24, 19, 9}, 0.86, 0.03);
    const auto targets = mapping::frontier(v);
    const auto cands = layer_cells(v, 2);
    NbvConfig cfg;
    cfg.max_range = 9.0 + 2 * trial;
    cfg.max_grazing = 1.2;
    cfg.min_elevation = -0.4 - 0.1 * trial;
    cfg.max_elevation = 0.3 + 0.2 * trial;
    std::uniform_int_distribution<int> w(0, 1000);
    TargetWeights weights(targets.size());
    for (auto& x : weights) x = static_cast<std::uint16_t>(trial == 0 ? 1000 : w(rng) < 300 ? 0 : w(rng));
    const Tally brute = tally_brute_force(v, targets, cands, cfg, true, weights);
    std::int64_t total = 0;
    for (auto c : brute.count) total += c;
    EXPECT_GT(total, 0) << trial;
    for (int threads : {1, 2}) {
      Tally fast;
      tbb::task_arena(threads).execute([&] { fast = tally_fast(v, targets, cands, cfg, true, {}, weights); });
      EXPECT_EQ(fast.count, brute.count) << "trial " << trial << ", " << threads << " threads";
      EXPECT_EQ(fast.weighted, brute.weighted) << "trial " << trial << ", " << threads << " threads";
    }
    // The field of view only removes rays: without it every candidate sees as much or more.
    NbvConfig open = cfg;
    open.min_elevation = -std::numbers::pi / 2;
    open.max_elevation = std::numbers::pi / 2;
    const Tally wide = tally_fast(v, targets, cands, open, true, {}, weights);
    for (std::size_t c = 0; c < cands.size(); ++c) EXPECT_GE(wide.count[c], brute.count[c]);
  }
}

TEST(NbvTally, FieldOfViewRejectsATargetSteeplyAbove) {
  DenseVolume v = filled({12, 3, 12}, VoxelState::empty);
  const Index3 c(0, 1, 1), high(2, 1, 9), level(10, 1, 1);  // 8 up, 2 across: 76 deg
  v.set(high, VoxelState::unseen);
  v.set(level, VoxelState::unseen);
  NbvConfig cfg;
  cfg.min_range = 0;
  cfg.max_range = 20;
  EXPECT_EQ(tally_brute_force(v, {high, level}, {c}, cfg).count[0], 2);
  cfg.min_elevation = -45 * std::numbers::pi / 180;
  cfg.max_elevation = 60 * std::numbers::pi / 180;
  EXPECT_EQ(tally_brute_force(v, {high, level}, {c}, cfg).count[0], 1);
  EXPECT_EQ(tally_fast(v, {high, level}, {c}, cfg).count[0], 1);
  EXPECT_EQ(tally_fast(v, {high}, {c}, cfg).count[0], 0);
}

TEST(NextBestView, TargetWeightsDecideAndTerminateInWeightedTargets) {
  // Two candidates: one sees three targets of weight 0.1, the other one target of 1.
  DenseVolume v = filled({21, 3, 3}, VoxelState::empty);
  const Index3 a(0, 1, 1), b(20, 1, 1);
  const std::vector<Index3> near_a{{2, 0, 1}, {2, 2, 1}, {2, 1, 2}}, near_b{{18, 1, 1}};  // none hides another
  for (const Index3& t : near_a) v.set(t, VoxelState::unseen);
  v.set(near_b[0], VoxelState::unseen);
  // Walls between the halves: each candidate sees only its own targets.
  for (int y = 0; y < 3; ++y)
    for (int z = 0; z < 3; ++z) v.set(Index3(10, y, z), VoxelState::occupied);
  NbvConfig cfg;
  cfg.min_range = 0;
  cfg.max_range = 9;
  cfg.min_gain = 1;
  EXPECT_EQ(next_best_view(v, NbvTargets{{near_a[0], near_a[1], near_a[2], near_b[0]}, {}}, {a, b}, cfg).best, 0u);
  NbvTargets goal{{near_a[0], near_a[1], near_a[2], near_b[0]}, {100, 100, 100, 1000}};
  const NbvResult r = next_best_view(v, goal, {a, b}, cfg);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.best, 1u);  // 1 > 3 x 0.1
  EXPECT_EQ(r.gain, 1);
  EXPECT_FALSE(r.done);
  cfg.min_gain = 2;
  EXPECT_TRUE(next_best_view(v, goal, {a, b}, cfg).done);
  goal.weights.pop_back();
  EXPECT_THROW(next_best_view(v, goal, {a, b}, cfg), std::exception);
}

TEST(NbvConfig, ValidateNamesTheField) {
  NbvConfig cfg;
  cfg.max_range = 0.5;
  try {
    cfg.validate();
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("max_range"), std::string::npos);
  }
}

}  // namespace
}  // namespace vantage::planning
