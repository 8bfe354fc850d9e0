#include <gtest/gtest.h>

#include <cmath>

#include "vantage/hw/scene.hpp"

namespace vantage::hw {
namespace {

Ray ray(Eigen::Vector3f o, Eigen::Vector3f d) {
  Ray r;
  r.origin = o;
  r.direction = d.normalized();
  return r;
}

TEST(RayCast, BoxFacesGiveExactRanges) {
  SceneMesh m;
  add_box(m, m.add_object({"box", "b", false, Material::concrete}), {10, 0, 0}, {2, 4, 6});
  Scene scene(std::move(m));
  const Hit front = scene.intersect(ray({0, 0, 0}, {1, 0, 0}));
  ASSERT_TRUE(front.hit());
  EXPECT_NEAR(front.t, 9.0f, 1e-5f);
  EXPECT_NEAR(front.normal.x(), -1.0f, 1e-6f);
  const Hit top = scene.intersect(ray({10, 0.5f, 20}, {0, 0, -1}));
  EXPECT_NEAR(top.t, 17.0f, 1e-5f);
  EXPECT_NEAR(top.normal.z(), 1.0f, 1e-6f);
  // Slanted ray to the face x = 9: t = 9 / cos(angle).
  const Hit slant = scene.intersect(ray({0, 0, 0}, {9, 1.5f, 0}));
  EXPECT_NEAR(slant.t, std::hypot(9.0f, 1.5f), 1e-4f);
  EXPECT_FALSE(scene.intersect(ray({0, 0, 0}, {-1, 0, 0})).hit());
}

TEST(RayCast, CylinderRangeMatchesAnalyticCircle) {
  SceneMesh m;
  const int segments = 256;
  add_cylinder(m, m.add_object({"tree", "t", false, Material::bark}), {5, 0, -1}, 1.0, 4, segments);
  Scene scene(std::move(m));
  // Towards the axis the polygon's apothem cos(pi/n) bounds the error.
  const float apothem = static_cast<float>(std::cos(M_PI / segments));
  for (float y : {0.0f, 0.3f, -0.6f}) {
    const Hit h = scene.intersect(ray({0, y, 1}, {1, 0, 0}));
    ASSERT_TRUE(h.hit());
    const float exact = 5.0f - std::sqrt(1.0f - y * y);
    EXPECT_NEAR(h.t, exact, 1.0f - apothem + 2e-3f) << "y = " << y;
  }
  EXPECT_FALSE(scene.intersect(ray({0, 1.2f, 1}, {1, 0, 0})).hit());
}

TEST(RayCast, PacketsAndParallelAgreeWithSingleRays) {
  SceneMesh m;
  add_box(m, m.add_object({"box", "b", false, Material::concrete}), {0, 0, 0}, {10, 10, 10});
  add_ellipsoid(m, m.add_object({"tree", "c", false, Material::foliage}), {0, 0, 8}, {3, 3, 2});
  Scene scene(std::move(m));
  std::vector<Ray> rays;
  for (int i = 0; i < 1000; ++i) {
    const double a = 0.0063 * i, e = -0.5 + 0.001 * i;
    rays.push_back(ray({0, 0, 20}, Eigen::Vector3f(std::cos(a) * std::cos(e), std::sin(a) * std::cos(e), -1)));
  }
  std::vector<Hit> hits;
  scene.intersect_all(rays, hits);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const Hit one = scene.intersect(rays[i]);
    ASSERT_EQ(one.hit(), hits[i].hit()) << i;
    if (one.hit()) {
      EXPECT_NEAR(one.t, hits[i].t, 1e-4f) << i;
      EXPECT_EQ(one.object, hits[i].object) << i;
    }
  }
}

TEST(RayCast, CountsWallsCrossed) {
  SceneMesh m;
  add_box(m, m.add_object({"building", "a", true, Material::facade}), {10, 0, 5}, {4, 20, 10});
  add_box(m, m.add_object({"building", "b", true, Material::facade}), {20, 0, 5}, {4, 20, 10});
  Scene scene(std::move(m));
  EXPECT_EQ(scene.count_crossings({0, 0, 2}, {30, 0, 2}), 4);
  EXPECT_EQ(scene.count_crossings({0, 0, 2}, {15, 0, 2}), 2);
  EXPECT_EQ(scene.count_crossings({0, 0, 2}, {0, 10, 2}), 0);
}

TEST(Triangulate, PolygonWithHoleKeepsItsArea) {
  Polygon2 p;
  p.outer = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  p.holes.push_back({{3, 3}, {3, 7}, {7, 7}, {7, 3}});  // clockwise
  const auto tris = triangulate(p);
  std::vector<Point2> pts(p.outer.begin(), p.outer.end());
  pts.insert(pts.end(), p.holes[0].begin(), p.holes[0].end());
  double sum = 0;
  for (const auto& t : tris) {
    const Point2 a = pts[t[0]], b = pts[t[1]], c = pts[t[2]];
    const double area = 0.5 * ((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
    EXPECT_GT(area, 0);
    sum += area;
  }
  EXPECT_NEAR(sum, 100.0 - 16.0, 1e-9);
}

TEST(Triangulate, ConcaveLShape) {
  Polygon2 p;
  p.outer = {{0, 0}, {10, 0}, {10, 4}, {4, 4}, {4, 10}, {0, 10}};
  double sum = 0;
  for (const auto& t : triangulate(p)) {
    const Point2 a = p.outer[t[0]], b = p.outer[t[1]], c = p.outer[t[2]];
    sum += 0.5 * ((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
  }
  EXPECT_NEAR(sum, 64.0, 1e-9);
}

}  // namespace
}  // namespace vantage::hw
