// MapPrior (the mission's map prior with its footprints rasterized once) against the
// reference assume_open_air(with_seen_heights(...)) on random maps: buildings with and
// without heights, blocks of parts (some unknown), courtyards, random seen voxels, a
// growing list of scanners, a volume that grows in height between calls, and a new
// x-y grid.
#include <gtest/gtest.h>

#include <random>

#include "vantage/planning/map_prior.hpp"
#include "vantage/planning/nbv.hpp"

namespace vantage::planning {
namespace {

using mapping::VoxelState;

Ring2 rect(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }

SiteMap random_map(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> pos(-5, 45), size(2, 12), height(3, 20), u(0, 1);
  SiteMap map;
  for (int k = 0; k < 9; ++k) {
    MapFeature f;
    f.kind = k % 4 == 3 ? FeatureKind::obstacle : FeatureKind::building;
    f.id = std::to_string(k);
    const double x = pos(rng), y = pos(rng), w = size(rng), h = size(rng);
    f.polygon.outer = rect(x, y, x + w, y + h);
    if (u(rng) < 0.3) f.polygon.holes.push_back(rect(x + w / 3, y + h / 3, x + 2 * w / 3, y + 2 * h / 3));
    if (u(rng) < 0.4) f.height = height(rng);
    if (k % 3 == 1) {  // a block of parts: two halves, heights known or not
      for (int p = 0; p < 2; ++p) {
        FootprintPart part;
        part.polygon.outer = rect(x + p * w / 2, y, x + (p + 1) * w / 2 + (p ? 0 : 0.5), y + h);
        if (u(rng) < 0.6) part.height = height(rng);
        f.parts.push_back(part);
      }
    }
    map.features.push_back(f);
  }
  MapFeature lawn;  // not a building: no prior
  lawn.kind = FeatureKind::keepout;
  lawn.polygon.outer = rect(0, 0, 10, 10);
  map.features.push_back(lawn);
  return map;
}

mapping::DenseVolume random_states(std::mt19937_64& rng, const Index3& origin, const Index3& dims) {
  std::uniform_real_distribution<double> u(0, 1);
  mapping::DenseVolume v;
  v.voxel_size = 1.0;
  v.origin = origin;
  v.dims = dims;
  v.states.resize(static_cast<std::size_t>(dims.prod()));
  for (auto& s : v.states) s = u(rng) < 0.25 ? VoxelState::occupied : u(rng) < 0.4 ? VoxelState::empty : VoxelState::unseen;
  return v;
}

TEST(MapPrior, EqualsTheReferenceOverAMissionsDecisions) {
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> pos(-5, 50), up(0.5, 3.0);
  int raised = 0;  // decisions where some unknown height was taken from the scans
  for (int trial = 0; trial < 6; ++trial) {
    const SiteMap map = random_map(rng);
    MapPrior prior(map);
    std::vector<Eigen::Vector3d> scanners;
    Index3 origin(-8, -6, -1), dims(62, 58, 14);
    for (int decision = 0; decision < 5; ++decision) {
      scanners.emplace_back(pos(rng), pos(rng), up(rng));
      if (decision == 3) dims.z() += 6;                          // the seen volume grew upwards
      if (trial % 2 && decision == 4) origin += Index3(2, -1, 0);  // a new x-y grid
      const mapping::DenseVolume seen = random_states(rng, origin, dims);
      mapping::DenseVolume reference = seen, fast = seen;
      const SiteMap heights = with_seen_heights(map, seen, scanners, 1.0, 60);
      assume_open_air(reference, heights);
      prior.apply(fast, scanners, 1.0, 60);
      ASSERT_EQ(fast.states, reference.states) << "trial " << trial << ", decision " << decision;
      for (std::size_t i = 0; i < map.features.size(); ++i) raised += !map.features[i].height && heights.features[i].height;
    }
  }
  EXPECT_GT(raised, 0);
}

TEST(MapPrior, ANewListOfScannersIsNotMistakenForTheOldOne) {
  std::mt19937_64 rng(43);
  const SiteMap map = random_map(rng);
  MapPrior prior(map);
  const mapping::DenseVolume seen = random_states(rng, {-8, -6, -1}, {62, 58, 14});
  for (const std::vector<Eigen::Vector3d>& scanners :
       {std::vector<Eigen::Vector3d>{{1, 2, 1.5}, {30, 30, 1.5}}, std::vector<Eigen::Vector3d>{{40, 2, 1.5}},
        std::vector<Eigen::Vector3d>{{40, 2, 1.5}, {5, 44, 1.5}, {20, 20, 1.5}}}) {
    mapping::DenseVolume reference = seen, fast = seen;
    assume_open_air(reference, with_seen_heights(map, seen, scanners, 1.0, 60));
    prior.apply(fast, scanners, 1.0, 60);
    EXPECT_EQ(fast.states, reference.states);
  }
}

}  // namespace
}  // namespace vantage::planning
