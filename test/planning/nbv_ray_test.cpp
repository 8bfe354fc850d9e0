// The ray primitives of the fast tally (planning/src/nbv_ray.hpp) against the plain
// supercover walk: the voxel-touch test the occluder cache relies on, and the blocker
// the skipping walk reports.
#include <gtest/gtest.h>

#include <random>

#include "../../planning/src/nbv_ray.hpp"

namespace vantage::planning::detail {
namespace {

mapping::DenseVolume one_blocker(const Index3& dims, const Index3& x) {
  mapping::DenseVolume v;
  v.dims = dims;
  v.states.assign(static_cast<std::size_t>(dims.prod()), VoxelState::empty);
  v.set(x, VoxelState::occupied);
  return v;
}

TEST(NbvRay, SegmentTouchesAVoxelExactlyWhenTheWalkTestsIt) {
  std::mt19937_64 rng(17);
  const Index3 dims(9, 8, 7);
  std::uniform_int_distribution<int> ux(0, dims.x() - 1), uy(0, dims.y() - 1), uz(0, dims.z() - 1);
  auto any = [&] { return Index3(ux(rng), uy(rng), uz(rng)); };
  int touched = 0, trials = 0;
  for (int i = 0; i < 40000; ++i) {
    const Index3 a = any(), b = any(), x = any();
    if (x == a || x == b || a == b) continue;
    const mapping::DenseVolume v = one_blocker(dims, x);
    const std::ptrdiff_t s[3] = {1, dims.x(), static_cast<std::ptrdiff_t>(dims.x()) * dims.y()};
    const bool walk_clear = segment_clear<false>(v.states.data(), s, a, b, static_cast<std::ptrdiff_t>(v.offset(a)),
                                                 static_cast<std::ptrdiff_t>(v.offset(b)));
    ASSERT_EQ(segment_touches(a, b, x), !walk_clear) << "a " << a.transpose() << " b " << b.transpose() << " x "
                                                      << x.transpose();
    touched += !walk_clear;
    ++trials;
  }
  EXPECT_GT(touched, trials / 100);  // both answers are exercised
}

TEST(NbvRay, SegmentTouchesOnEdgeAndCornerCrossings) {
  // (0,0,0) to (2,2,0) passes through the edge shared by (0,1), (1,0) and (1,1): all touched.
  for (const Index3& x : {Index3(1, 0, 0), Index3(0, 1, 0), Index3(1, 1, 0)}) EXPECT_TRUE(segment_touches({0, 0, 0}, {2, 2, 0}, x));
  EXPECT_FALSE(segment_touches({0, 0, 0}, {2, 2, 0}, {2, 0, 0}));
  EXPECT_FALSE(segment_touches({0, 0, 0}, {2, 2, 0}, {1, 1, 1}));
  // Through a corner: every voxel sharing it.
  for (int k = 1; k < 8; ++k) EXPECT_TRUE(segment_touches({0, 0, 0}, {2, 2, 2}, Index3(k & 1, k >> 1 & 1, k >> 2 & 1)));
  EXPECT_FALSE(segment_touches({0, 0, 0}, {4, 1, 0}, {0, 1, 0}));  // passes it at a quarter voxel
}

TEST(NbvRay, TheSkippingWalkReportsAVoxelThatBlocksIt) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(0, 1);
  mapping::DenseVolume v;
  v.dims = Index3(30, 26, 12);
  v.states.resize(static_cast<std::size_t>(v.dims.prod()));
  for (auto& s : v.states) s = u(rng) < 0.97 ? VoxelState::empty : (u(rng) < 0.5 ? VoxelState::occupied : VoxelState::unseen);
  const std::vector<std::uint8_t> room = empty_room(v, 1);
  const std::ptrdiff_t s[3] = {1, v.dims.x(), static_cast<std::ptrdiff_t>(v.dims.x()) * v.dims.y()};
  std::uniform_int_distribution<int> ux(0, 29), uy(0, 25), uz(0, 11);
  int blocked = 0;
  for (int i = 0; i < 20000; ++i) {
    const Index3 a(ux(rng), uy(rng), uz(rng)), b(ux(rng), uy(rng), 1);
    if (a == b) continue;
    const auto oa = static_cast<std::ptrdiff_t>(v.offset(a)), ob = static_cast<std::ptrdiff_t>(v.offset(b));
    const std::ptrdiff_t o = segment_blocker_skip(v.states.data(), room.data(), s, a, b, oa, ob);
    ASSERT_EQ(o < 0, segment_clear<true>(v.states.data(), s, a, b, oa, ob));
    if (o < 0) continue;
    ++blocked;
    const Index3 x(static_cast<int>(o % s[1]), static_cast<int>(o % s[2] / s[1]), static_cast<int>(o / s[2]));
    EXPECT_NE(v.at(x), VoxelState::empty);
    EXPECT_TRUE(x != a && x != b && segment_touches(a, b, x));
  }
  EXPECT_GT(blocked, 1000);
}

}  // namespace
}  // namespace vantage::planning::detail
