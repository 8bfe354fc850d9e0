#include <gtest/gtest.h>

#include <cmath>

#include "hw_fixtures.hpp"
#include "vantage/hw/simulator.hpp"

namespace vantage::hw {
namespace {

using test::building;
using test::scene_with;

TEST(Gps, NoFixInAnUrbanCanyonAFixInTheOpen) {
  // Two 40 m tall blocks with a 6 m street between them.
  const auto scene = scene_with({building("north", -50, 3, 50, 20, 40), building("south", -50, -20, 50, -3, 40)}, 200);
  const GpsModel model;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    EXPECT_FALSE(simulate_gps(*scene, {0, 0, 1.5}, model, seed, 0, 0)) << "seed " << seed;
    const auto open = simulate_gps(*scene, {150, 150, 1.5}, model, seed, 0, 0);
    ASSERT_TRUE(open) << "seed " << seed;
    EXPECT_NEAR(open->x, 150, 5 * model.sigma * 2);
    EXPECT_NEAR(open->y, 150, 5 * model.sigma * 2);
  }
}

TEST(Gps, NextToATallBuildingFewerSatellitesThanInTheOpen) {
  const auto scene = scene_with({building("tower", 0, 0, 30, 30, 60)}, 300);
  const auto dirs = satellite_directions(GpsModel{}, 7);
  // 350 m away the tower rises less than the 10 deg elevation mask.
  EXPECT_EQ(visible_satellites(*scene, {-250, -250, 1.5}, dirs), static_cast<int>(dirs.size()));
  EXPECT_LT(visible_satellites(*scene, {-1, 15, 1.5}, dirs), static_cast<int>(dirs.size()));
}

TEST(Gps, NoiseIsCentimetresWithTheWholeSky) {
  const auto scene = scene_with({});
  GpsModel model;
  double sum2 = 0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const auto f = simulate_gps(*scene, {3, 4, 1.5}, model, 9, k, 0);
    ASSERT_TRUE(f);
    sum2 += (f->x - 3) * (f->x - 3);
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), model.sigma, 0.1 * model.sigma);
}

TEST(Odometry, ErrorStatisticsMatchTheModel) {
  // Straight 50 m drives; the final distance and heading errors over many seeded runs
  // have the standard deviations the model predicts (slip off).
  const auto scene = scene_with({}, 100);
  SimConfig cfg;
  cfg.odometry.slip_rate = 0;
  const double L = 50;
  const auto& o = cfg.odometry;
  const double sd_dist = std::sqrt(std::pow(o.scale_sigma * L, 2) + o.distance_noise * o.distance_noise * L);
  const double sd_head = std::sqrt(std::pow(o.drift_sigma * L, 2) + o.heading_noise * o.heading_noise * L);
  const int runs = 300;
  double s2d = 0, s2h = 0, sd = 0;
  for (int i = 0; i < runs; ++i) {
    cfg.seed = 1000 + i;
    Simulator sim(scene, cfg, -25, 0, 0);
    const auto res = sim.follow({{-25, 0}, {25, 0}}, {.speed = 2.0});
    ASSERT_EQ(res.status, FollowStatus::arrived) << res.reason;
    const auto r = sim.odometry().read();
    const double ed = r.distance - L, eh = r.heading;
    sd += ed;
    s2d += ed * ed;
    s2h += eh * eh;
  }
  EXPECT_NEAR(std::sqrt(s2d / runs), sd_dist, 0.15 * sd_dist);
  EXPECT_NEAR(std::sqrt(s2h / runs), sd_head, 0.15 * sd_head);
  EXPECT_NEAR(sd / runs, 0, 3 * sd_dist / std::sqrt(runs));
}

TEST(Odometry, SlipsMakeTheOdometryOverReport) {
  const auto scene = scene_with({}, 100);
  SimConfig cfg;
  cfg.odometry = {.scale_sigma = 0, .drift_sigma = 0, .distance_noise = 0, .heading_noise = 0,
                  .slip_rate = 0.2, .slip_max = 0.3};
  Simulator sim(scene, cfg, -25, 0, 0);
  ASSERT_EQ(sim.follow({{-25, 0}, {25, 0}}, {}).status, FollowStatus::arrived);
  EXPECT_NEAR(sim.true_pose().translation().x(), 25, 1e-6);
  EXPECT_GT(sim.odometry().read().distance, 50.2);
}

TEST(Follow, BlockedPathIsReportedAtTheObstacle) {
  SiteMap map;
  map.features.push_back(building("hall", 20, 10, 30, 20, 8));
  SceneDescription d;
  d.vehicles.push_back({.id = "van", .at = {10, 0}, .heading = M_PI / 2});
  const auto scene = std::make_shared<Scene>(build_scene_mesh(map, d));
  SimConfig cfg;
  Simulator sim(scene, cfg, 0, 0, 0);
  const FollowResult r = sim.follow({{0, 0}, {20, 0}}, {.speed = 1.0});
  ASSERT_EQ(r.status, FollowStatus::blocked);
  EXPECT_EQ(r.obstacle, "vehicle 'van'");
  // The van stands across the path, 1.8 m wide: its side is at x = 9.1.
  EXPECT_NEAR(r.obstacle_at.x(), 9.1, 0.05);
  const double front = sim.true_pose().translation().x() + cfg.robot_radius;
  EXPECT_NEAR(front, 9.1 - cfg.safety, 0.05);
  EXPECT_NE(r.reason.find("van"), std::string::npos);
  EXPECT_NEAR(r.distance, sim.true_pose().translation().x(), 0.2);
}

TEST(Follow, ArrivesAndRecordsTheTrajectoryDeterministically) {
  const auto scene = scene_with({building("a", 5, 5, 15, 15, 10)});
  SimConfig cfg;
  cfg.seed = 3;
  Simulator a(scene, cfg, 0, 0, 0), b(scene, cfg, 0, 0, 0);
  const std::vector<Point2> path{{0, 0}, {20, 0}, {20, 20}};
  const auto ra = a.follow(path, {.speed = 1.5});
  b.follow(path, {.speed = 1.5});
  EXPECT_EQ(ra.status, FollowStatus::arrived) << ra.reason;
  EXPECT_NEAR(ra.distance, 40, 1e-6);
  EXPECT_NEAR((a.true_pose().translation().head<2>() - Point2(20, 20)).norm(), 0, 1e-9);
  EXPECT_EQ(a.odometry().read().x, b.odometry().read().x);
  EXPECT_EQ(a.trajectory().size(), b.trajectory().size());
}

TEST(SimState, ARestoredSimulatorContinuesExactlyAsTheOriginal) {
  const auto scene = scene_with({building("a", 5, 5, 15, 15, 10)});
  SimConfig cfg;
  cfg.seed = 11;
  Simulator a(scene, cfg, 0, 0, 0);
  a.follow({{0, 0}, {20, 0}}, {});
  (void)a.gps().read();
  const SimState saved = a.state();
  // A second simulator, as after a restart, continues from the saved state.
  Simulator b(scene, cfg, -30, 7, 1);
  b.restore(saved);
  const std::vector<Point2> leg{{20, 0}, {20, 20}};
  a.follow(leg, {});
  b.follow(leg, {});
  EXPECT_EQ(a.odometry().read().x, b.odometry().read().x);
  EXPECT_EQ(a.odometry().read().heading, b.odometry().read().heading);
  EXPECT_EQ(a.true_pose().translation(), b.true_pose().translation());
  EXPECT_EQ(a.gps().read()->x, b.gps().read()->x);
  const ScanSettings coarse{.h_resolution = 0.05, .v_resolution = 0.05};
  const auto sa = a.scanner().scan(coarse), sb = b.scanner().scan(coarse);
  EXPECT_EQ(sa.cloud.x, sb.cloud.x);
  EXPECT_EQ(a.scan_truth().size(), b.scan_truth().size());
  EXPECT_EQ(a.time(), b.time());
}

TEST(Follow, StopsWhenProgressSaysSo) {
  const auto scene = scene_with({});
  Simulator sim(scene, {}, 0, 0, 0);
  const auto r = sim.follow({{0, 0}, {30, 0}}, {.speed = 1, .on_progress = [](double done, double) { return done < 5; }});
  EXPECT_EQ(r.status, FollowStatus::stopped);
  EXPECT_NEAR(r.distance, 5, 0.2);
}

TEST(Faults, ScannerFailureAndGpsOff) {
  const auto scene = scene_with({});
  SimConfig cfg;
  cfg.faults = parse_faults("scanner-fail=1,gps-off=0:100");
  Simulator sim(scene, cfg, 0, 0, 0);
  ScanSettings s;
  s.h_resolution = s.v_resolution = 0.05;
  try {
    sim.scanner().scan(s);
    FAIL();
  } catch (const DeviceError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Runtime);
    EXPECT_EQ(e.fault(), DeviceFault::hardware);
    EXPECT_EQ(e.device(), "scanner");
  }
  EXPECT_FALSE(sim.gps().read());
  sim.set_faults(parse_faults(""));
  EXPECT_EQ(sim.scanner().scan(s).rays, s.columns() * s.rows());
  EXPECT_TRUE(sim.gps().read());
  sim.set_faults(parse_faults("scanner-timeout=1"));
  try {
    sim.scanner().scan(s);
    FAIL();
  } catch (const DeviceError& e) {
    EXPECT_EQ(e.fault(), DeviceFault::timeout);
    EXPECT_NE(std::string(e.what()).find("scanner: timeout"), std::string::npos);
  }
  EXPECT_THROW(parse_faults("scanner-fail=2"), Error);
  EXPECT_THROW(parse_faults("laser=1"), Error);
}

TEST(Compass, BiasNearBuildingsNotInTheOpen) {
  const auto scene = scene_with({building("steel", 0, 0, 20, 20, 10)});
  const CompassModel m;
  EXPECT_EQ(compass_bias(*scene, {-45, -45, 1}, m), 0.0);
  EXPECT_NEAR(std::abs(compass_bias(*scene, {-1, 10, 1}, m)), m.bias_near * std::exp(-1 / m.bias_distance), 1e-4);
}

TEST(Wifi, WallsAttenuateAndTheFloorHides) {
  auto b = building("lab", 10, -5, 14, 5, 10);
  SiteMap map;
  map.features.push_back(b);
  SceneDescription d;
  d.access_points.push_back({"ap", {0, 0, 1}, -30});
  const Scene scene(build_scene_mesh(map, d));
  WifiModel m;
  m.shadowing = 0;
  const auto front = simulate_wifi(scene, {8, 0, 1}, m, 1);     // 8 m, line of sight
  const auto behind = simulate_wifi(scene, {16, 0, 1}, m, 1);   // 16 m, two walls
  ASSERT_EQ(front.size(), 1u);
  ASSERT_EQ(behind.size(), 1u);
  EXPECT_NEAR(front[0].rssi_dbm, -30 - 25 * std::log10(8.0), 1e-9);
  EXPECT_NEAR(behind[0].rssi_dbm, -30 - 25 * std::log10(16.0) - 2 * m.wall_loss, 1e-6);
  EXPECT_TRUE(simulate_wifi(scene, {-2000, 0, 1}, m, 1).empty());  // below -100 dBm
}

TEST(Camera, DaylightIsBrighterThanNightAndOvercastFlattens) {
  const auto scene = scene_with({building("a", 5, -5, 15, 5, 10)});
  CameraModel m;
  m.width = 64;
  m.height = 16;
  Pose p = Pose::Identity();
  p.translation() = Eigen::Vector3d(0, 0, 1.6);
  auto mean = [](const RgbImage& img) {
    double s = 0;
    for (auto v : img.pixels) s += v;
    return s / img.pixels.size();
  };
  const RgbImage noon = render_panorama(*scene, p, m);
  m.time_of_day = 23;
  const RgbImage night = render_panorama(*scene, p, m);
  EXPECT_EQ(noon.pixels.size(), 64u * 16u * 3u);
  EXPECT_GT(mean(noon), 3 * mean(night));
  m.time_of_day = 12;
  m.overcast = 1;
  EXPECT_NE(render_panorama(*scene, p, m).pixels, noon.pixels);
}

}  // namespace
}  // namespace vantage::hw
