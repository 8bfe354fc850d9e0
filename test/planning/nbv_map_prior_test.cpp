// The map prior of the next-best-view decision: unseen air outside the footprints is
// empty, the ground layer there is ground, footprints stay unseen up to their mapped
// height, and the frontier becomes the facade itself, which a far candidate then sees
// over a low house.
#include <gtest/gtest.h>

#include <cmath>

#include "vantage/planning/nbv.hpp"

namespace vantage::planning {
namespace {

using mapping::VoxelState;

MapFeature box(const std::string& id, double x0, double y0, double x1, double y1, std::optional<double> height) {
  MapFeature f;
  f.kind = FeatureKind::building;
  f.id = id;
  f.polygon.outer = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  f.height = height;
  return f;
}

/// 1 m voxels, all unseen.
DenseVolume unseen_volume(const Index3& origin, const Index3& dims) {
  DenseVolume v;
  v.voxel_size = 1.0;
  v.origin = origin;
  v.dims = dims;
  v.states.assign(static_cast<std::size_t>(dims.prod()), VoxelState::unseen);
  return v;
}

TEST(NbvMapPrior, AirIsEmptyGroundIsGroundAndFootprintsStayUnseenToTheirHeight) {
  DenseVolume v = unseen_volume({0, 0, -1}, {20, 6, 12});  // z from -1 to 10
  v.set(Index3(1, 1, 3), VoxelState::occupied);  // something seen stays as it was
  SiteMap map;
  map.features.push_back(box("tall", 10, 0, 14, 6, std::nullopt));  // no height: up to the top
  map.features.push_back(box("low", 4, 0, 6, 6, 3.0));
  assume_open_air(v, map);
  EXPECT_EQ(v.at({1, 1, 3}), VoxelState::occupied);
  EXPECT_EQ(v.at({1, 1, 0}), VoxelState::occupied);   // the ground layer, outside
  EXPECT_EQ(v.at({1, 1, -1}), VoxelState::unseen);    // below it: untouched
  EXPECT_EQ(v.at({1, 1, 5}), VoxelState::empty);      // air
  EXPECT_EQ(v.at({12, 3, 9}), VoxelState::unseen);    // inside the tall one, any height
  EXPECT_EQ(v.at({5, 3, 2}), VoxelState::unseen);     // inside the low one, under 3 m
  EXPECT_EQ(v.at({5, 3, 3}), VoxelState::unseen);     // the voxel over its mapped top
  EXPECT_EQ(v.at({5, 3, 5}), VoxelState::empty);      // above it: air
  EXPECT_EQ(v.at({16, 3, 4}), VoxelState::empty);
  // The frontier is the facade: the tall building's outer columns and the low one's.
  for (const Index3& t : mapping::frontier(v)) {
    const bool tall = t.x() >= 10 && t.x() <= 13, low = t.x() >= 4 && t.x() <= 5;
    EXPECT_TRUE(tall || low || t.z() == -1) << t.transpose();
  }
}

TEST(NbvMapPrior, ADissolvedBlockStandsToEachPartsOwnHeight) {
  // Terraced houses dissolved into one block (dissolve_footprints): a 12 m house at
  // x 0..4, a 6 m one at x 4..10, a 1 m gap closed at x 10..11, a 9 m one at x 11..14.
  // The block's height is the tallest, but over the 6 m house there is air: taking the
  // block as 12 m everywhere made walls above that roof that no scan can see.
  MapFeature block = box("block", 0, 0, 14, 4, 12.0);
  const std::pair<double, double> spans[] = {{0, 4}, {4, 10}, {11, 14}};
  const double heights[] = {12, 6, 9};
  for (int k = 0; k < 3; ++k) {
    FootprintPart part;
    part.polygon = box("", spans[k].first, 0, spans[k].second, 4, std::nullopt).polygon;
    part.height = heights[k];
    block.parts.push_back(part);
  }
  EXPECT_EQ(mapped_height_at(block, {2, 2}), 12.0);
  EXPECT_EQ(mapped_height_at(block, {7, 2}), 6.0);
  EXPECT_EQ(mapped_height_at(block, {10.5, 2}), 6.0);  // between parts: the lowest
  EXPECT_EQ(mapped_height_at(block, {12, 2}), 9.0);
  block.parts[2].height.reset();
  EXPECT_EQ(mapped_height_at(block, {12, 2}), std::nullopt);
  EXPECT_EQ(mapped_height_at(block, {10.5, 2}), std::nullopt);  // that part may be the lowest
  EXPECT_EQ(mapped_height_at(block, {7, 2}), 6.0);
  block.parts[2].height = 9.0;

  DenseVolume v = unseen_volume({-2, -2, -1}, {18, 8, 16});
  SiteMap map;
  map.features.push_back(block);
  assume_open_air(v, map);
  EXPECT_EQ(v.at({2, 2, 12}), VoxelState::unseen);  // the tall house to 12 m (+ a voxel)
  EXPECT_EQ(v.at({2, 2, 13}), VoxelState::empty);
  EXPECT_EQ(v.at({7, 2, 6}), VoxelState::unseen);
  EXPECT_EQ(v.at({7, 2, 7}), VoxelState::empty);    // over the low roof: air
  EXPECT_EQ(v.at({12, 2, 9}), VoxelState::unseen);
  EXPECT_EQ(v.at({12, 2, 10}), VoxelState::empty);
}

TEST(NbvMapPrior, AnUnknownHeightIsTheSeenTopOnceAScanCouldHaveSeenAboveIt) {
  // A house at x 10..14 with no height tag; its west wall seen to 8 m (voxels z 0..7).
  DenseVolume v = unseen_volume({-30, -2, -1}, {50, 8, 40});
  SiteMap map;
  map.features.push_back(box("house", 10, 0, 14, 4, std::nullopt));
  map.features.push_back(box("tagged", -20, 0, -16, 4, 5.0));
  const double up = 60 * M_PI / 180;
  EXPECT_FALSE(with_seen_heights(map, v, {{-10, 2, 1}}, up, 80).features[0].height);  // nothing seen
  for (int z = 0; z < 8; ++z)
    for (int y = 0; y < 4; ++y) v.set({10, y, z}, VoxelState::occupied);
  // From 20 m the field of view reached 35 m up the wall: it ends at 8 m.
  const SiteMap far = with_seen_heights(map, v, {{-10, 2, 1}}, up, 80);
  ASSERT_TRUE(far.features[0].height);
  EXPECT_DOUBLE_EQ(*far.features[0].height, 8.0);
  EXPECT_DOUBLE_EQ(*far.features[1].height, 5.0);  // a mapped height is kept
  // From 2 m it reached 4.5 m: what is above 8 m was never in view.
  EXPECT_FALSE(with_seen_heights(map, v, {{8, 2, 1}}, up, 80).features[0].height);
  // Out of range of the top it is no evidence either.
  EXPECT_FALSE(with_seen_heights(map, v, {{-10, 2, 1}}, up, 15).features[0].height);
  // The prior then stands the house to 8 m (+ a voxel) and takes the air above.
  DenseVolume prior = v;
  assume_open_air(prior, far);
  EXPECT_EQ(prior.at({12, 2, 8}), VoxelState::unseen);
  EXPECT_EQ(prior.at({12, 2, 9}), VoxelState::empty);
}

TEST(NbvMapPrior, AFarCandidateSeesTheUpperFacadeOfATowerOverALowHouse) {
  // A tower at x 30..34 (40 m), a house at x 20..24 (6 m); the robot has seen nothing
  // above its own layer. Without the prior the unseen air hides every facade voxel.
  DenseVolume v = unseen_volume({0, 0, -1}, {36, 3, 45});
  for (int x = 0; x < 20; ++x)
    for (int y = 0; y < 3; ++y) v.set(Index3(x, y, 1), VoxelState::empty);  // the candidate layer
  SiteMap map;
  map.features.push_back(box("tower", 30, 0, 34, 3, 40.0));
  map.features.push_back(box("house", 20, 0, 24, 3, 6.0));
  NbvConfig cfg;
  cfg.min_range = 0;
  cfg.max_range = 80;
  cfg.max_grazing = 70 * M_PI / 180;  // the mission's: the corridor's own ceiling counts only near by
  cfg.min_elevation = -45 * M_PI / 180;
  cfg.max_elevation = 60 * M_PI / 180;
  const std::vector<Index3> cands{{2, 1, 1}, {18, 1, 1}};
  const Tally before = tally_fast(v, mapping::frontier(v), cands, cfg);
  assume_open_air(v, map);
  const auto targets = mapping::frontier(v);
  const Tally after = tally_fast(v, targets, cands, cfg);
  EXPECT_EQ(after.count, tally_brute_force(v, targets, cands, cfg).count);
  int tower_seen_from_far = 0;
  for (const Index3& t : targets)
    if (t.x() == 30 && t.z() > 10 && tally_fast(v, {t}, {cands[0]}, cfg).count[0] == 1) ++tower_seen_from_far;
  EXPECT_GT(tower_seen_from_far, 10);  // its upper west face, over the house
  EXPECT_GT(after.count[0], before.count[0]);
}

}  // namespace
}  // namespace vantage::planning
