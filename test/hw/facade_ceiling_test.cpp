// The facade coverage ceiling (facade_ceiling.hpp): a closed courtyard no reachable
// position sees into, the scanner's limits, and a brute-force reference (every patch
// against every usable position, no buckets, no hints) on a street of buildings.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>

#include "hw_fixtures.hpp"
#include "vantage/hw/facade_ceiling.hpp"

namespace vantage::hw {
namespace {

constexpr double kDeg = M_PI / 180;

/// Outside every footprint (grown by `margin`), inside the site square.
std::function<bool(double, double)> outside(const std::vector<MapFeature>& buildings, double margin, double extent) {
  return [=](double x, double y) {
    if (std::abs(x) > extent - margin || std::abs(y) > extent - margin) return false;
    for (const auto& b : buildings) {
      double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
      for (const auto& p : b.polygon.outer) {
        x0 = std::min(x0, p.x()), y0 = std::min(y0, p.y()), x1 = std::max(x1, p.x()), y1 = std::max(y1, p.y());
      }
      if (x > x0 - margin && x < x1 + margin && y > y0 - margin && y < y1 + margin) return false;
    }
    return true;
  };
}

Eigen::AlignedBox2d square(double e) { return Eigen::AlignedBox2d(Eigen::Vector2d(-e, -e), Eigen::Vector2d(e, e)); }

TEST(FacadeCeiling, AClosedCourtyardIsBeyondTheCeiling) {
  // A 30 m x 30 m block, 10 m high, round a 10 m x 10 m courtyard: its 400 m^2 of inner
  // walls cannot be seen from the street (a ray over the roof only rises), the 1200 m^2
  // outside can.
  MapFeature block = test::building("block", -15, -15, 15, 15, 10);
  block.polygon.holes.push_back({{-5, -5}, {-5, 5}, {5, 5}, {5, -5}});
  const auto scene = test::scene_with({block}, 60);
  const FacadeCoverage cov(*scene);
  ASSERT_NEAR(cov.facade_area(), 1600.0, 1.0);
  ScanSettings scan;
  scan.max_range = 80;
  const CeilingResult r = facade_ceiling(*scene, cov.patches(), square(60), outside({block}, 1.2, 60), scan);
  EXPECT_NEAR(r.capturable_area, 1200.0, 1.0);
  EXPECT_NEAR(r.ceiling, 0.75, 0.001);
  EXPECT_TRUE(r.converged);
  ASSERT_GE(r.levels.size(), 2u);
  EXPECT_LT(r.levels.back().spacing, r.levels.front().spacing);
  for (std::size_t k = 0; k < cov.patches().size(); ++k) {
    const auto& c = cov.patches()[k].centre;
    const bool inner = std::abs(c.x()) < 5.5 && std::abs(c.y()) < 5.5;
    EXPECT_EQ(r.capturable[k] != 0, !inner) << "patch " << k << " at " << c.transpose();
  }
}

TEST(FacadeCeiling, TheScannersLimitsBoundWhatIsCapturable) {
  // A 40 m tower: from at least 1.2 m away and 1 m up, 60 deg of elevation reaches the
  // whole wall only from far enough; with a 10 m range the top stays out of reach.
  const std::vector<MapFeature> tower{test::building("tower", -5, -5, 5, 5, 40)};
  const auto scene = test::scene_with(tower, 60);
  const FacadeCoverage cov(*scene);
  ScanSettings scan;
  scan.max_range = 80;
  const CeilingResult far = facade_ceiling(*scene, cov.patches(), square(60), outside(tower, 1.2, 60), scan);
  EXPECT_GT(far.ceiling, 0.999);
  scan.max_range = 10;
  const CeilingResult near = facade_ceiling(*scene, cov.patches(), square(60), outside(tower, 1.2, 60), scan);
  // Within 10 m of a scanner 1 m up: at most 11 m of the 40 m wall.
  EXPECT_LT(near.ceiling, 11.0 / 40.0 + 0.01);
  EXPECT_GT(near.ceiling, 0.15);
  for (std::size_t k = 0; k < cov.patches().size(); ++k)
    if (near.capturable[k]) {
      EXPECT_LT(cov.patches()[k].centre.z(), 11.0f);
    }
  // Nowhere to stand: nothing is capturable.
  const CeilingResult none = facade_ceiling(*scene, cov.patches(), square(60), [](double, double) { return false; }, scan);
  EXPECT_EQ(none.ceiling, 0.0);
  EXPECT_EQ(none.levels.front().positions, 0u);
}

/// The reference: every patch against every usable position of the finest grid.
std::vector<std::uint8_t> brute_force(const Scene& scene, const std::vector<FacadePatch>& patches,
                                      const Eigen::AlignedBox2d& bounds, const std::function<bool(double, double)>& ok,
                                      const ScanSettings& scan, const CeilingConfig& cfg, double spacing) {
  std::vector<Eigen::Vector3f> positions;
  const int n = static_cast<int>(std::floor(bounds.sizes().maxCoeff() / spacing));
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = bounds.min().x() + i * spacing, y = bounds.min().y() + j * spacing;
      if (x > bounds.max().x() || y > bounds.max().y()) continue;
      if (!ok(x, y)) continue;
      const double g = scene.ground_height(x, y);
      bool free = true;
      for (int k = 0; k < 8 && free; ++k) {
        Ray r;
        r.origin = Eigen::Vector3f(float(x), float(y), float(g + cfg.body_height));
        r.direction = Eigen::Vector3f(float(std::cos(k * M_PI / 4)), float(std::sin(k * M_PI / 4)), 0);
        r.tfar = float(cfg.body_radius);
        free = !scene.occluded(r);
      }
      if (free) positions.emplace_back(float(x), float(y), float(g + cfg.scanner_height));
    }
  std::vector<std::uint8_t> out(patches.size(), 0);
  for (std::size_t k = 0; k < patches.size(); ++k) {
    const Eigen::Vector3f c = patches[k].centre + patches[k].normal * float(cfg.sample_offset);
    for (const auto& o : positions) {
      const Eigen::Vector3f d = c - o;
      const double r = d.norm();
      if (r < scan.min_range || r > scan.max_range) continue;
      const double elevation = std::asin(d.z() / r);
      if (elevation < scan.v_min || elevation > scan.v_max) continue;
      if (std::acos(std::clamp(-d.dot(patches[k].normal) / r, -1.0, 1.0)) > scan.max_grazing) continue;
      Ray ray;
      ray.origin = o;
      ray.direction = d;
      ray.tfar = 1.0f;
      if (!scene.occluded(ray)) {
        out[k] = 1;
        break;
      }
    }
  }
  return out;
}

TEST(FacadeCeiling, MatchesBruteForceOnAStreetAtAnyThreadCount) {
  // Buildings of different heights along a street, a yard closed by a wall, a low shed.
  const std::vector<MapFeature> buildings{
      test::building("a", -30, 5, -10, 15, 12), test::building("b", -8, 5, 2, 12, 20),
      test::building("c", 4, 5, 24, 18, 8),     test::building("d", -25, -20, -5, -6, 15),
      test::building("wall", 0, -20, 1, -6, 4), test::building("shed", 8, -12, 11, -9, 3),
      test::building("e", 14, -22, 28, -6, 10)};
  const auto scene = test::scene_with(buildings, 40);
  const FacadeCoverage cov(*scene);
  ScanSettings scan;
  scan.max_range = 30;
  CeilingConfig cfg;
  cfg.spacing = 4;
  cfg.max_halvings = 1;
  cfg.converged = 0;  // both levels, whatever they give
  // The yard east of the wall (x 1..14, y -20..-6) is not reachable.
  auto base = outside(buildings, 1.2, 40);
  auto ok = [base](double x, double y) { return base(x, y) && !(x > 1 && x < 14 && y > -20 && y < -6); };
  const CeilingResult r = facade_ceiling(*scene, cov.patches(), square(40), ok, scan, cfg);
  ASSERT_EQ(r.levels.size(), 2u);
  const auto ref = brute_force(*scene, cov.patches(), square(40), ok, scan, cfg, 2.0);
  std::size_t differ = 0, capturable = 0;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    differ += ref[k] != r.capturable[k];
    capturable += ref[k];
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_GT(capturable, ref.size() / 2);
  EXPECT_LT(capturable, ref.size());  // the yard's walls and the high parts stay out
  tbb::task_arena one(1);
  CeilingResult serial;
  one.execute([&] { serial = facade_ceiling(*scene, cov.patches(), square(40), ok, scan, cfg); });
  EXPECT_EQ(serial.capturable, r.capturable);
  EXPECT_EQ(serial.ceiling, r.ceiling);
}

TEST(FacadeCeiling, BadSettingsNameTheField) {
  const auto scene = test::scene_with({test::building("b", -5, -5, 5, 5, 10)}, 30);
  const FacadeCoverage cov(*scene);
  CeilingConfig cfg;
  cfg.spacing = 0;
  try {
    facade_ceiling(*scene, cov.patches(), square(30), [](double, double) { return true; }, {}, cfg);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("spacing"), std::string::npos) << e.what();
  }
  EXPECT_THROW(facade_ceiling(*scene, cov.patches(), Eigen::AlignedBox2d(), [](double, double) { return true; }, {}),
               Error);
}

}  // namespace
}  // namespace vantage::hw
