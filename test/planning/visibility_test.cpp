// Rotational-sweep visibility against hand-computed shadows and against dense brute
// force (boundary sampled every 5 cm, each sample ray cast with the same constraints).
#include "vantage/planning/visibility.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <numbers>
#include <random>

#include "planning_maps.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::planning {
namespace {

using test::polygon_feature;
using test::rect;

constexpr double kDeg = std::numbers::pi / 180;

ScannerModel unconstrained() {
  ScannerModel m;
  m.min_range = 0;
  m.max_range = 1000;
  m.max_grazing = 90 * kDeg;
  return m;
}

double length_on(const std::vector<EdgePiece>& pieces, std::uint32_t edge) {
  double sum = 0;
  for (const EdgePiece& p : pieces)
    if (p.edge == edge) sum += p.length();
  return sum;
}

std::uint32_t edge_with(const PlanningScene& scene, const Point2& a, const Point2& b) {
  for (std::uint32_t i = 0; i < scene.edges().size(); ++i) {
    const BoundaryEdge& e = scene.edges()[i];
    if (((e.a - a).norm() < 1e-9 && (e.b - b).norm() < 1e-9) ||
        ((e.a - b).norm() < 1e-9 && (e.b - a).norm() < 1e-9))
      return i;
  }
  ADD_FAILURE() << "no such edge";
  return 0;
}

TEST(Visibility, SquareCastsTheHandComputedShadowOnTheWall) {
  SiteMap map;
  map.features.push_back(polygon_feature(FeatureKind::site, rect(0, 0, 20, 10)));
  map.features.push_back(polygon_feature(FeatureKind::obstacle, rect(9, 4, 11, 6)));
  const PlanningScene scene(map, 0.3, 100);
  // From (10, 8) the square's silhouette corners (9, 6) and (11, 6) shadow x in [6, 14]
  // of the bottom wall.
  const auto pieces = scanned_boundary(scene, Point2(10, 8), unconstrained());
  const std::uint32_t bottom = edge_with(scene, Point2(0, 0), Point2(20, 0));
  EXPECT_NEAR(length_on(pieces, bottom), 12.0, 1e-9);
  // The square shows only its top face; the walls are all visible but the bottom one.
  EXPECT_NEAR(length_on(pieces, edge_with(scene, Point2(9, 6), Point2(11, 6))), 2.0, 1e-9);
  EXPECT_NEAR(length_on(pieces, edge_with(scene, Point2(9, 4), Point2(11, 4))), 0.0, 1e-12);
  EXPECT_NEAR(length_on(pieces, edge_with(scene, Point2(20, 0), Point2(20, 10))), 10.0, 1e-9);
  EXPECT_NEAR(total_length(pieces), 2 + 12 + 10 + 20 + 10, 1e-9);
}

TEST(Visibility, SiteOutlineIsAWallOnlyWhenExplicit) {
  SiteMap map;
  map.features.push_back(polygon_feature(FeatureKind::obstacle, rect(0, 0, 2, 2)));
  const PlanningScene generated(map, 0.3, 10);
  EXPECT_EQ(generated.edges().size(), 4u);
  EXPECT_NEAR(generated.boundary_length(), 8.0, 1e-12);
  map.features.push_back(polygon_feature(FeatureKind::site, rect(-5, -5, 7, 7)));
  map.features.back().id = "auto-site";
  EXPECT_EQ(PlanningScene(map, 0.3, 10).edges().size(), 4u);
  map.features.back().id = "yard";
  const PlanningScene walled(map, 0.3, 10);
  EXPECT_NEAR(walled.boundary_length(), 8.0 + 48.0, 1e-12);
  // Keep-outs neither block sight nor count as boundary, but the robot may not stop there.
  map.features.push_back(polygon_feature(FeatureKind::keepout, rect(3, 3, 6, 6)));
  const PlanningScene kept(map, 0.3, 10);
  EXPECT_NEAR(kept.boundary_length(), 56.0, 1e-12);
  EXPECT_FALSE(kept.is_free(Point2(4.5, 4.5)));
  EXPECT_FALSE(kept.is_free(Point2(2.2, 1)));  // within the robot radius of the obstacle
  EXPECT_TRUE(kept.is_free(Point2(-3, -3)));
  EXPECT_TRUE(kept.is_free(Point2(4.5, 6.5)));
  EXPECT_NEAR(length_on(scanned_boundary(kept, Point2(4.5, 6.5), unconstrained()),
                        edge_with(kept, Point2(7, -5), Point2(7, 7))),
              12.0, 1e-9);
}

TEST(Visibility, CrossingEdgesAreSplitSoTheSweepStaysExact) {
  // A building straddling the site wall: the wall and the building's edges cross.
  SiteMap map;
  map.features.push_back(polygon_feature(FeatureKind::site, rect(0, 0, 20, 10)));
  map.features.push_back(polygon_feature(FeatureKind::building, rect(8, 8, 12, 12)));
  const PlanningScene scene(map, 0.3, 100);
  const ScannerModel m = unconstrained();
  for (const Point2& p : {Point2(10, 3), Point2(2, 9), Point2(17, 7)}) {
    const double exact = total_length(scanned_boundary(scene, p, m));
    EXPECT_NEAR(exact, test::brute_force_scanned(scene, p, m, 0.01), 0.002 * exact)
        << p.transpose();
  }
}

TEST(Visibility, RTreeAndAllSegmentsGiveTheSamePieces) {
  const SiteMap map = test::random_map(3);
  const PlanningScene scene(map, 0.3, 100);
  ScannerModel m;
  m.max_range = 12;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> ux(0, 40), uy(0, 30);
  int tested = 0;
  while (tested < 20) {
    const Point2 p(ux(rng), uy(rng));
    if (!scene.is_free(p)) continue;
    ++tested;
    const auto a = scanned_boundary(scene, p, m, SegmentSearch::rtree);
    const auto b = scanned_boundary(scene, p, m, SegmentSearch::all);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].edge, b[i].edge);
      EXPECT_NEAR(a[i].lo, b[i].lo, 1e-9);
      EXPECT_NEAR(a[i].hi, b[i].hi, 1e-9);
    }
  }
}

TEST(Visibility, AgreesWithDenseBruteForceOnRandomMaps) {
  struct Case {
    double min_range, max_range, grazing_deg, fov_deg;
  };
  const Case cases[] = {{0, 1000, 90, 360}, {1, 15, 70, 360}, {2, 25, 60, 200}, {0.5, 20, 80, 120}};
  double worst = 0;
  int compared = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const SiteMap map = test::random_map(seed);
    const PlanningScene scene(map, 0.3, 100);
    std::mt19937_64 rng(seed * 77);
    std::uniform_real_distribution<double> ux(0, 40), uy(0, 30), uh(-180, 180);
    for (const Case& c : cases) {
      ScannerModel m;
      m.min_range = c.min_range;
      m.max_range = c.max_range;
      m.max_grazing = c.grazing_deg * kDeg;
      m.fov = c.fov_deg * kDeg;
      m.heading = uh(rng) * kDeg;
      int tested = 0;
      while (tested < 5) {
        const Point2 p(ux(rng), uy(rng));
        if (!scene.is_free(p)) continue;
        ++tested;
        const double exact = total_length(scanned_boundary(scene, p, m));
        const double brute = test::brute_force_scanned(scene, p, m);
        // 5 cm samples misplace each interval end by up to 2.5 cm: compare where at
        // least 20 m are in view.
        if (brute < 20) continue;
        ++compared;
        const double rel = std::abs(exact - brute) / brute;
        worst = std::max(worst, rel);
        EXPECT_LT(rel, 0.005) << "seed " << seed << " at " << p.transpose() << ": sweep " << exact
                              << " m, brute force " << brute << " m";
      }
    }
  }
  std::printf("%d comparisons, worst relative difference to brute force: %.4f%%\n", compared,
              100 * worst);
  EXPECT_GE(compared, 60);
}

TEST(Visibility, RayDistanceFindsTheNearestWall) {
  SiteMap map;
  map.features.push_back(polygon_feature(FeatureKind::site, rect(0, 0, 20, 10)));
  map.features.push_back(polygon_feature(FeatureKind::obstacle, rect(9, 4, 11, 6)));
  const PlanningScene scene(map, 0.3, 100);
  const VisibilityFan fan = visibility_fan(scene, Point2(10, 8), 100);
  EXPECT_NEAR(ray_distance(scene, fan, Point2(0, -1)), 2.0, 1e-9);
  EXPECT_NEAR(ray_distance(scene, fan, Point2(0, 1)), 2.0, 1e-9);
  EXPECT_NEAR(ray_distance(scene, fan, Point2(1, 0)), 10.0, 1e-9);
  EXPECT_NEAR(ray_distance(scene, fan, Point2(-1, -1)), std::sqrt(2.0) * 8, 1e-9);
}

TEST(Visibility, MapWithNothingToCoverIsBadInput) {
  SiteMap map;
  map.features.push_back(polygon_feature(FeatureKind::keepout, rect(0, 0, 2, 2)));
  try {
    PlanningScene scene(map, 0.3, 10);
    FAIL() << "expected a BadInput error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("nothing to cover"), std::string::npos);
  }
}

}  // namespace
}  // namespace vantage::planning
