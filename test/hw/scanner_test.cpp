#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>

#include "vantage/hw/sim_models.hpp"

namespace vantage::hw {
namespace {

constexpr double kDeg = M_PI / 180;

// A closed room: a box 20 x 20 x 10 m around the origin, seen from inside.
std::shared_ptr<Scene> room() {
  SceneMesh m;
  add_box(m, m.add_object({"room", "r", false, Material::concrete}), {0, 0, 4}, {20, 20, 10});
  return std::make_shared<Scene>(std::move(m));
}

Pose at(double x, double y, double z, double heading) {
  Pose p = Pose::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  p.linear() = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

// Distance from a world point to the room's surface (inside the box).
double to_room_surface(const Eigen::Vector3d& p) {
  return std::min({10 - std::abs(p.x()), 10 - std::abs(p.y()), p.z() + 1, 9 - p.z()});
}

ScanSettings coarse() {
  ScanSettings s;
  s.h_resolution = s.v_resolution = 1 * kDeg;
  s.max_grazing = 89.9 * kDeg;
  return s;
}

TEST(Scanner, PointsMovedByTheTruePoseLieOnTheSurface) {
  const auto scene = room();
  ScanSettings s = coarse();
  s.range_noise = 0.01;
  const Pose T = at(2, -3, 1, 0.7);
  const ScanResult r = simulate_scan(*scene, T, s, 5);
  ASSERT_GT(r.cloud.size(), 0.9 * r.rays);
  double worst = 0, sum2 = 0;
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    const Eigen::Vector3d w = T * r.cloud.point(i).cast<double>();
    // The along-ray noise moves a point at most |noise| off the surface.
    const double d = std::abs(to_room_surface(w));
    worst = std::max(worst, d);
    sum2 += d * d;
  }
  EXPECT_LT(worst, 6 * s.range_noise);
  // RMS of |n . noise| is at most sigma.
  EXPECT_LT(std::sqrt(sum2 / r.cloud.size()), 1.1 * s.range_noise);
  EXPECT_EQ(r.cloud.size(), r.timestamp.size());
  EXPECT_EQ(r.cloud.intensity.size(), r.cloud.size());
  for (std::size_t i = 1; i < r.timestamp.size(); ++i) ASSERT_LE(r.timestamp[i - 1], r.timestamp[i]);
  EXPECT_LE(r.timestamp.back(), s.duration);
}

TEST(Scanner, NoiselessRangesAreExact) {
  const auto scene = room();
  ScanSettings s = coarse();
  s.range_noise = 0;
  const ScanResult r = simulate_scan(*scene, at(0, 0, 0, 0), s, 1);
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    ASSERT_NEAR(to_room_surface(r.cloud.point(i).cast<double>()), 0.0, 2e-4) << i;
  }
}

TEST(Scanner, GrazingAngleDropsGroundBeyondTheLimit) {
  // Flat ground at z = 0 seen from 2 m: the incidence angle from the normal is
  // 90 deg - |elevation|, so with 70 deg only rays steeper than -20 deg return.
  SceneMesh m;
  add_ground(m, m.add_object({"ground", "g", true, Material::ground}), {-50, -50}, {50, 50}, 5);
  const Scene scene(std::move(m));
  ScanSettings s;
  s.h_resolution = 5 * kDeg;
  s.v_resolution = 1 * kDeg;
  s.v_min = -60 * kDeg;
  s.v_max = -5 * kDeg;
  s.range_noise = 0;
  s.ground_max_grazing = s.max_grazing;  // the ground held to the facades' limit
  const ScanResult r = simulate_scan(scene, at(0, 0, 2, 0), s, 1);
  ASSERT_GT(r.cloud.size(), 0u);
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    const Eigen::Vector3f p = r.cloud.point(i);
    const double el = std::atan2(p.z(), std::hypot(p.x(), p.y()));
    ASSERT_LT(el, -20 * kDeg + 1e-6);
  }
  EXPECT_GT(r.grazing_dropped, 0u);
  // Elevations -60..-21 return (40 rows), -19..-5 are dropped; -20 is the limit itself.
  EXPECT_GE(r.cloud.size(), 72u * 40u);
  EXPECT_LE(r.cloud.size(), 72u * 41u);
}

// Issue 15, part 5: a real terrestrial scanner returns the ground far beyond the
// facades' grazing limit, less accurately the flatter the ray; the facades keep theirs.
TEST(Scanner, TheGroundReturnsBeyondTheFacadesLimitLessAccuratelyTheFlatterTheRay) {
  SceneMesh m;
  add_ground(m, m.add_object({"ground", "g", true, Material::ground}), {-80, -80}, {80, 80}, 5);
  add_box(m, m.add_object({"building", "b", false, Material::concrete}), {0, 40, 5}, {100, 1, 10});
  const Scene scene(std::move(m));
  ScanSettings s;
  s.h_resolution = 1 * kDeg;
  s.v_resolution = 1 * kDeg;
  s.v_min = -60 * kDeg;
  s.v_max = 10 * kDeg;
  s.range_noise = 0.01;
  const ScanResult r = simulate_scan(scene, at(0, 0, 2, 0), s, 1);
  double near_sum = 0, flat_sum = 0;
  int near_n = 0, flat_n = 0;
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    const Eigen::Vector3d p = r.cloud.point(i).cast<double>();
    if (p.y() > 39) {  // the wall's face at y = 39.5: within 70 deg of its normal (+y)
      EXPECT_LE(std::acos(p.normalized().y()), 70 * kDeg + 1e-3) << p.transpose();
      continue;
    }
    const double el = std::atan2(p.z(), std::hypot(p.x(), p.y()));  // the ray's own direction
    EXPECT_LE(el, -2 * kDeg + 1e-6) << "ground beyond 88 deg from its normal";
    const double error = p.norm() - 2 / std::sin(-el);  // flat ground at z = 0
    if (el < -25 * kDeg) {
      near_sum += error * error;
      ++near_n;
    } else if (el > -12 * kDeg) {
      flat_sum += error * error;
      ++flat_n;
    }
  }
  ASSERT_GT(near_n, 1000);
  ASSERT_GT(flat_n, 1000);  // rays from 78 to 88 deg off the ground's normal: dropped before
  const double near_sigma = std::sqrt(near_sum / near_n), flat_sigma = std::sqrt(flat_sum / flat_n);
  EXPECT_NEAR(near_sigma, 0.01, 0.001);
  EXPECT_GT(flat_sigma, 1.5 * near_sigma);
  EXPECT_LT(flat_sigma, 5.5 * near_sigma);
}

TEST(Scanner, RangeLimitsAndFieldOfView) {
  const auto scene = room();
  ScanSettings s = coarse();
  s.max_range = 5;  // walls are 10 m away at the nearest
  EXPECT_EQ(simulate_scan(*scene, at(0, 0, 4, 0), s, 1).cloud.size(), 0u);
  s.max_range = 100;
  s.min_range = 30;  // the farthest corner is about 15 m away
  EXPECT_EQ(simulate_scan(*scene, at(0, 0, 4, 0), s, 1).cloud.size(), 0u);
  s.min_range = 0.5;
  s.h_fov = 90 * kDeg;
  s.v_min = -10 * kDeg;
  s.v_max = 10 * kDeg;
  const ScanResult r = simulate_scan(*scene, at(0, 0, 4, 1.0), s, 1);
  EXPECT_EQ(r.rays, 90u * 21u);
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    const Eigen::Vector3f p = r.cloud.point(i);  // scanner frame: the FOV is about x
    ASSERT_LE(std::abs(std::atan2(p.y(), p.x())), 45 * kDeg + 1e-5);
    ASSERT_LE(std::abs(std::atan2(p.z(), std::hypot(p.x(), p.y()))), 10 * kDeg + 1e-5);
  }
}

TEST(Scanner, DeterministicForASeedAtAnyThreadCount) {
  const auto scene = room();
  ScanSettings s = coarse();
  ScanResult one, two, other;
  tbb::task_arena(1).execute([&] { one = simulate_scan(*scene, at(1, 1, 1, 0), s, 42); });
  tbb::task_arena(2).execute([&] { two = simulate_scan(*scene, at(1, 1, 1, 0), s, 42); });
  other = simulate_scan(*scene, at(1, 1, 1, 0), s, 43);
  EXPECT_EQ(one.cloud.x, two.cloud.x);
  EXPECT_EQ(one.cloud.z, two.cloud.z);
  EXPECT_EQ(one.timestamp, two.timestamp);
  EXPECT_NE(one.cloud.x, other.cloud.x);
}

// A scanner that cannot be given settings is scanned in full and cropped (RosRobot over a
// Trigger service): the crop is the scan the window would have taken, point for point,
// where the window's rays are rays of the full grid.
TEST(Scanner, AFullScanCroppedToAWindowIsTheScanOfThatWindow) {
  const auto scene = room();
  ScanSettings full = coarse();
  full.range_noise = 0;
  const Pose T = at(2, -3, 1, 0.7);
  ScanResult whole = simulate_scan(*scene, T, full, 5);
  whole.cloud.time.assign(whole.cloud.size(), 0.25f);  // an optional field rides along
  for (const double fov : {360.0, 90.0}) {
    ScanSettings w = full;
    w.h_fov = fov * kDeg;
    w.v_min = -35 * kDeg;
    w.v_max = 10 * kDeg;
    w.max_range = 8;
    w.intensity = false;
    const ScanResult want = simulate_scan(*scene, T, w, 5);
    const ScanResult got = crop_to_window(whole, w);
    ASSERT_GT(want.cloud.size(), 100u);
    ASSERT_EQ(got.cloud.size(), want.cloud.size()) << fov << " deg";
    for (std::size_t i = 0; i < got.cloud.size(); ++i)
      ASSERT_LT((got.cloud.point(i) - want.cloud.point(i)).norm(), 1e-4) << "point " << i << ", " << fov << " deg";
    EXPECT_FALSE(got.cloud.has_intensity());
    EXPECT_EQ(got.cloud.time, std::vector<float>(got.cloud.size(), 0.25f));
    ASSERT_EQ(got.timestamp.size(), got.cloud.size());
    EXPECT_EQ(got.rays - got.no_return, got.cloud.size());
  }
  ScanSettings bad = full;
  bad.v_min = 2;  // out of range: named, as a scan's settings are
  EXPECT_THROW(crop_to_window(whole, bad), Error);
}

TEST(Scanner, BadSettingsNameTheField) {
  const auto scene = room();
  ScanSettings s;
  s.max_range = -1;
  try {
    simulate_scan(*scene, Pose::Identity(), s, 1);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("max_range"), std::string::npos);
  }
}

}  // namespace
}  // namespace vantage::hw
