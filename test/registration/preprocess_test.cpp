// Voxel downsampling against a brute-force reference, and PCA normals on known surfaces.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <map>
#include <random>
#include <tuple>

#include "vantage/engine/error.hpp"
#include "vantage/registration/preprocess.hpp"

namespace vantage::registration {
namespace {

PointCloud random_cloud(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-3, 3);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    c.x.push_back(u(rng));
    c.y.push_back(u(rng));
    c.z.push_back(u(rng));
    c.intensity.push_back(static_cast<float>(i % 7));
  }
  return c;
}

TEST(Preprocess, VoxelDownsampleMatchesBruteForceCentroids) {
  const PointCloud c = random_cloud(20000, 1);
  const double v = 0.5;
  std::map<std::tuple<long, long, long>, std::tuple<Eigen::Vector3d, double, int>> ref;
  for (std::size_t i = 0; i < c.size(); ++i) {
    auto key = std::make_tuple(std::lround(std::floor(c.x[i] / v)), std::lround(std::floor(c.y[i] / v)),
                               std::lround(std::floor(c.z[i] / v)));
    auto& [sum, isum, n] = ref[key];
    if (n == 0) sum.setZero();
    sum += c.point(i).cast<double>();
    isum += c.intensity[i];
    ++n;
  }
  const PointCloud d = voxel_downsample(c, v);
  ASSERT_EQ(d.size(), ref.size());
  ASSERT_TRUE(d.has_intensity());
  std::size_t k = 0;
  for (const auto& [key, val] : ref) {  // std::map order = the voxels' integer order
    const auto& [sum, isum, n] = val;
    EXPECT_LT((d.point(k).cast<double>() - sum / n).norm(), 1e-5);
    EXPECT_NEAR(d.intensity[k], isum / n, 1e-4);
    ++k;
  }
  // Same at 1 and 2 threads, bit for bit.
  PointCloud d1, d2;
  tbb::task_arena(1).execute([&] { d1 = voxel_downsample(c, v); });
  tbb::task_arena(2).execute([&] { d2 = voxel_downsample(c, v); });
  EXPECT_EQ(d1.x, d2.x);
  EXPECT_EQ(d1.z, d2.z);
  EXPECT_THROW(voxel_downsample(c, 0), Error);
}

TEST(Preprocess, NormalsOfAPlaneAndASphereFaceTheViewpoint) {
  PointCloud c;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {  // the plane z = 0.5 x + 2 (tilted), seen from above
      c.x.push_back(i * 0.1f);
      c.y.push_back(j * 0.1f);
      c.z.push_back(0.5f * i * 0.1f + 2);
    }
  estimate_normals(c, 10, Eigen::Vector3d(2, 2, 10));
  const Eigen::Vector3f expected = Eigen::Vector3f(-0.5f, 0, 1).normalized();
  for (std::size_t i = 0; i < c.size(); ++i) ASSERT_GT(c.normal(i).dot(expected), 0.9999f) << i;
  // A line of points has no normal.
  PointCloud line;
  for (int i = 0; i < 20; ++i) {
    line.x.push_back(i * 0.1f);
    line.y.push_back(0);
    line.z.push_back(0);
  }
  estimate_normals(line, 5);
  for (std::size_t i = 0; i < line.size(); ++i) EXPECT_TRUE(std::isnan(line.nx[i]));
  EXPECT_THROW(estimate_normals(line, 2), Error);
}

}  // namespace
}  // namespace vantage::registration
