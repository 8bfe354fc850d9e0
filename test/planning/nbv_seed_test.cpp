// The seed's test of the voxel next-best-view method (section 5, Fig. 14): a 50 x 50 x 10
// voxel grid with a few box buildings, two initial scans, then choose-scan-integrate
// until the best gain falls below min_gain. Every step's choice must equal the brute
// force's. Scans are simulated by exact ray casting (mapping/box_world.hpp) over the full
// sphere, no-return beams reported beyond the range so that open sky is cleared. Set
// VANTAGE_NBV_FIGURES=DIR to keep the Fig. 14 images of every step.
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>

#include "mapping/box_world.hpp"
#include "test_support.hpp"
#include "vantage/mapping/integrate.hpp"
#include "vantage/planning/nbv.hpp"
#include "vantage/planning/planning_scene.hpp"

namespace vantage::planning {
namespace {

using mapping::VoxelState;

struct SeedScene {
  test::BoxWorld world;
  SiteMap map;
  SeedScene() {
    const double b[4][5] = {{10.3, 10.3, 19.7, 17.7, 6.7},
                            {28.3, 8.3, 36.7, 22.7, 8.7},
                            {14.3, 30.3, 24.7, 38.7, 5.7},
                            {33.3, 32.3, 40.7, 41.7, 7.7}};
    for (const auto& r : b) {
      world.boxes.push_back({{r[0], r[1], 0.0}, {r[2], r[3], r[4]}});
      MapFeature f;
      f.kind = FeatureKind::building;
      f.polygon.outer = {{r[0], r[1]}, {r[2], r[1]}, {r[2], r[3]}, {r[0], r[3]}};
      f.height = r[4];
      map.features.push_back(f);
    }
    MapFeature site;
    site.kind = FeatureKind::site;
    site.polygon.outer = {{0, 0}, {50, 0}, {50, 50}, {0, 50}};
    map.features.push_back(site);
  }
  // Wall voxels above the ground layer: inside a building, next to outside air.
  std::vector<Index3> wall_voxels() const {
    std::vector<Index3> out;
    auto inside = [&](int x, int y, int z) { return world.inside({x + 0.5, y + 0.5, z + 0.5}); };
    for (int z = 1; z < 10; ++z)
      for (int y = 0; y < 50; ++y)
        for (int x = 0; x < 50; ++x)
          if (inside(x, y, z) && (!inside(x - 1, y, z) || !inside(x + 1, y, z) || !inside(x, y - 1, z) || !inside(x, y + 1, z)))
            out.push_back({x, y, z});
    return out;
  }
};

TEST(NbvSeed, ChooseScanIntegrateUntilTermination) {
  SeedScene s;
  mapping::VoxelGrid grid(1.0);
  const mapping::IntegrateConfig icfg{.max_range = 40.0};
  std::vector<Eigen::Vector3d> scans = {{5.5, 25.5, 1.5}, {25.5, 25.5, 1.5}};
  auto scan = [&](const Eigen::Vector3d& o) { return s.world.scan(o, 0.5, -90, 90, 40.0, 41.0); };
  for (const auto& o : scans) mapping::integrate_scan(grid, scan(o), o, icfg);
  const PlanningScene scene(s.map, 0.5, 0.0);
  NbvConfig cfg;
  cfg.max_range = 40.0;
  cfg.min_gain = 10;
  DenseVolume vol = grid.to_dense({0, 0, 0}, {49, 49, 9});
  const int layer = candidate_layer(vol, cfg);
  ASSERT_EQ(layer, 1);
  const std::vector<Index3> cands = nbv_candidates(scene, vol, layer);
  EXPECT_GT(cands.size(), 1500u);
  EXPECT_LT(cands.size(), 2500u - 300u);  // the footprints and a 0.5 m margin are excluded
  const char* fig_dir = std::getenv("VANTAGE_NBV_FIGURES");
  test::TempDir tmp;
  const std::vector<Index3> walls = s.wall_voxels();
  auto seen_share = [&] {
    std::size_t n = 0;
    for (const Index3& w : walls) n += grid.get(w) == VoxelState::occupied;
    return static_cast<double>(n) / static_cast<double>(walls.size());
  };
  const double initial_share = seen_share();
  std::string views;
  int step = 0;
  for (; step < 30; ++step) {
    vol = grid.to_dense({0, 0, 0}, {49, 49, 9});
    const NbvResult fast = next_best_view(vol, cands, cfg);
    const NbvResult brute = next_best_view(vol, cands, cfg, {}, true);
    ASSERT_EQ(fast.tally.count, brute.tally.count) << "step " << step;
    ASSERT_EQ(fast.best, brute.best) << "step " << step;
    ASSERT_TRUE(fast.found);
    const std::string png = (fig_dir ? std::string(fig_dir) : tmp.path().string()) + "/nbv_step" + std::to_string(step) + ".png";
    mapping::write_png(png, nbv_figure(vol, layer, &s.map, scans, fast.best_position, 8));
    EXPECT_TRUE(std::filesystem::exists(png));
    if (fast.done) break;
    views += " (" + std::to_string(fast.best_position.x()) + ", " + std::to_string(fast.best_position.y()) +
             ") gain " + std::to_string(fast.gain) + ";";
    scans.push_back(fast.best_position);
    mapping::integrate_scan(grid, scan(fast.best_position), fast.best_position, icfg);
  }
  const double share = seen_share();
  std::cout << "[seed test] " << step << " next-best views:" << views << "\n[seed test] wall voxels seen: "
            << initial_share * 100 << "% after the two initial scans, " << share * 100 << "% at the end ("
            << walls.size() << " wall voxels)\n";
  RecordProperty("views", step);
  RecordProperty("wall_share_percent", static_cast<int>(share * 100));
  EXPECT_LT(step, 30) << "did not terminate";
  EXPECT_GE(step, 1);
  EXPECT_GT(share, initial_share);
  EXPECT_GT(share, 0.9);
}

}  // namespace
}  // namespace vantage::planning
