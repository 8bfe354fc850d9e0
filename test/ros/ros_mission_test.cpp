// The whole mission over ROS on loopback (issue 18): `vantage mission --robot ros` against
// `vantage sim ros`, on a roscore of the test's own, gives the views, scans and coverage of
// the same mission with the simulator in process.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <nav_msgs/Path.h>
#include <sensor_msgs/PointCloud2.h>
#include <visualization_msgs/MarkerArray.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "child_process.hpp"
#include "ros_core.hpp"
#include "test_support.hpp"

namespace vantage::ros {
namespace {

std::string site() { return std::string(VANTAGE_SOURCE_DIR) + "/test/data/mission_site"; }
// Seed 5, 6 views: the van the map does not show blocks the way to one of them, so the
// mission looks at body height (a short scan with settings of its own) and replans.
const std::string kCommon = " --voxel 1 --samples 300 --scan-resolution 0.6 --max-views 6 --seed 5 --threads 2";

nlohmann::json summary(const std::string& dir) {
  std::ifstream in(dir + "/summary.json");
  return nlohmann::json::parse(in);
}

TEST(RosMission, AMissionOverRosGivesTheViewsAndCoverageOfTheInProcessOne) {
  const test::TempDir dir;
  RosCore core(dir);
  if (!core.ok()) GTEST_SKIP() << "roscore did not start";
  const auto in_process = test::run_vantage("mission " + site() + " -o " + dir.file("in") + kCommon);
  ASSERT_EQ(in_process.exit_code, 0) << in_process.err;

  test::VantageProcess mission(test::vantage_args("mission " + site() + " -o " + dir.file("ros") + kCommon + " --robot ros"));
  ASSERT_TRUE(mission.wait_for_line("the mission starts from", 120)) << mission.err();
  double x = 0, y = 0;
  const std::string& err = mission.err();
  ASSERT_EQ(std::sscanf(err.c_str() + err.find("the mission starts from"), "the mission starts from %lf,%lf", &x, &y), 2);
  char at[64];
  std::snprintf(at, sizeof at, "%.17g,%.17g", x, y);
  // No --scan-step: every scan's settings come with its request (vantage_msgs/Scan).
  test::VantageProcess node(test::vantage_args("sim ros " + site() + " --at " + at + " --seed 5 --threads 2"));
  ASSERT_EQ(mission.wait(), 0) << mission.err() << "\n--- the node:\n" << node.err();
  node.signal(SIGINT);
  EXPECT_EQ(node.wait(), 0) << node.err();

  const nlohmann::json a = summary(dir.file("in")), b = summary(dir.file("ros"));
  ASSERT_EQ(a["views"].size(), b["views"].size());
  for (std::size_t i = 0; i < a["views"].size(); ++i) {
    const auto &va = a["views"][i], &vb = b["views"][i];
    EXPECT_EQ(va["status"], vb["status"]) << "view " << i;
    EXPECT_EQ(va["points"], vb["points"]) << "view " << i;
    for (int k = 0; k < 2; ++k) {
      EXPECT_NEAR(va["target"][k].get<double>(), vb["target"][k].get<double>(), 1e-6) << "view " << i;
      EXPECT_NEAR(va["position_estimated"][k].get<double>(), vb["position_estimated"][k].get<double>(), 1e-6);
      EXPECT_NEAR(va["position_true"][k].get<double>(), vb["position_true"][k].get<double>(), 1e-6);
    }
  }
  EXPECT_GE(a["faults"].value("paths_blocked", 0), 1) << "the test's site no longer blocks a path";
  EXPECT_EQ(a["faults"], b["faults"]);
  ASSERT_EQ(a["obstacles_added"].size(), b["obstacles_added"].size());
  for (std::size_t i = 0; i < a["obstacles_added"].size(); ++i) {
    EXPECT_EQ(a["obstacles_added"][i]["what"], b["obstacles_added"][i]["what"]);
    for (int k = 0; k < 2; ++k)
      EXPECT_NEAR(a["obstacles_added"][i]["at"][k].get<double>(), b["obstacles_added"][i]["at"][k].get<double>(), 1e-6);
  }
  ASSERT_EQ(a["paths"].size(), b["paths"].size());
  for (std::size_t i = 0; i < a["paths"].size(); ++i) EXPECT_EQ(a["paths"][i]["status"], b["paths"][i]["status"]) << "path " << i;
  EXPECT_NEAR(a["coverage"]["surface"].get<double>(), b["coverage"]["surface"].get<double>(), 1e-9);
  EXPECT_EQ(a["stop_reason"], b["stop_reason"]);
}

// Faults and unmapped obstacles are made by the in-process simulator: asked of a robot
// behind ROS they would silently not happen, so the mission refuses them before it starts.
TEST(RosMission, InjectedFaultsAreRefusedForARobotBehindRos) {
  const test::TempDir dir;
  for (const std::string inject : {"block=1", "scanner-fail=0.2"}) {
    const auto r = test::run_vantage("mission " + site() + " -o " + dir.file("out") + " --robot ros --inject " + inject);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("--inject"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("out"))) << "nothing is written";
  }
  const auto bad = test::run_vantage("mission " + site() + " -o " + dir.file("out") + " --robot rosx");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("expected sim, ros or ros:CONFIG.json"), std::string::npos) << bad.err;
}

TEST(RosMission, PublishShowsTheTourScansVoxelsAndCandidatesOnRosTopics) {
  const test::TempDir dir;
  RosCore core(dir);
  if (!core.ok()) GTEST_SKIP() << "roscore did not start";
  ::ros::NodeHandle nh;
  std::atomic<int> tour{0}, scans{0}, occupied{0}, frontier{0}, nbv{0}, paths{0};
  std::atomic<std::size_t> occupied_points{0};
  const auto sub_tour = nh.subscribe<nav_msgs::Path>("/vantage/tour", 10, [&](const nav_msgs::Path::ConstPtr& m) {
    if (!m->poses.empty()) ++tour;
  });
  const auto sub_paths = nh.subscribe<visualization_msgs::MarkerArray>(
      "/vantage/paths", 10, [&](const visualization_msgs::MarkerArray::ConstPtr&) { ++paths; });
  const auto sub_scan = nh.subscribe<sensor_msgs::PointCloud2>("/vantage/scan", 100, [&](const sensor_msgs::PointCloud2::ConstPtr& m) {
    if (m->header.frame_id.rfind("vantage_scan_", 0) == 0 && m->width > 0) ++scans;
  });
  const auto sub_occ = nh.subscribe<sensor_msgs::PointCloud2>(
      "/vantage/voxels/occupied", 100, [&](const sensor_msgs::PointCloud2::ConstPtr& m) {
        ++occupied;
        occupied_points = m->width;
      });
  const auto sub_fr = nh.subscribe<sensor_msgs::PointCloud2>(
      "/vantage/voxels/frontier", 100, [&](const sensor_msgs::PointCloud2::ConstPtr&) { ++frontier; });
  const auto sub_nbv = nh.subscribe<visualization_msgs::MarkerArray>(
      "/vantage/nbv", 10, [&](const visualization_msgs::MarkerArray::ConstPtr&) { ++nbv; });
  ::ros::AsyncSpinner spinner(1);
  spinner.start();
  // Stage 1 and a few views of stage 2 (a budget of 8), with the simulator in process.
  test::VantageProcess mission(test::vantage_args("mission " + site() + " -o " + dir.file("pub") +
                                                  " --voxel 1 --samples 300 --scan-resolution 0.6 --seed 3 --threads 2 "
                                                  "--max-views 8 --publish"));
  ASSERT_EQ(mission.wait(), 0) << mission.err();
  for (int i = 0; i < 50 && scans == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  spinner.stop();
  const nlohmann::json s = summary(dir.file("pub"));
  int scanned = 0, stage2 = 0;
  for (const auto& v : s["views"]) {
    scanned += v["status"] == "scanned";
    stage2 += v["stage"] == 2;
  }
  EXPECT_EQ(tour, 1);
  EXPECT_GE(paths, 1);
  EXPECT_EQ(scans, scanned);      // each scan once, in its own frame
  EXPECT_EQ(occupied, scanned);   // the model after each scan
  EXPECT_EQ(frontier, scanned);
  EXPECT_GT(occupied_points, 100u);
  if (stage2 > 0) {
    EXPECT_GE(nbv, 1);  // a candidate set per decision
  }
}

}  // namespace
}  // namespace vantage::ros
