// The TSDF (Curless & Levoy 1996) of analytic scenes: its zero crossing lies on the true
// surface, the mesh of its zero set too, and the result is bit-identical at any thread
// count and equal to the serial reference.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <Eigen/Geometry>
#include <cmath>

#include "tsdf_test_util.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/mapping/tsdf.hpp"

namespace vantage::mapping {
namespace {

using test::analytic_scan;

// The zero crossing of the distance field along the vertical through (x, y), by linear
// interpolation between the two observed voxels around the sign change; NaN if none.
double zero_crossing_z(const TsdfVolume& v, double x, double y, int k0, int k1) {
  const Index3 base = v.index_of({x, y, 0});
  for (int k = k0; k < k1; ++k) {
    const TsdfVoxel a = v.voxel({base.x(), base.y(), k}), b = v.voxel({base.x(), base.y(), k + 1});
    if (a.weight > 0 && b.weight > 0 && a.distance < 0 && b.distance >= 0) {
      const double za = v.center_of({base.x(), base.y(), k}).z();
      return za + v.voxel_size() * a.distance / (a.distance - b.distance);
    }
  }
  return std::nan("");
}

TEST(TsdfVolume, ZeroCrossingOfAPlaneScanIsAtThePlane) {
  const test::Plane plane{0.013};
  const Eigen::Vector3d o(0.31, -0.22, 1.6);
  TsdfVolume v(TsdfConfig{.voxel_size = 0.05});
  const TsdfStats st = v.integrate(analytic_scan(plane, o, 0.5, -89, -30), o);
  EXPECT_GT(st.points, 10000u);
  EXPECT_EQ(st.skipped, 0u);
  EXPECT_GT(st.updated_voxels, 0u);
  int checked = 0;
  for (double x = -1.0; x <= 1.0; x += 0.1)
    for (double y = -1.0; y <= 1.0; y += 0.1) {
      const double z = zero_crossing_z(v, x + 0.31, y - 0.22, -10, 10);
      ASSERT_FALSE(std::isnan(z)) << x << " " << y;
      EXPECT_NEAR(z, plane.z, 0.004) << x << " " << y;
      ++checked;
    }
  EXPECT_EQ(checked, 21 * 21);
  // The band reaches T = 4 voxels on both sides, and nothing else is touched.
  const TsdfVoxel far_above = v.voxel(v.index_of({0.31, -0.22, 0.5}));
  EXPECT_EQ(far_above.weight, 0.0f);
  const TsdfVoxel in_front = v.voxel(v.index_of({0.31, -0.22, 0.013 + 0.1}));
  EXPECT_GT(in_front.weight, 0.0f);
  EXPECT_NEAR(in_front.distance, 0.1, 0.03);
}

TEST(TsdfVolume, MeshOfASphereSeenFromAroundLiesOnTheSphere) {
  const test::Sphere sphere{{0.02, -0.01, 0.03}, 1.0};
  TsdfVolume v(TsdfConfig{.voxel_size = 0.04});
  for (const Eigen::Vector3d& o : {Eigen::Vector3d(3, 0.2, 0.5), Eigen::Vector3d(-3, -0.1, 0.4),
                                  Eigen::Vector3d(0.1, 3, -0.5), Eigen::Vector3d(0.2, -3, -0.3),
                                  Eigen::Vector3d(0, 0.1, 3.2), Eigen::Vector3d(0.1, 0, -3.1)})
    v.integrate(analytic_scan(sphere, o, 0.4, -90, 90, 1e9, 0.003, 7), o);
  const Mesh mesh = v.extract_mesh();
  ASSERT_GT(mesh.triangles.size(), 5000u);
  double sum = 0, worst = 0;
  for (const Eigen::Vector3f& p : mesh.vertices) {
    const double e = std::abs((p.cast<double>() - sphere.c).norm() - sphere.r);
    sum += e;
    worst = std::max(worst, e);
  }
  EXPECT_LT(sum / mesh.vertices.size(), 0.002);
  EXPECT_LT(worst, 0.015);
  // Closed and complete: the area is that of the sphere, within the polygonisation's loss.
  EXPECT_NEAR(mesh.area(), 4 * M_PI, 0.03 * 4 * M_PI);
  // Triangles face outwards (towards the scanners' free space).
  std::size_t outward = 0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3f a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    if ((b - a).cross(c - a).dot(a - sphere.c.cast<float>()) > 0) ++outward;
  }
  EXPECT_EQ(outward, mesh.triangles.size());
}

TEST(TsdfVolume, OneSidedPlaneGivesOneSheetWithoutAFalseBackSurface) {
  const test::Plane plane{0.0};
  const Eigen::Vector3d o(0, 0, 1.2);
  TsdfVolume v(TsdfConfig{.voxel_size = 0.05});
  v.integrate(analytic_scan(plane, o, 0.5, -89, -35), o);
  const Mesh mesh = v.extract_mesh();
  ASSERT_GT(mesh.triangles.size(), 1000u);
  for (const Eigen::Vector3f& p : mesh.vertices) ASSERT_NEAR(p.z(), 0.0, 0.005);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3f a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    ASSERT_GT((b - a).cross(c - a).z(), 0.0f);  // facing up, to the scanner
  }
}

TEST(TsdfVolume, MinWeightCarvesLowConfidenceSurface) {
  const test::Plane plane{0.0};
  const Eigen::Vector3d o(0, 0, 1.2);
  TsdfVolume v(TsdfConfig{.voxel_size = 0.05});
  v.integrate(analytic_scan(plane, o, 0.5, -89, -10), o);
  const Mesh all = v.extract_mesh(MeshConfig{.min_weight = 0});
  const Mesh confident = v.extract_mesh(MeshConfig{.min_weight = 1.0});
  ASSERT_GT(confident.triangles.size(), 100u);
  EXPECT_LT(confident.area(), 0.8 * all.area());
  // What is carved is the far, grazing part: what remains is near the scanner.
  double far_all = 0, far_confident = 0;
  for (const auto& p : all.vertices) far_all = std::max<double>(far_all, p.head<2>().norm());
  for (const auto& p : confident.vertices) far_confident = std::max<double>(far_confident, p.head<2>().norm());
  EXPECT_LT(far_confident, far_all);
}

TEST(TsdfVolume, GapFillingClosesHolesBetweenSparseRaysWithoutError) {
  // 2.5 degree steps: rays 5-15 cm apart on the plane, sparser than the 4 cm voxels.
  const test::Plane plane{0.011};
  const Eigen::Vector3d o(0.1, 0.05, 1.5);
  TsdfVolume v(TsdfConfig{.voxel_size = 0.04});
  v.integrate(analytic_scan(plane, o, 2.5, -85, -40, 1e9, 0.002), o);
  const Mesh holes = v.extract_mesh(MeshConfig{.fill_passes = 0});
  const Mesh filled = v.extract_mesh();
  EXPECT_GT(filled.area(), 1.5 * holes.area());
  ASSERT_GT(filled.triangles.size(), 500u);
  double sum = 0;
  for (const Eigen::Vector3f& p : filled.vertices) sum += std::abs(p.z() - plane.z);
  EXPECT_LT(sum / filled.vertices.size(), 0.003);
  // Filling works on a copy: the volume is unchanged, and no false back surface appears.
  EXPECT_EQ(v.extract_mesh(MeshConfig{.fill_passes = 0}).triangles, holes.triangles);
  for (const Eigen::Vector3f& p : filled.vertices) ASSERT_GT(p.z(), plane.z - 0.03);
}

TEST(TsdfVolume, IdenticalAtAnyThreadCountAndEqualToSerial) {
  const test::Sphere sphere{{0.1, 0.0, 0.0}, 0.8};
  const Eigen::Vector3d o1(2.5, 0.3, 0.4), o2(-0.2, -2.6, 0.1);
  const PointCloud s1 = analytic_scan(sphere, o1, 0.5, -60, 60, 1e9, 0.005, 3);
  const PointCloud s2 = analytic_scan(sphere, o2, 0.5, -60, 60, 1e9, 0.005, 4);
  // Small batches too: their boundaries must not depend on the threads either.
  const TsdfConfig cfg{.voxel_size = 0.04, .grain = 64, .batch = 5000};
  TsdfVolume serial(cfg);
  serial.integrate_serial(s1, o1);
  serial.integrate_serial(s2, o2);
  const Mesh ref = serial.extract_mesh();
  ASSERT_GT(ref.triangles.size(), 1000u);
  for (int threads : {1, 2, 3, 4}) {
    tbb::task_arena arena(threads);
    TsdfVolume v(cfg);
    Mesh m;
    arena.execute([&] {
      v.integrate(s1, o1);
      v.integrate(s2, o2);
      m = v.extract_mesh();
    });
    EXPECT_TRUE(v == serial) << threads << " threads";
    EXPECT_EQ(m.vertices, ref.vertices) << threads << " threads";
    EXPECT_EQ(m.triangles, ref.triangles) << threads << " threads";
  }
}

TEST(TsdfVolume, IncrementalChunksMatchOneCallUpToRounding) {
  const test::Sphere sphere{{0, 0, 0}, 0.7};
  const Eigen::Vector3d o(2, 0.5, 0.3);
  const PointCloud scan = analytic_scan(sphere, o, 0.5, -60, 60);
  TsdfVolume whole(TsdfConfig{.voxel_size = 0.05, .angle_weight = false, .plane_distance = false});
  whole.integrate(scan, o);
  TsdfVolume chunked(TsdfConfig{.voxel_size = 0.05, .angle_weight = false, .plane_distance = false});
  const std::size_t half = scan.size() / 2;
  PointCloud a, b;
  a.append(scan, 0, half);
  b.append(scan, half, scan.size());
  chunked.integrate(a, o);
  chunked.integrate(b, o);
  EXPECT_EQ(chunked.voxel_count(), whole.voxel_count());
  double worst_d = 0, worst_w = 0;
  whole.for_each([&](const Index3& ijk, const TsdfVoxel& w) {
    const TsdfVoxel c = chunked.voxel(ijk);
    worst_d = std::max(worst_d, std::abs(double(c.distance) - w.distance));
    worst_w = std::max(worst_w, std::abs(double(c.weight) - w.weight) / w.weight);
  });
  EXPECT_LT(worst_d, 1e-6);
  EXPECT_LT(worst_w, 1e-6);
  // Batches inside one call likewise (normals are estimated over the whole call).
  TsdfVolume batched(TsdfConfig{.voxel_size = 0.05, .batch = 1000});
  TsdfVolume one(TsdfConfig{.voxel_size = 0.05});
  batched.integrate(scan, o);
  one.integrate(scan, o);
  ASSERT_EQ(batched.voxel_count(), one.voxel_count());
  worst_d = 0;
  one.for_each([&](const Index3& ijk, const TsdfVoxel& w) {
    worst_d = std::max(worst_d, std::abs(double(batched.voxel(ijk).distance) - w.distance));
  });
  EXPECT_LT(worst_d, 1e-6);
}

TEST(TsdfVolume, SkipsNonFiniteAndOutOfRangePoints) {
  PointCloud pc;
  for (float x : {1.0f, NAN, 5.0f, 0.1f}) {
    pc.x.push_back(x);
    pc.y.push_back(0);
    pc.z.push_back(0);
  }
  TsdfVolume v(TsdfConfig{.min_range = 0.5, .max_range = 4});
  const TsdfStats st = v.integrate(pc, Eigen::Vector3d::Zero());
  EXPECT_EQ(st.points, 1u);
  EXPECT_EQ(st.skipped, 3u);
  EXPECT_THROW(v.integrate(pc, Eigen::Vector3d(NAN, 0, 0)), Error);
}

TEST(TsdfVolume, CancelledIntegrationLeavesTheVolumeUnchanged) {
  const test::Plane plane{0.0};
  const Eigen::Vector3d o(0, 0, 1);
  TsdfVolume v;
  try {
    v.integrate(analytic_scan(plane, o, 1, -89, -30), o, [] { return true; });
    FAIL() << "no Cancelled error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Cancelled);
  }
  EXPECT_EQ(v.voxel_count(), 0u);
}

void expect_bad(const TsdfConfig& c, const std::string& field) {
  try {
    c.validate();
    FAIL() << "accepted bad " << field;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(TsdfVolume, ConfigValidationNamesTheField) {
  EXPECT_NO_THROW(TsdfConfig{}.validate());
  expect_bad(TsdfConfig{.voxel_size = 0}, "voxel_size");
  expect_bad(TsdfConfig{.voxel_size = INFINITY}, "voxel_size");
  expect_bad(TsdfConfig{.truncation = 0.5}, "truncation");
  expect_bad(TsdfConfig{.range_reference = -1}, "range_reference");
  expect_bad(TsdfConfig{.normal_cell = 0}, "normal_cell");
  expect_bad(TsdfConfig{.unknown_normal_weight = 2}, "unknown_normal_weight");
  expect_bad(TsdfConfig{.min_range = 5, .max_range = 2}, "max_range");
  expect_bad(TsdfConfig{.grain = 0}, "grain");
  expect_bad(TsdfConfig{.batch = 0}, "batch");
  EXPECT_THROW(TsdfVolume(TsdfConfig{.voxel_size = -1}), Error);
  EXPECT_THROW(MeshConfig{.min_weight = -1}.validate(), Error);
  EXPECT_THROW(MeshConfig{.adaptivity = 2}.validate(), Error);
  EXPECT_THROW(MeshConfig{.fill_passes = -1}.validate(), Error);
}

TEST(EstimateNormals, PlaneNormalsFaceTheScanner) {
  const test::Plane plane{0.2};
  const Eigen::Vector3d o(0, 0, 1.5);
  const PointCloud pc = analytic_scan(plane, o, 0.5, -89, -40, 1e9, 0.002);
  const auto normals = estimate_normals(pc, o, 0.1);
  ASSERT_EQ(normals.size(), pc.size());
  std::size_t good = 0;
  for (const auto& n : normals)
    if (n.z() > 0.99f) ++good;
  EXPECT_GT(good, 0.98 * pc.size());
}

TEST(VoxelDownsampler, OnePointPerVoxelAtTheCentroid) {
  PointCloud pc;
  auto add = [&](float x, float y, float z) {
    pc.x.push_back(x);
    pc.y.push_back(y);
    pc.z.push_back(z);
  };
  add(0.1f, 0.1f, 0.1f);
  add(0.3f, 0.1f, 0.1f);
  add(1.5f, 0.5f, 0.5f);
  add(-0.5f, 0.5f, 0.5f);
  add(NAN, 0, 0);
  VoxelDownsampler ds(1.0);
  ds.add(pc);
  ASSERT_EQ(ds.size(), 3u);
  const PointCloud out = ds.cloud();
  ASSERT_EQ(out.size(), 3u);
  // Sorted by (z, y, x): x = -1 cell, 0 cell, 1 cell.
  EXPECT_NEAR(out.x[0], -0.5, 1e-6);
  EXPECT_NEAR(out.x[1], 0.2, 1e-6);
  EXPECT_NEAR(out.y[1], 0.1, 1e-6);
  EXPECT_NEAR(out.x[2], 1.5, 1e-6);
  EXPECT_THROW(VoxelDownsampler(0), Error);
}

}  // namespace
}  // namespace vantage::mapping
