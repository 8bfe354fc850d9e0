// Parallel integration equals the serial reference exactly at 1, 2 and 4 threads, and
// integrating scans one by one equals integrating them together (seed section 5).
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <random>

#include "mapping/box_world.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/mapping/integrate.hpp"

namespace vantage::mapping {
namespace {

PointCloud random_scan(std::mt19937_64& rng, std::size_t n, const Eigen::Vector3d& origin) {
  std::normal_distribution<float> g(0.f, 1.f);
  std::uniform_real_distribution<float> r(0.5f, 25.f);
  PointCloud pc;
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3f d(g(rng), g(rng), g(rng));
    const Eigen::Vector3f p = origin.cast<float>() + d.normalized() * r(rng);
    pc.x.push_back(p.x());
    pc.y.push_back(p.y());
    pc.z.push_back(p.z());
  }
  return pc;
}

TEST(Integrate, ParallelEqualsSerialAt1_2_4Threads) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::Vector3d origin(rng() % 7 * 0.37, rng() % 5 * 0.41, 1.3);
    const PointCloud pc = random_scan(rng, 20000, origin);
    const double size = trial == 0 ? 1.0 : (trial == 1 ? 0.25 : 0.4);
    VoxelGrid serial(size);
    integrate_scan_serial(serial, pc, origin, {.max_range = 20.0});
    ASSERT_GT(serial.count(VoxelState::occupied), 1000u);
    for (int threads : {1, 2, 4}) {
      VoxelGrid par(size);
      tbb::task_arena(threads).execute(
          [&] { integrate_scan(par, pc, origin, {.max_range = 20.0, .grain = 256}); });
      EXPECT_TRUE(par == serial) << "trial " << trial << ", " << threads << " threads";
    }
  }
}

// The parallel integration stops a ray where the rest of it lies in a box of voxels
// already marked (integrate.cpp, covered_window.hpp). A closed room seen densely from
// inside, at coarse and at fine voxels (rays short and long against the 64^3 window),
// with the scanner on block and sign boundaries, must still give the serial result.
TEST(Integrate, ParallelEqualsSerialWhenRaysStopEarly) {
  test::BoxWorld room;
  room.ground_z = -2.6;
  const double lo[3] = {-9.3, -7.6, -2.6}, hi[3] = {11.2, 8.4, 3.9};
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      Eigen::Vector3d a(lo[0] - 1, lo[1] - 1, lo[2] - 1), b(hi[0] + 1, hi[1] + 1, hi[2] + 1);
      (side ? a : b)[axis] = side ? hi[axis] : lo[axis];
      room.boxes.push_back({a, b});
    }
  room.boxes.push_back({{2.1, -1.3, -2.6}, {3.7, 1.9, 0.4}});  // a pillar casting a shadow
  for (const Eigen::Vector3d& origin : {Eigen::Vector3d(-0.04, 0.03, -0.02), Eigen::Vector3d(7.99, -4.01, 1.5)}) {
    const PointCloud pc = room.scan(origin, 1.0, -85, 85);
    ASSERT_GT(pc.size(), 50000u);
    for (double size : {2.0, 1.0, 0.3, 0.1}) {
      for (double range : {0.0, 6.0}) {
        VoxelGrid serial(size);
        integrate_scan_serial(serial, pc, origin, {.max_range = range});
        for (int threads : {1, 2, 3}) {
          VoxelGrid par(size);
          tbb::task_arena(threads).execute([&] { integrate_scan(par, pc, origin, {.max_range = range, .grain = 1000}); });
          EXPECT_TRUE(par == serial) << "voxel " << size << ", range " << range << ", " << threads << " threads";
        }
      }
    }
  }
}

TEST(Integrate, CancelledIntegrationLeavesTheGridUnchanged) {
  std::mt19937_64 rng(5);
  const Eigen::Vector3d origin(0.3, 0.2, 1.1);
  VoxelGrid grid(0.5), before(0.5);
  integrate_scan(grid, random_scan(rng, 2000, origin), origin);
  before = grid;
  const PointCloud pc = random_scan(rng, 50000, origin);
  int polls = 0;
  try {
    integrate_scan(grid, pc, origin, {.grain = 256}, [&] { return ++polls > 20; });
    FAIL() << "no Cancelled error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Cancelled);
  }
  EXPECT_TRUE(grid == before);
}

TEST(Integrate, IncrementalEqualsBatch) {
  test::BoxWorld world;
  world.boxes = {{{10.3, 10.3, 0}, {17.7, 14.7, 6.7}}, {{25.3, 20.3, 0}, {30.7, 33.7, 8.7}}};
  const std::vector<Eigen::Vector3d> origins = {{5.5, 5.5, 1.5}, {22.5, 15.5, 1.5}, {35.2, 30.1, 1.5}};
  VoxelGrid step(1.0), batch(1.0);
  PointCloud all;
  VoxelGrid serial_all(1.0);
  for (const auto& o : origins) {
    const PointCloud pc = world.scan(o, 2.0);
    const std::uint64_t before = step.seen_count();
    integrate_scan(step, pc, o, {.max_range = 40});
    EXPECT_GT(step.seen_count(), before);
    integrate_scan_serial(serial_all, pc, o, {.max_range = 40});
  }
  // Batch: every scan into its own grid, merged at the end in reverse order.
  for (auto it = origins.rbegin(); it != origins.rend(); ++it) {
    VoxelGrid one(1.0);
    integrate_scan(one, world.scan(*it, 2.0), *it, {.max_range = 40});
    batch.merge(one);
  }
  EXPECT_TRUE(step == batch);
  EXPECT_TRUE(step == serial_all);
}

}  // namespace
}  // namespace vantage::mapping
