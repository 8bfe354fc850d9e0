// The robot behind ROS (ros/ros_robot.hpp) against the simulator served over ROS
// (`vantage sim ros`), on a roscore of the test's own on a free port of 127.0.0.1: what the
// robot drives, scans and reads over the wire equals what the in-process simulator gives
// for the same seed, start and commands.
#include <gtest/gtest.h>

#include <ros/topic.h>
#include <tf2_msgs/TFMessage.h>

#include <cmath>

#include "child_process.hpp"
#include "ros_core.hpp"
#include "test_support.hpp"
#include "vantage/hw/simulator.hpp"
#include "vantage/hw/site_scene.hpp"
#include "vantage/jobs/mission.hpp"
#include "vantage/ros/ros_robot.hpp"

namespace vantage::ros {
namespace {

constexpr double kStep = 1.0;  // scanner step, degrees: a coarse scan keeps the test short

hw::ScanSettings coarse() {
  hw::ScanSettings s;
  s.h_resolution = s.v_resolution = kStep * M_PI / 180;
  return s;
}

struct Reference {
  hw::SiteInput site;
  std::shared_ptr<hw::Scene> scene;
  std::unique_ptr<hw::Simulator> sim;
  explicit Reference(std::uint64_t seed) {
    site = hw::load_site(std::string(VANTAGE_SOURCE_DIR) + "/examples/hallway");
    scene = std::make_shared<hw::Scene>(hw::build_scene_mesh(site.map, site.scene));
    sim = std::make_unique<hw::Simulator>(scene, jobs::mission_sim_config(seed), 2.0, 6.0, 0.0);
  }
};

std::vector<std::string> sim_node_args() {
  return test::vantage_args("sim ros " + std::string(VANTAGE_SOURCE_DIR) + "/examples/hallway --at 2,6 --seed 3 " +
                            "--scan-step " + std::to_string(kStep) + " --threads 2");
}

TEST(RosRobot, DrivesScansAndReadsOverRosAsTheSimulatorInProcess) {
  const test::TempDir dir;
  RosCore core(dir);
  if (!core.ok()) GTEST_SKIP() << "roscore did not start";
  test::VantageProcess node(sim_node_args());
  ASSERT_TRUE(node.wait_for_line("serving the simulated robot", 60)) << node.err();
  Reference ref(3);
  RosRobot robot(RosConfig{}, ref.site.map.frame);

  // A scan where the robot stands: the same points, to the bit (float32 on the wire too).
  const hw::ScanResult a = robot.scanner().scan(coarse()), b = ref.sim->scanner().scan(coarse());
  ASSERT_EQ(a.cloud.size(), b.cloud.size());
  EXPECT_EQ(a.cloud.x, b.cloud.x);
  EXPECT_EQ(a.cloud.y, b.cloud.y);
  EXPECT_EQ(a.cloud.z, b.cloud.z);
  EXPECT_EQ(a.cloud.intensity, b.cloud.intensity);
  ASSERT_EQ(a.timestamp.size(), b.timestamp.size());
  for (std::size_t i = 0; i < a.timestamp.size(); i += 97) EXPECT_NEAR(a.timestamp[i], b.timestamp[i], 1e-5);
  EXPECT_NEAR(a.start_time, b.start_time, 1e-6);
  EXPECT_DOUBLE_EQ(robot.scanner().mount_height(), ref.sim->scanner().mount_height());

  // A drive along a path: the same outcome, distance and odometry.
  int steps = 0;
  hw::FollowOptions o;
  o.on_progress = [&](double, double) { return ++steps > 0; };
  const std::vector<Point2> path = {{2, 6}, {12, 6}, {12, 8.5}};
  const hw::FollowResult fa = robot.follow(path, o), fb = ref.sim->follow(path, {});
  EXPECT_EQ(fa.status, fb.status) << fa.reason << " / " << fb.reason;
  EXPECT_NEAR(fa.distance, fb.distance, 1e-6);
  EXPECT_GT(steps, 50);  // feedback every control step
  const hw::OdometryReading oa = robot.odometry().read(), ob = ref.sim->odometry().read();
  EXPECT_NEAR(oa.x, ob.x, 1e-9);
  EXPECT_NEAR(oa.y, ob.y, 1e-9);
  EXPECT_NEAR(oa.heading, ob.heading, 1e-9);
  EXPECT_NEAR(oa.time, ob.time, 1e-6);
  EXPECT_NEAR(robot.time(), ref.sim->time(), 1e-6);
  const auto truth = robot.ground_truth();
  ASSERT_TRUE(truth.has_value());
  EXPECT_LT((truth->translation() - ref.sim->true_pose().translation()).norm(), 1e-9);

  // The panorama where it stopped (the camera has no noise), and GPS and compass near truth.
  const hw::RgbImage ia = robot.camera().capture(), ib = ref.sim->camera().capture();
  EXPECT_EQ(ia.width, ib.width);
  EXPECT_EQ(ia.pixels, ib.pixels);
  if (const auto fix = robot.gps().read()) {
    EXPECT_LT(std::hypot(fix->x - truth->translation().x(), fix->y - truth->translation().y()), 6 * fix->sigma + 0.01);
    EXPECT_GT(fix->sigma, 0);
  }
  const hw::CompassReading h = robot.compass().read();
  EXPECT_LT(std::abs(std::remainder(h.heading - ob.heading, 2 * M_PI)), 0.3);

  // Odometry reset is an offset on the readings.
  robot.odometry().reset(100, 200, 1.0);
  const hw::OdometryReading r = robot.odometry().read();
  EXPECT_NEAR(r.x, 100, 1e-9);
  EXPECT_NEAR(r.y, 200, 1e-9);
  EXPECT_NEAR(r.heading, 1.0, 1e-9);

  // Into a pillar (hallway's pillar-0 at 7.5,2.5): blocked where the simulator stops, by
  // the same thing.
  const std::vector<Point2> wall = {{12, 8.5}, {7.5, 2.5}};
  const hw::FollowResult ba = robot.follow(wall, {}), bb = ref.sim->follow(wall, {});
  ASSERT_EQ(ba.status, hw::FollowStatus::blocked) << ba.reason << " after " << ba.distance << " m; in process: "
                                                  << bb.reason << " after " << bb.distance << " m";
  ASSERT_EQ(bb.status, hw::FollowStatus::blocked);
  EXPECT_LT((ba.stopped_at - bb.stopped_at).norm(), 1e-6);
  EXPECT_LT((ba.obstacle_at - bb.obstacle_at).norm(), 1e-6);
  EXPECT_EQ(ba.obstacle, bb.obstacle);

  // Asked to stop by the progress callback: the goal is cancelled, the robot stopped (the
  // node paced to 5x real time, so that the cancel arrives before the end of the drive).
  ::ros::param::set("/vantage_sim/real_time_factor", 5.0);
  int calls = 0;
  hw::FollowOptions stop_soon;
  stop_soon.on_progress = [&](double, double) { return ++calls < 5; };
  const hw::FollowResult sa = robot.follow({{ba.stopped_at}, {40, 8}}, stop_soon);
  EXPECT_EQ(sa.status, hw::FollowStatus::stopped) << sa.reason;
  EXPECT_LT(sa.distance, 5.0);

  // The node gone: a scan is a DeviceError, not a hang.
  node.signal(SIGINT);
  EXPECT_EQ(node.wait(), 0) << node.err();
  try {
    robot.scanner().scan(coarse());
    ADD_FAILURE() << "a scan without the node";
  } catch (const hw::DeviceError& e) {
    EXPECT_EQ(e.device(), "scanner") << e.what();
  }
}

// A driver that serves only the Trigger scan (the settings service switched off on the
// node): a scan with a window of its own is the driver's full scan cut to that window,
// the points the in-process simulator's full scan has there.
TEST(RosRobot, ADriverWithoutTheSettingsServiceIsScannedInFullAndCropped) {
  const test::TempDir dir;
  RosCore core(dir);
  if (!core.ok()) GTEST_SKIP() << "roscore did not start";
  test::write_text(dir.file("trigger_only.json"), R"({"scan_settings_service": ""})");
  std::vector<std::string> args = sim_node_args();
  args.push_back("--config");
  args.push_back(dir.file("trigger_only.json"));
  test::VantageProcess node(args);
  ASSERT_TRUE(node.wait_for_line("serving the simulated robot", 60)) << node.err();
  Reference ref(3);
  RosRobot robot(RosConfig{}, ref.site.map.frame);
  hw::ScanSettings look = coarse();  // the mission's look at body height, at the node's step
  look.v_min = -35 * M_PI / 180;
  look.v_max = 10 * M_PI / 180;
  look.max_range = 5;
  look.intensity = false;
  hw::ScanSettings full = jobs::MissionRequest::mission_scan_settings();  // what `sim ros` scans
  full.h_resolution = full.v_resolution = kStep * M_PI / 180;
  const hw::ScanResult a = robot.scanner().scan(look);
  const hw::ScanResult b = hw::crop_to_window(ref.sim->scanner().scan(full), look);
  ASSERT_GT(a.cloud.size(), 100u);
  ASSERT_EQ(a.cloud.size(), b.cloud.size());
  EXPECT_EQ(a.cloud.x, b.cloud.x);
  EXPECT_EQ(a.cloud.z, b.cloud.z);
  EXPECT_FALSE(a.cloud.has_intensity());
  for (std::size_t i = 0; i < a.cloud.size(); ++i) ASSERT_LE(a.cloud.point(i).norm(), 5.0f + 1e-4f);
  node.signal(SIGINT);
  EXPECT_EQ(node.wait(), 0) << node.err();
}

// A scanner mounted upside down, turned and ahead of the axle (`sim ros --scanner-mount`:
// its tf and clouds say so): the robot reads the mount from tf and gives the points the
// simulator's scanner frame has, to float rounding.
TEST(RosRobot, AScannerMountedTurnedAndOffTheAxleIsReadFromTf) {
  const test::TempDir dir;
  RosCore core(dir);
  if (!core.ok()) GTEST_SKIP() << "roscore did not start";
  std::vector<std::string> args = sim_node_args();
  args.push_back("--scanner-mount");
  args.push_back("0.3,-0.1,180,0,90");
  test::VantageProcess node(args);
  ASSERT_TRUE(node.wait_for_line("serving the simulated robot", 60)) << node.err();
  Reference ref(3);
  RosRobot robot(RosConfig{}, ref.site.map.frame);
  const hw::ScanResult a = robot.scanner().scan(coarse()), b = ref.sim->scanner().scan(coarse());
  ASSERT_EQ(a.cloud.size(), b.cloud.size());
  double worst = 0;
  for (std::size_t i = 0; i < a.cloud.size(); ++i) worst = std::max(worst, double((a.cloud.point(i) - b.cloud.point(i)).norm()));
  EXPECT_LT(worst, 1e-4);
  EXPECT_DOUBLE_EQ(robot.scanner().mount_height(), ref.sim->scanner().mount_height());
  // The node did mount it so (else the points above would be equal trivially).
  const auto tf = ::ros::topic::waitForMessage<tf2_msgs::TFMessage>("/tf_static", ::ros::Duration(5));
  ASSERT_TRUE(tf && !tf->transforms.empty());
  const auto& m = tf->transforms.front().transform;
  EXPECT_NEAR(m.translation.x, 0.3, 1e-12);
  EXPECT_NEAR(m.translation.y, -0.1, 1e-12);
  EXPECT_NEAR(std::abs(m.rotation.x), std::sqrt(0.5), 1e-9);  // roll 180 then yaw 90
  node.signal(SIGINT);
  EXPECT_EQ(node.wait(), 0) << node.err();
}

TEST(RosRobot, NoMasterOrNoRobotIsADeviceErrorNamingIt) {
  const test::TempDir dir;
  RosCore core(dir);
  if (!core.ok()) GTEST_SKIP() << "roscore did not start";
  RosConfig c;
  c.connect_timeout_s = 1;
  try {
    RosRobot robot(c, MapFrame{});
    ADD_FAILURE() << "connected to nothing";
  } catch (const hw::DeviceError& e) {
    EXPECT_EQ(e.fault(), hw::DeviceFault::not_ready);
    EXPECT_NE(std::string(e.what()).find("move_base"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vantage::ros
