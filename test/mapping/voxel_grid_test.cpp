// The three-state grid: hand-built integration cases, the frontier definition, and the
// .vdb round trip (seed section 5).
#include <gtest/gtest.h>

#include <fstream>

#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/mapping/integrate.hpp"
#include "vantage/mapping/voxel_grid.hpp"

namespace vantage::mapping {
namespace {

PointCloud cloud(std::initializer_list<Eigen::Vector3f> pts) {
  PointCloud pc;
  for (const auto& p : pts) {
    pc.x.push_back(p.x());
    pc.y.push_back(p.y());
    pc.z.push_back(p.z());
  }
  return pc;
}

TEST(VoxelGrid, SingleRayMarksItsVoxelsEmptyAndTheEndpointOccupied) {
  VoxelGrid g(1.0);
  integrate_scan(g, cloud({{5.5f, 0.5f, 0.5f}}), {0.5, 0.5, 0.5});
  for (int x = 0; x < 5; ++x) EXPECT_EQ(g.get({x, 0, 0}), VoxelState::empty) << x;
  EXPECT_EQ(g.get({5, 0, 0}), VoxelState::occupied);
  EXPECT_EQ(g.get({6, 0, 0}), VoxelState::unseen);
  EXPECT_EQ(g.get({2, 1, 0}), VoxelState::unseen);
  EXPECT_EQ(g.seen_count(), 6u);
  EXPECT_EQ(g.count(VoxelState::empty), 5u);
}

TEST(VoxelGrid, DiagonalRayVisitsAConnectedChainOfVoxels) {
  VoxelGrid g(0.5);
  integrate_scan_serial(g, cloud({{3.1f, 2.2f, 1.3f}}), {0.1, 0.1, 0.1});
  // Amanatides-Woo visits |dx| + |dy| + |dz| + 1 voxels, each a face neighbour of the last.
  const Index3 a = g.index_of({0.1, 0.1, 0.1}), b = g.index_of({3.1, 2.2, 1.3});
  EXPECT_EQ(g.seen_count(), static_cast<std::uint64_t>((b - a).cwiseAbs().sum() + 1));
  EXPECT_EQ(g.get(b), VoxelState::occupied);
  EXPECT_EQ(g.get(a), VoxelState::empty);
}

TEST(VoxelGrid, OccupiedVoxelIsNotClearedByALaterRay) {
  VoxelGrid g(1.0);
  integrate_scan(g, cloud({{3.5f, 0.5f, 0.5f}}), {0.5, 0.5, 0.5});
  integrate_scan(g, cloud({{8.5f, 0.5f, 0.5f}}), {0.5, 0.5, 0.5});  // passes through x = 3
  EXPECT_EQ(g.get({3, 0, 0}), VoxelState::occupied);
  EXPECT_EQ(g.get({6, 0, 0}), VoxelState::empty);
  EXPECT_EQ(g.get({8, 0, 0}), VoxelState::occupied);
}

TEST(VoxelGrid, PointInAnEmptyVoxelMakesItOccupied) {
  VoxelGrid g(1.0);
  integrate_scan(g, cloud({{8.5f, 0.5f, 0.5f}}), {0.5, 0.5, 0.5});
  ASSERT_EQ(g.get({4, 0, 0}), VoxelState::empty);
  integrate_scan(g, cloud({{4.2f, 0.5f, 0.5f}}), {0.5, 0.5, 0.5});
  EXPECT_EQ(g.get({4, 0, 0}), VoxelState::occupied);
}

TEST(VoxelGrid, MaxRangeCutsTheRayAndDropsTheHit) {
  VoxelGrid g(1.0);
  const auto stats = integrate_scan(g, cloud({{20.5f, 0.5f, 0.5f}}), {0.5, 0.5, 0.5}, {.max_range = 5.0});
  EXPECT_EQ(stats.truncated, 1u);
  EXPECT_EQ(g.count(VoxelState::occupied), 0u);
  EXPECT_EQ(g.get({5, 0, 0}), VoxelState::empty);
  EXPECT_EQ(g.get({6, 0, 0}), VoxelState::unseen);
}

TEST(VoxelGrid, RejectsBadVoxelSizeAndRange) {
  EXPECT_THROW(VoxelGrid(0.0), Error);
  EXPECT_THROW(VoxelGrid(-1.0), Error);
  VoxelGrid g(1.0);
  EXPECT_THROW(integrate_scan(g, cloud({{1, 1, 1}}), {0, 0, 0}, {.max_range = -1}), Error);
}

TEST(Frontier, UnseenVoxelsWithASeenEmptyFaceNeighbour) {
  DenseVolume v;
  v.dims = {5, 5, 5};
  v.states.assign(125, VoxelState::unseen);
  v.set({2, 2, 2}, VoxelState::empty);
  v.set({3, 3, 2}, VoxelState::occupied);
  const auto f = frontier(v);
  ASSERT_EQ(f.size(), 6u);  // the six face neighbours; edge neighbours do not count
  for (const Index3& i : f) EXPECT_EQ((i - Index3(2, 2, 2)).cwiseAbs().sum(), 1);
  v.set({2, 2, 3}, VoxelState::occupied);  // an occupied neighbour is not frontier
  EXPECT_EQ(frontier(v).size(), 5u);
}

TEST(VoxelGrid, DenseBoxMatchesGet) {
  VoxelGrid g(1.0);
  integrate_scan(g, cloud({{6.5f, 3.5f, 2.5f}, {-3.5f, 1.5f, 0.5f}}), {0.5, 0.5, 0.5});
  const DenseVolume d = g.to_dense({-4, -1, -1}, {7, 4, 3});
  std::uint64_t seen = 0;
  for (int z = -1; z <= 3; ++z)
    for (int y = -1; y <= 4; ++y)
      for (int x = -4; x <= 7; ++x) {
        EXPECT_EQ(d.at({x, y, z}), g.get({x, y, z}));
        seen += d.at({x, y, z}) != VoxelState::unseen;
      }
  EXPECT_EQ(seen, g.seen_count());
}

TEST(VoxelGrid, VdbRoundTripKeepsStatesSizeAndMetadata) {
  test::TempDir dir;
  VoxelGrid g(0.25);
  integrate_scan(g, cloud({{6.5f, 3.5f, 2.5f}, {-3.5f, 1.5f, 0.5f}}), {0.5, 0.5, 0.5});
  g.set_meta("integrated_scans", "1,2");
  const std::string path = dir.file("voxels.vdb");
  g.save(path);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  const VoxelGrid h = VoxelGrid::load(path);
  EXPECT_EQ(h.voxel_size(), 0.25);
  EXPECT_TRUE(h == g);
  EXPECT_EQ(h.meta("integrated_scans"), "1,2");
  EXPECT_EQ(h.count(VoxelState::occupied), 2u);
}

TEST(VoxelGrid, LoadRejectsANonVdbFile) {
  test::TempDir dir;
  test::write_text(dir.file("x.vdb"), "not a vdb file");
  try {
    VoxelGrid::load(dir.file("x.vdb"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("x.vdb"), std::string::npos);
  }
}

}  // namespace
}  // namespace vantage::mapping
