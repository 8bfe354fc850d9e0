// Ground truth for the model tests (hw/surface_distance.hpp): the Embree point query
// equals a brute-force closest point over every triangle, and known distances.
#include <gtest/gtest.h>

#include <random>

#include "tsdf_sim_util.hpp"
#include "vantage/hw/surface_distance.hpp"

namespace vantage::hw {
namespace {

// Distance to a triangle by dense sampling of its barycentric grid (a reference that
// shares nothing with the closed-form region test it checks).
double sampled_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& c) {
  double best = 1e300;
  const int n = 200;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      const Eigen::Vector3d q = a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n);
      best = std::min(best, (q - p).norm());
    }
  return best;
}

TEST(SurfaceDistance, ClosestPointOnOneTriangleMatchesDenseSampling) {
  SceneMesh m;
  const auto o = m.add_object({"t", "t", false, Material::concrete});
  // Float-exact corners: the scene stores float vertices.
  const Eigen::Vector3d a(0, 0, 0), b(2, 0.25, 0.125), c(0.375, 1.5, -0.25);
  m.add_triangle(m.add_vertex(a), m.add_vertex(b), m.add_vertex(c), o);
  const Scene scene(std::move(m));
  const SurfaceDistance sd(scene);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.5, 3);
  for (int k = 0; k < 200; ++k) {  // points over every Voronoi region of the triangle
    const Eigen::Vector3d p(u(rng), u(rng), u(rng) * 0.5);
    const SurfacePoint s = sd.closest(p);
    EXPECT_EQ(s.distance, (closest_point_on_triangle(p, a, b, c) - p).norm());
    // The sampled grid's spacing bounds the reference's error.
    EXPECT_NEAR(s.distance, sampled_distance(p, a, b, c), 0.012) << p.transpose();
    EXPECT_LE(s.distance, sampled_distance(p, a, b, c) + 1e-9);
    EXPECT_NEAR((s.point - p).norm(), s.distance, 1e-12);
  }
}

TEST(SurfaceDistance, EqualsBruteForceOverTheWholeScene) {
  const auto scene = test::box_scene();
  const SurfaceDistance sd(*scene);
  const SceneMesh& m = scene->mesh();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> xy(-10, 10), z(-0.5, 4);
  std::vector<Eigen::Vector3f> pts;
  for (int k = 0; k < 100; ++k) pts.emplace_back(float(xy(rng)), float(xy(rng)), float(z(rng)));
  const std::vector<double> fast = sd.distances(pts);
  for (std::size_t k = 0; k < pts.size(); ++k) {
    // Brute force: the closest point of every triangle.
    const Eigen::Vector3d p = pts[k].cast<double>();
    double best = 1e300;
    std::size_t best_t = 0;
    for (std::size_t i = 0; i < m.triangles.size(); ++i) {
      const auto& t = m.triangles[i];
      const double d = (closest_point_on_triangle(p, m.vertices[t[0]].cast<double>(), m.vertices[t[1]].cast<double>(),
                                                  m.vertices[t[2]].cast<double>()) -
                        p)
                           .norm();
      if (d < best) best = d, best_t = i;
    }
    const SurfacePoint s = sd.closest(p);
    EXPECT_EQ(fast[k], s.distance);
    EXPECT_EQ(s.distance, best) << p.transpose();
    EXPECT_EQ(m.triangle_object[s.triangle], m.triangle_object[best_t]);
  }
}

TEST(SurfaceDistance, KnownDistancesToGroundAndBox) {
  const auto scene = test::box_scene();
  const SurfaceDistance sd(*scene);
  EXPECT_NEAR(sd.distance({10, 10, 0.7}), 0.7, 1e-6);  // over the ground, far from the boxes
  EXPECT_NEAR(sd.distance({10, -10, -0.4}), 0.4, 1e-6);
  EXPECT_NEAR(surface_distance(*scene, {-10, 10, 2.5}), 2.5, 1e-6);
  // Above the top of box a (3 m high, centred at (3.2, 1.1)).
  const SurfacePoint top = sd.closest({3.2, 1.1, 3.25});
  EXPECT_NEAR(top.distance, 0.25, 1e-6);
  EXPECT_EQ(scene->mesh().objects[top.object].id, "a");
  // Beyond max_distance: none.
  EXPECT_TRUE(std::isinf(sd.closest({10, 10, 0.7}, 0.5).distance));
}

TEST(SurfaceDistance, ErrorStatisticsAreWeightedByArea) {
  SceneMesh m;
  const auto o = m.add_object({"g", "g", false, Material::ground});
  add_ground(m, o, {-5, -5}, {5, 5}, 5);
  const Scene scene(std::move(m));
  const SurfaceDistance sd(scene);
  // A big triangle 1 cm above the ground and a tiny one 1 m above it.
  const std::vector<Eigen::Vector3f> v = {{0, 0, 0.01f}, {2, 0, 0.01f}, {0, 2, 0.01f},
                                          {0, 0, 1}, {0.01f, 0, 1}, {0, 0.01f, 1}};
  const std::vector<Eigen::Vector3i> t = {{0, 1, 2}, {3, 4, 5}};
  const SurfaceError area = mesh_surface_error(sd, v, t);
  EXPECT_EQ(area.samples, 2u);
  EXPECT_NEAR(area.mean, 0.01, 1e-4);
  EXPECT_NEAR(area.p95, 0.01, 1e-6);
  EXPECT_NEAR(area.max, 1.0, 1e-6);
  const SurfaceError vert = surface_error(sd, v);
  EXPECT_NEAR(vert.mean, (3 * 0.01 + 3 * 1.0) / 6, 1e-6);
  EXPECT_NEAR(vert.p95, 1.0, 1e-6);
}

}  // namespace
}  // namespace vantage::hw
