// Surface coverage against ground truth (facade_coverage.hpp) and pose errors
// (pose_error.hpp): box buildings with known facade areas, simulated scans, a brute-force
// reference for the spatial hash, and thread-count invariance.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <random>

#include "hw_fixtures.hpp"
#include "vantage/hw/facade_coverage.hpp"
#include "vantage/hw/pose_error.hpp"
#include "vantage/hw/sim_models.hpp"

namespace vantage::hw {
namespace {

constexpr double kDeg = M_PI / 180;

std::shared_ptr<Scene> scene_of(const std::vector<MapFeature>& buildings, SceneDescription d = {}) {
  SiteMap map;
  MapFeature site;
  site.kind = FeatureKind::site;
  site.generated = true;
  site.polygon.outer = {{-60, -60}, {60, -60}, {60, 60}, {-60, 60}};
  map.features.push_back(site);
  for (const auto& b : buildings) map.features.push_back(b);
  return std::make_shared<Scene>(build_scene_mesh(map, d));
}

// A scan from (x, y), 1 m above the ground, at 0.4 deg (10 cm at 15 m: finer than a patch).
ScanResult scan_at(const Scene& scene, double x, double y, Pose* pose = nullptr) {
  Pose T = Pose::Identity();
  T.translation() = Eigen::Vector3d(x, y, scene.ground_height(x, y) + 1.0);
  ScanSettings s;
  s.h_resolution = s.v_resolution = 0.4 * kDeg;
  if (pose) *pose = T;
  return simulate_scan(scene, T, s, 7);
}

PointCloud to_world(const PointCloud& c, const Pose& T, const Eigen::Vector3f& shift = {0, 0, 0}) {
  PointCloud w;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3f p = (T.cast<float>() * c.point(i)) + shift;
    w.x.push_back(p.x());
    w.y.push_back(p.y());
    w.z.push_back(p.z());
  }
  return w;
}

TEST(FacadeCoverage, BoxFacadeIsItsWallsAboveGroundWithoutTheRoof) {
  const auto scene = scene_of({test::building("b", -5, -5, 5, 5, 10)});
  const FacadeCoverage cov(*scene);
  // Four 10 m x 10 m walls; the footing (0.5 m below the flat ground) and the 100 m^2
  // roof are not facade. Rows of 0.25 m align with the ground: 4 x 40 x 40 patches.
  EXPECT_NEAR(cov.facade_area(), 400.0, 1e-3);
  EXPECT_EQ(cov.patch_count(), 6400u);
  EXPECT_EQ(cov.covered_fraction(), 0.0);
  const auto b = cov.by_building();
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].id, "b");
  EXPECT_NEAR(b[0].facade_area, 400.0, 1e-3);
  for (const FacadePatch& p : cov.patches()) {
    EXPECT_NEAR(std::abs(p.normal.z()), 0.0, 1e-6);
    EXPECT_GE(p.centre.z(), 0.0f);
  }
}

TEST(FacadeCoverage, ScansFromFourSidesCoverTheWholeBoxFromOneSideAQuarter) {
  const auto scene = scene_of({test::building("b", -5, -5, 5, 5, 10)});
  FacadeCoverage cov(*scene);
  Pose T;
  const ScanResult east = scan_at(*scene, 20, 0, &T);
  const CoverageUpdate u = cov.add(east.cloud, T);
  EXPECT_EQ(u.points, east.cloud.size());
  EXPECT_GT(u.points_on_facade, 1000u);
  EXPECT_EQ(u.newly_covered, cov.covered_patch_count());
  EXPECT_NEAR(u.newly_covered_area, cov.covered_area(), 1e-9);
  // The east wall (25 %): the north and south walls face away from the scanner, but
  // their patch column at the corner lies within the tolerance of east-wall points
  // (2 x 40 patches of 0.0625 m^2, 1.25 %) and counts, as the definition says.
  EXPECT_GT(cov.covered_fraction(), 0.245);
  EXPECT_LE(cov.covered_fraction(), 0.2625 + 1e-9);
  for (std::size_t k = 0; k < cov.patch_count(); ++k) {
    const FacadePatch& p = cov.patches()[k];
    if (cov.covered(k) && p.normal.x() < 0.5f) {
      EXPECT_GT(p.origin.x(), 4.7f) << "patch " << k;
    }
  }
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{{-20, 0}, {0, 20}, {0, -20}}) {
    const ScanResult r = scan_at(*scene, x, y, &T);
    cov.add(r.cloud, T);
  }
  EXPECT_GT(cov.covered_fraction(), 0.98);
  const PointCloud missing = cov.uncovered_centres();
  EXPECT_EQ(missing.size(), cov.patch_count() - cov.covered_patch_count());
  if (!missing.empty()) {
    EXPECT_TRUE(missing.has_normals());
  }
}

TEST(FacadeCoverage, PointsTenCentimetresOffTheWallDoNotCount) {
  const auto scene = scene_of({test::building("b", -5, -5, 5, 5, 10)});
  Pose T;
  const ScanResult east = scan_at(*scene, 20, 0, &T);
  FacadeCoverage off(*scene), near(*scene), exact(*scene);
  off.add(to_world(east.cloud, T, {0.10f, 0, 0}));
  EXPECT_EQ(off.covered_patch_count(), 0u);
  near.add(to_world(east.cloud, T, {0.04f, 0, 0}));  // within the 5 cm tolerance
  exact.add(to_world(east.cloud, T));                // world points = points + pose
  FacadeCoverage posed(*scene);
  posed.add(east.cloud, T);
  EXPECT_EQ(exact.covered_patch_count(), posed.covered_patch_count());
  EXPECT_GT(near.covered_fraction(), 0.24);
}

TEST(FacadeCoverage, APatchIsNeverCountedTwice) {
  const auto scene = scene_of({test::building("b", -5, -5, 5, 5, 10)});
  FacadeCoverage cov(*scene);
  Pose T;
  const ScanResult east = scan_at(*scene, 20, 0, &T);
  cov.add(east.cloud, T);
  const double area = cov.covered_area();
  const std::size_t count = cov.covered_patch_count();
  const CoverageUpdate again = cov.add(east.cloud, T);
  EXPECT_EQ(again.newly_covered, 0u);
  EXPECT_EQ(again.newly_covered_area, 0.0);
  EXPECT_EQ(cov.covered_area(), area);
  EXPECT_EQ(cov.covered_patch_count(), count);
  EXPECT_LE(cov.covered_area(), cov.facade_area());
  cov.reset();
  EXPECT_EQ(cov.covered_patch_count(), 0u);
  EXPECT_EQ(cov.covered_area(), 0.0);
}

TEST(FacadeCoverage, TouchingBuildingsHaveNoFacadeWhereTheyMeet) {
  // A (10 m tall) and B (6 m) share the wall x = 5: B's side of it is hidden entirely,
  // A's side below B's roof too. A: 3 x 100 + 10 x 4 m^2; B: 2 x 60 + 60 m^2.
  const auto scene = scene_of({test::building("a", -5, -5, 5, 5, 10), test::building("b", 5, -5, 15, 5, 6)});
  const FacadeCoverage cov(*scene);
  EXPECT_NEAR(cov.facade_area(), 520.0, 1e-3);
  const auto b = cov.by_building();
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0].id, "a");
  EXPECT_NEAR(b[0].facade_area, 340.0, 1e-3);
  EXPECT_EQ(b[1].id, "b");
  EXPECT_NEAR(b[1].facade_area, 180.0, 1e-3);
}

TEST(FacadeCoverage, WallBehindAnOverhangSlabIsNotFacade) {
  SceneDescription d;
  OverhangSpec o;
  o.building = "b";
  o.edge = 0;  // the south wall; the slab is 9 m long, 0.5 m thick, from z = 4 m
  o.thickness = 0.5;
  o.height = 4;
  d.overhangs.push_back(o);
  const auto scene = scene_of({test::building("b", -5, -5, 5, 5, 10)}, d);
  const FacadeCoverage cov(*scene);
  EXPECT_NEAR(cov.facade_area(), 400.0 - 9 * 0.5, 1e-3);
}

TEST(FacadeCoverage, UndulatingGroundHidesTheFootings) {
  SceneDescription d;
  d.ground_amplitude = 0.3;
  d.ground_wavelength = 12;
  const auto scene = scene_of({test::building("b", -5, -5, 5, 5, 10)}, d);
  const FacadeCoverage cov(*scene);
  // Reference: the integral of (roof - ground) along the perimeter, 1 mm steps.
  double reference = 0;
  const double step = 1e-3;
  for (double s = step / 2; s < 40; s += step) {
    const int side = static_cast<int>(s / 10);
    const double t = s - 10 * side - 5;
    const double x = side == 0 ? t : side == 1 ? 5 : side == 2 ? -t : -5;
    const double y = side == 0 ? -5 : side == 1 ? t : side == 2 ? 5 : -t;
    reference += (10 - scene->ground_height(x, y)) * step;
  }
  EXPECT_NEAR(cov.facade_area(), reference, 0.002 * reference);
  EXPECT_GT(std::abs(reference - 400), 0.5);  // the ground does change the answer here
}

TEST(FacadeCoverage, SpatialHashAgreesWithBruteForce) {
  const auto scene = scene_of({test::building("a", -5, -5, 5, 5, 10), test::building("b", 5, -5, 15, 5, 6)});
  FacadeCoverage cov(*scene);
  const auto& patches = cov.patches();
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<std::size_t> pick(0, patches.size() - 1);
  std::uniform_real_distribution<float> off(-0.09f, 0.09f), along(-0.3f, 0.3f);
  PointCloud pts;
  for (int i = 0; i < 20000; ++i) {  // points near random patches, some within tolerance
    const FacadePatch& p = patches[pick(rng)];
    const Eigen::Vector3f q = p.origin + off(rng) * p.normal + along(rng) * p.u + along(rng) * p.v();
    pts.x.push_back(q.x());
    pts.y.push_back(q.y());
    pts.z.push_back(q.z());
  }
  cov.add(pts);
  const float tol = 0.05f;
  std::size_t covered = 0;
  for (std::size_t k = 0; k < patches.size(); ++k) {
    const FacadePatch& p = patches[k];
    bool hit = false;
    for (std::size_t i = 0; i < pts.size() && !hit; ++i) {
      const Eigen::Vector3f r = pts.point(i) - p.origin;
      hit = std::abs(p.normal.dot(r)) <= tol && std::abs(p.u.dot(r)) <= p.half_u + tol &&
            std::abs(p.normal.cross(p.u).dot(r)) <= p.half_v + tol;
    }
    ASSERT_EQ(cov.covered(k), hit) << "patch " << k;
    covered += hit;
  }
  EXPECT_GT(covered, 1000u);
}

TEST(FacadeCoverage, SameResultAtOneAndTwoThreads) {
  SceneDescription d;
  d.ground_amplitude = 0.3;
  d.ground_wavelength = 15;
  const auto scene = scene_of({test::building("a", -5, -5, 5, 5, 10), test::building("b", 5, -5, 15, 5, 6)}, d);
  Pose T;
  const ScanResult r = scan_at(*scene, 10, 20, &T);
  auto run = [&](int threads) {
    tbb::task_arena arena(threads);
    return arena.execute([&] {
      auto cov = std::make_unique<FacadeCoverage>(*scene);
      cov->add(r.cloud, T);
      return cov;
    });
  };
  const auto one = run(1), two = run(2);
  ASSERT_EQ(one->patch_count(), two->patch_count());
  EXPECT_EQ(one->facade_area(), two->facade_area());
  EXPECT_EQ(one->covered_area(), two->covered_area());
  EXPECT_GT(one->covered_fraction(), 0.1);
  for (std::size_t k = 0; k < one->patch_count(); ++k) {
    ASSERT_EQ(one->covered(k), two->covered(k));
    ASSERT_EQ(one->patches()[k].area, two->patches()[k].area);
  }
}

TEST(FacadeCoverage, BadConfigNamesTheField) {
  const auto scene = scene_of({test::building("b", -5, -5, 5, 5, 10)});
  auto expect_bad = [&](FacadeCoverageConfig c, const std::string& field) {
    try {
      FacadeCoverage cov(*scene, c);
      FAIL() << "accepted a bad " << field;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput);
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  FacadeCoverageConfig c;
  c.patch_size = 0;
  expect_bad(c, "patch_size");
  c = {};
  c.tolerance = 0.3;
  expect_bad(c, "tolerance");
  c = {};
  c.visibility_samples = 0;
  expect_bad(c, "visibility_samples");
  c = {};
  c.kinds.clear();
  expect_bad(c, "kinds");
  EXPECT_THROW(FacadeCoverage(*scene).covered(1u << 30), Error);
}

TEST(PoseError, TranslationAndRotationOfHandCases) {
  Pose truth = Pose::Identity();
  truth.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  truth.translation() = Eigen::Vector3d(10, 20, 1);
  EXPECT_EQ(pose_error(truth, truth).translation, 0.0);
  EXPECT_NEAR(pose_error(truth, truth).rotation, 0.0, 1e-12);

  Pose moved = truth;
  moved.translation() += Eigen::Vector3d(0.3, -0.4, 0);
  EXPECT_NEAR(pose_error(truth, moved).translation, 0.5, 1e-12);
  EXPECT_NEAR(pose_error(truth, moved).rotation, 0.0, 1e-12);

  const Eigen::Matrix3d turn = Eigen::AngleAxisd(2 * kDeg, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  Pose right = truth, left = truth;
  right.linear() = truth.linear() * turn;
  left.linear() = turn * truth.linear();  // turned in the world frame: the same angle
  EXPECT_NEAR(pose_error(truth, right).rotation_deg(), 2.0, 1e-9);
  EXPECT_NEAR(pose_error(truth, left).rotation_deg(), 2.0, 1e-9);
  EXPECT_NEAR(pose_error(truth, right).translation, 0.0, 1e-12);

  Pose tiny = truth;  // 1e-8 rad: acos((trace - 1) / 2) would return 0 or 1.5e-8 here
  tiny.linear() = truth.linear() * Eigen::AngleAxisd(1e-8, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(pose_error(truth, tiny).rotation, 1e-8, 1e-12);
}

TEST(PoseError, SummaryIsMeanNearestRankP95AndMax) {
  std::vector<PoseError> errors;
  for (int i = 20; i >= 1; --i) errors.push_back({0.1 * i, 0.01 * i});
  const PoseErrorStats s = summarize_pose_errors(errors);
  EXPECT_EQ(s.count, 20u);
  EXPECT_NEAR(s.mean_translation, 1.05, 1e-12);
  EXPECT_NEAR(s.p95_translation, 1.9, 1e-12);  // the 19th of 20
  EXPECT_NEAR(s.max_translation, 2.0, 1e-12);
  EXPECT_NEAR(s.mean_rotation, 0.105, 1e-12);
  EXPECT_NEAR(s.p95_rotation, 0.19, 1e-12);
  EXPECT_NEAR(s.max_rotation, 0.2, 1e-12);
  const PoseErrorStats none = summarize_pose_errors({});
  EXPECT_EQ(none.count, 0u);
  EXPECT_EQ(none.max_translation, 0.0);
  EXPECT_NEAR(nearest_rank_percentile({5.0}, 0.95), 5.0, 0);
}

}  // namespace
}  // namespace vantage::hw
