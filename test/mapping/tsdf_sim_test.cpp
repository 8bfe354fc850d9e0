// The model of simulated scans (issue 7: "the mesh lies within 2 cm (mean) of the
// scene's true surfaces at 1 cm range noise"), measured with the scene's exact
// surface distance (hw/surface_distance.hpp).
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <iostream>
#include <unordered_set>

#include "tsdf_sim_util.hpp"
#include "vantage/hw/surface_distance.hpp"
#include "vantage/mapping/tsdf.hpp"

namespace vantage::mapping {
namespace {

struct WorldScan {
  PointCloud points;  // world frame
  Eigen::Vector3d origin;
};

std::vector<WorldScan> simulate(const hw::Scene& scene, double noise) {
  std::vector<WorldScan> out;
  std::uint64_t seed = 11;
  for (const Pose& T : test::box_scene_poses()) {
    const hw::ScanResult r = hw::simulate_scan(scene, T, test::coarse_scan(noise), seed++);
    WorldScan w;
    w.origin = T.translation();
    for (std::size_t i = 0; i < r.cloud.size(); ++i) {
      const Eigen::Vector3f p = (T * r.cloud.point(i).cast<double>()).cast<float>();
      w.points.x.push_back(p.x());
      w.points.y.push_back(p.y());
      w.points.z.push_back(p.z());
    }
    out.push_back(std::move(w));
  }
  return out;
}

TEST(TsdfSimulated, MeshLiesWithin2cmOfTheTrueSurfacesAt1cmNoise) {
  const auto scene = test::box_scene();
  const auto scans = simulate(*scene, 0.01);
  TsdfVolume v(TsdfConfig{.voxel_size = 0.05});
  std::size_t points = 0;
  for (const WorldScan& s : scans) {
    v.integrate(s.points, s.origin);
    points += s.points.size();
  }
  ASSERT_GT(points, 200000u);
  const Mesh mesh = v.extract_mesh();
  ASSERT_GT(mesh.triangles.size(), 20000u);
  const hw::SurfaceDistance truth(*scene);
  const hw::SurfaceError per_vertex = hw::surface_error(truth, mesh.vertices);
  const hw::SurfaceError per_area = hw::mesh_surface_error(truth, mesh.vertices, mesh.triangles);
  EXPECT_LT(per_vertex.mean, 0.02);
  EXPECT_LT(per_area.mean, 0.02);
  EXPECT_LT(per_area.p95, 0.04);
  // The raw points, for scale: the merge averages the noise out.
  const hw::SurfaceError raw = hw::surface_error(truth, [&] {
    std::vector<Eigen::Vector3f> p;
    for (std::size_t i = 0; i < scans[0].points.size(); i += 7) p.push_back(scans[0].points.point(i));
    return p;
  }());
  EXPECT_LT(per_area.mean, raw.mean);
  std::cout << "mesh error: vertices mean " << per_vertex.mean << " p95 " << per_vertex.p95 << "; area mean "
            << per_area.mean << " p95 " << per_area.p95 << " max " << per_area.max << "; raw points mean "
            << raw.mean << "; " << mesh.triangles.size() << " triangles, " << mesh.area() << " m2\n";

  // Complete where the scans are dense: nearly every point within 6 m of its scanner has
  // a mesh vertex within 2 voxels.
  std::unordered_set<std::int64_t> cells;
  auto key = [](const Index3& c) {
    return (std::int64_t(c.x() + 100000) << 40) ^ (std::int64_t(c.y() + 100000) << 20) ^ std::int64_t(c.z() + 100000);
  };
  for (const auto& p : mesh.vertices) cells.insert(key(v.index_of(p.cast<double>())));
  std::size_t near = 0, covered = 0;
  for (const WorldScan& s : scans)
    for (std::size_t i = 0; i < s.points.size(); i += 13) {
      const Eigen::Vector3d p = s.points.point(i).cast<double>();
      if ((p - s.origin).norm() > 6) continue;
      ++near;
      const Index3 c = v.index_of(p);
      bool hit = false;
      for (int dz = -2; dz <= 2 && !hit; ++dz)
        for (int dy = -2; dy <= 2 && !hit; ++dy)
          for (int dx = -2; dx <= 2 && !hit; ++dx) hit = cells.count(key(c + Index3(dx, dy, dz))) > 0;
      covered += hit;
    }
  ASSERT_GT(near, 1000u);
  EXPECT_GT(double(covered) / near, 0.97);
}

TEST(TsdfSimulated, SameVolumeAndMeshAtOneAndTwoThreads) {
  const auto scene = test::box_scene();
  const auto scans = simulate(*scene, 0.01);
  TsdfVolume one(TsdfConfig{.voxel_size = 0.1}), two(TsdfConfig{.voxel_size = 0.1});
  Mesh m1, m2;
  tbb::task_arena(1).execute([&] {
    for (const WorldScan& s : scans) one.integrate(s.points, s.origin);
    m1 = one.extract_mesh();
  });
  tbb::task_arena(2).execute([&] {
    for (const WorldScan& s : scans) two.integrate(s.points, s.origin);
    m2 = two.extract_mesh();
  });
  EXPECT_TRUE(one == two);
  EXPECT_EQ(m1.vertices, m2.vertices);
  EXPECT_EQ(m1.triangles, m2.triangles);
}

}  // namespace
}  // namespace vantage::mapping
