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

TEST(NbvMapPrior, AirIsEmptyGroundIsGroundAndFootprintsStayUnseenToTheirHeight) {
  DenseVolume v;
  v.voxel_size = 1.0;
  v.origin = Index3(0, 0, -1);
  v.dims = Index3(20, 6, 12);  // z from -1 to 10
  v.states.assign(static_cast<std::size_t>(v.dims.prod()), VoxelState::unseen);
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

TEST(NbvMapPrior, AFarCandidateSeesTheUpperFacadeOfATowerOverALowHouse) {
  // A tower at x 30..34 (40 m), a house at x 20..24 (6 m); the robot has seen nothing
  // above its own layer. Without the prior the unseen air hides every facade voxel.
  DenseVolume v;
  v.voxel_size = 1.0;
  v.origin = Index3(0, 0, -1);
  v.dims = Index3(36, 3, 45);
  v.states.assign(static_cast<std::size_t>(v.dims.prod()), VoxelState::unseen);
  for (int x = 0; x < 20; ++x)
    for (int y = 0; y < 3; ++y) v.set(Index3(x, y, 1), VoxelState::empty);  // the candidate layer
  SiteMap map;
  map.features.push_back(box("tower", 30, 0, 34, 3, 40.0));
  map.features.push_back(box("house", 20, 0, 24, 3, 6.0));
  NbvConfig cfg;
  cfg.min_range = 0;
  cfg.max_range = 80;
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
