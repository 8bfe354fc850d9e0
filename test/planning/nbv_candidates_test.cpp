// NBV candidate spacing (seed section 5): NbvConfig::candidate_step is a length in
// metres, rounded to whole ground cells, so the number of candidates on a site does not
// grow with the square of the voxel refinement.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "vantage/planning/nbv.hpp"
#include "vantage/planning/planning_scene.hpp"

namespace vantage::planning {
namespace {

// A 10 m x 10 m site with no obstacles; the candidate layer of a DenseVolume covering it.
SiteMap square_site() {
  SiteMap map;
  MapFeature site;
  site.kind = FeatureKind::site;
  site.polygon.outer = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  map.features.push_back(site);
  return map;
}

DenseVolume ground(double voxel) {
  DenseVolume v;
  const int n = static_cast<int>(std::lround(10 / voxel));
  v.voxel_size = voxel;
  v.dims = Index3(n, n, 2);
  v.states.assign(static_cast<std::size_t>(v.dims.prod()), mapping::VoxelState::empty);
  return v;
}

TEST(NbvCandidates, StepIsMetresRoundedToWholeCellsAtLeastOne) {
  NbvConfig cfg;  // default 1 m
  EXPECT_EQ(cfg.candidate_cells(1.0), 1);
  EXPECT_EQ(cfg.candidate_cells(0.25), 4);
  EXPECT_EQ(cfg.candidate_cells(0.1), 10);
  EXPECT_EQ(cfg.candidate_cells(0.3), 3);  // 3.33 cells
  EXPECT_EQ(cfg.candidate_cells(0.4), 3);  // 2.5 cells: half away from zero
  EXPECT_EQ(cfg.candidate_cells(2.0), 1);  // finer than a voxel: every cell
  cfg.candidate_step = 4;
  EXPECT_EQ(cfg.candidate_cells(1.0), 4);
  EXPECT_EQ(cfg.candidate_cells(0.5), 8);
}

TEST(NbvCandidates, SameCountAtEveryVoxelSize) {
  const SiteMap map = square_site();
  const PlanningScene scene(map, 0.0, 0.0);
  const NbvConfig cfg;  // 1 m apart
  for (double voxel : {1.0, 0.5, 0.25}) {
    const DenseVolume v = ground(voxel);
    const int step = cfg.candidate_cells(voxel);
    const std::vector<Index3> c = nbv_candidates(scene, v, 1, step);
    // Cells 0, step, 2 step, ... in x and y: one per metre of the 10 m site.
    ASSERT_EQ(c.size(), 100u) << voxel << " m voxels";
    for (const Index3& i : c) {
      EXPECT_EQ(i.x() % step, 0);
      EXPECT_EQ(i.y() % step, 0);
      EXPECT_EQ(i.z(), 1);
    }
    EXPECT_EQ(c.front(), Index3(0, 0, 1));
    EXPECT_EQ(c.back(), Index3(9 * step, 9 * step, 1));
  }
  // Every cell without the spacing: 1,600 at 0.25 m.
  EXPECT_EQ(nbv_candidates(scene, ground(0.25), 1, 1).size(), 1600u);
}

TEST(NbvCandidates, BadStepNamesTheField) {
  for (double bad : {0.0, -1.0, std::nan("")}) {
    NbvConfig cfg;
    cfg.candidate_step = bad;
    try {
      cfg.validate();
      FAIL() << bad;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find("candidate_step"), std::string::npos) << e.what();
    }
  }
  const SiteMap map = square_site();
  const PlanningScene scene(map, 0.0, 0.0);
  EXPECT_THROW(nbv_candidates(scene, ground(1.0), 1, 0), std::exception);
}

}  // namespace
}  // namespace vantage::planning
