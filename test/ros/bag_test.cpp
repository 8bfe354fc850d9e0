// rosbag in and out (ros/bag.hpp) on bags written here through rosbag's C++ API.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>

#include <nlohmann/json.hpp>
#include <random>

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/NavSatFix.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>

#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/ros/bag.hpp"
#include "vantage/ros/messages.hpp"

namespace vantage::ros {
namespace {

using test::TempDir;

Pose planar(double x, double y, double yaw) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(x, y, 0);
  return p;
}

/// The lidar 0.8 m above base_link, 0.1 m forward (a static transform on /tf_static).
Pose mount() {
  Pose m = Pose::Identity();
  m.translation() = Eigen::Vector3d(0.1, 0, 0.8);
  return m;
}

PointCloud cloud_at(unsigned seed, std::size_t n = 200) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-20, 20);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    c.x.push_back(u(rng));
    c.y.push_back(u(rng));
    c.z.push_back(u(rng) * 0.1f);
    c.intensity.push_back(static_cast<float>(i));
  }
  return c;
}

geometry_msgs::TransformStamped tf_msg(const Pose& T, double t, const std::string& parent, const std::string& child) {
  geometry_msgs::TransformStamped m;
  m.header.stamp = to_ros_time(t);
  m.header.frame_id = parent;
  m.child_frame_id = child;
  m.transform = to_transform_msg(T);
  return m;
}

/// A drive with three stops. The robot is at rest at stop k from 10k to 10k + 3 s, then
/// drives for 7 s to the next; the lidar publishes at 2 Hz throughout. Poses go on /tf
/// (map -> base_link at 20 Hz) and, when `odom`, also on /odom. Returns the stops' poses.
std::vector<Pose> write_drive(const std::string& path, bool odom, bool gps = false) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  const double t0 = 1700000000;
  const std::vector<Pose> stops = {planar(0, 0, 0), planar(12, 3, 0.5), planar(20, 15, 1.4)};
  const auto pose_at = [&](double s) {
    const int k = std::min(2, static_cast<int>(s / 10));
    const double u = s - 10 * k;
    if (u <= 3 || k == 2) return stops[static_cast<std::size_t>(k)];
    const double w = (u - 3) / 7;
    const Pose &a = stops[static_cast<std::size_t>(k)], &b = stops[static_cast<std::size_t>(k) + 1];
    Pose p = Pose::Identity();
    p.linear() = Eigen::Quaterniond(a.rotation()).slerp(w, Eigen::Quaterniond(b.rotation())).toRotationMatrix();
    p.translation() = (1 - w) * a.translation() + w * b.translation();
    return p;
  };
  tf2_msgs::TFMessage statics;
  statics.transforms.push_back(tf_msg(mount(), t0, "base_link", "lidar"));
  bag.write("/tf_static", to_ros_time(t0), statics);
  for (int i = 0; i <= 20 * 24; ++i) {
    const double s = i / 20.0;
    tf2_msgs::TFMessage m;
    m.transforms.push_back(tf_msg(pose_at(s), t0 + s, "map", "base_link"));
    bag.write("/tf", to_ros_time(t0 + s), m);
    if (odom) {
      nav_msgs::Odometry o;
      o.header.stamp = to_ros_time(t0 + s);
      o.header.frame_id = "odom";
      o.child_frame_id = "base_link";
      o.pose.pose = to_pose_msg(pose_at(s));
      o.pose.covariance[0] = o.pose.covariance[7] = 0.01;
      bag.write("/odom", to_ros_time(t0 + s), o);
    }
    if (gps && i % 20 == 0) {
      sensor_msgs::NavSatFix f;
      f.header.stamp = to_ros_time(t0 + s);
      f.status.status = sensor_msgs::NavSatStatus::STATUS_GBAS_FIX;
      const Eigen::Vector3d p = pose_at(s).translation();
      f.latitude = 53.6 + p.y() / 111250.0;
      f.longitude = 9.94 + p.x() / (111320.0 * std::cos(53.6 * M_PI / 180));
      f.altitude = 30;
      f.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN;
      f.position_covariance[0] = f.position_covariance[4] = 0.0004;
      bag.write("/fix", to_ros_time(t0 + s), f);
    }
  }
  for (int i = 0; i <= 2 * 23; ++i) {
    const double s = i / 2.0 + 0.2;
    std_msgs::Header h;
    h.stamp = to_ros_time(t0 + s);
    h.frame_id = "lidar";
    const PointCloud c = cloud_at(static_cast<unsigned>(i));
    std::vector<double> times;  // 0.1 ms apart, as a spinning lidar's
    for (std::size_t k = 0; k < c.size(); ++k) times.push_back(1e-4 * static_cast<double>(k));
    bag.write("/points", h.stamp, to_cloud2(c, h, &times));
  }
  std_msgs::String note;
  note.data = "not a cloud";
  bag.write("/note", to_ros_time(t0), note);
  return stops;
}

void expect_near(const Pose& a, const Pose& b, double tol) {
  EXPECT_LT((a.translation() - b.translation()).norm(), tol) << a.matrix() << "\n" << b.matrix();
  EXPECT_LT(Eigen::AngleAxisd(a.rotation().transpose() * b.rotation()).angle(), tol);
}

TEST(RosBag, ImportsOneScanPerStopWithItsPoseFromTf) {
  const TempDir dir;
  const auto stops = write_drive(dir.file("drive.bag"), false);
  BagImportOptions o;
  o.cloud_topic = "/points";
  o.pose_from = "tf:map";
  const BagImportResult r = import_bag(dir.file("drive.bag"), dir.file("s.vantage"), o);
  ASSERT_EQ(r.scans.size(), 3u);
  EXPECT_EQ(r.messages, 47u);
  EXPECT_GT(r.skipped_moving, 20u);  // the clouds while it drove
  const ScanStore store(dir.file("s.vantage"), {.read_only = true});
  const auto scans = store.scans();
  ASSERT_EQ(scans.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    expect_near(scans[k].meta.T_world_scan, stops[k] * mount(), 1e-9);
    // Clouds at 0.2, 0.7, ... s into each stop; those within 0.5 s of motion are left out.
    EXPECT_EQ(r.scans[k].messages, (std::vector<std::size_t>{5, 4, 6})[k]);
    EXPECT_EQ(scans[k].point_count, 200 * r.scans[k].messages);
    EXPECT_TRUE(scans[k].has_intensity);
    EXPECT_NEAR(scans[k].meta.acquired_at, r.scans[k].stamp, 1e-6);
  }
  // The first cloud of a scan is stored as it came, in the lidar's frame, with its points'
  // times; a later cloud's times are offset by its stamp.
  const PointCloud first = store.read_scan(scans[0].id);
  const PointCloud expected = cloud_at(0);
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(first.x[i], expected.x[i]);
  ASSERT_TRUE(scans[0].has_time);
  ASSERT_EQ(first.time.size(), first.size());
  EXPECT_NEAR(first.time[1], 1e-4, 1e-7);
  EXPECT_NEAR(first.time[200 + 1], 0.5 + 1e-4, 1e-6);  // the second cloud, 0.5 s later
}

TEST(RosBag, OdometryPosesWithTheLidarMountFromTfStatic) {
  const TempDir dir;
  const auto stops = write_drive(dir.file("drive.bag"), true);
  BagImportOptions o;
  o.cloud_topic = "/points";
  o.pose_from = "odom:/odom";
  const BagImportResult r = import_bag(dir.file("drive.bag"), dir.file("s.vantage"), o);
  ASSERT_EQ(r.scans.size(), 3u);
  EXPECT_TRUE(r.notes.empty());
  const ScanStore store(dir.file("s.vantage"), {.read_only = true});
  const auto scans = store.scans();
  for (std::size_t k = 0; k < 3; ++k) {
    expect_near(scans[k].meta.T_world_scan, stops[k] * mount(), 1e-9);
    ASSERT_TRUE(scans[k].meta.covariance.has_value());
    EXPECT_DOUBLE_EQ((*scans[k].meta.covariance)(0, 0), 0.01);
  }
}

TEST(RosBag, TimeWindowsAndGps) {
  const TempDir dir;
  const auto stops = write_drive(dir.file("drive.bag"), false, true);
  BagImportOptions o;
  o.cloud_topic = "/points";
  o.pose_from = "tf:map";
  o.scan_by = "time:5";
  const BagImportResult r = import_bag(dir.file("drive.bag"), dir.file("t.vantage"), o);
  EXPECT_EQ(r.scans.size(), 5u);  // 23.2 s of clouds in windows of 5 s
  std::size_t messages = 0;
  for (const auto& s : r.scans) messages += s.messages;
  EXPECT_EQ(messages, 47u);
  o.scan_by = "stop";
  o.pose_from = "gps:/fix";
  const BagImportResult g = import_bag(dir.file("drive.bag"), dir.file("g.vantage"), o);
  ASSERT_EQ(g.scans.size(), 3u);
  const ScanStore store(dir.file("g.vantage"), {.read_only = true});
  const auto scans = store.scans();
  // Metres from the first fix; no heading from GPS (and no lidar mount: noted).
  for (std::size_t k = 0; k < 3; ++k) {
    const Eigen::Vector3d d = stops[k].translation() - stops[0].translation();
    EXPECT_LT((scans[k].meta.T_world_scan.translation() - d).norm(), 0.5);
    EXPECT_NEAR((*scans[k].meta.covariance)(5, 5), M_PI * M_PI, 1e-9);
  }
  EXPECT_FALSE(g.notes.empty());
}

TEST(RosBag, ExportThenImportGivesTheSameScansAndPoses) {
  const TempDir dir;
  {
    ScanStore store(dir.file("a.vantage"), {.create_if_missing = true});
    for (int k = 0; k < 3; ++k) {
      ScanMetadata meta;
      meta.name = "scan " + std::to_string(k);
      meta.acquired_at = k == 1 ? 0 : 1700000000 + 10 * k;  // scan 1 without a time
      meta.T_world_scan = planar(5 * k, 1, 0.3 * k);
      PointCloud c = cloud_at(static_cast<unsigned>(k));
      if (k == 0)
        for (std::size_t i = 0; i < c.size(); ++i) c.time.push_back(0.001f * static_cast<float>(i));
      const std::int64_t id = store.add_scan(meta, c);
      if (k == 2) store.set_registered_pose(id, planar(10.2, 1.1, 0.61));
    }
  }
  const BagExportResult e = export_bag(dir.file("a.vantage"), dir.file("a.bag"), {});
  EXPECT_EQ(e.scans, 3u);
  EXPECT_EQ(e.registered_poses, 1u);
  EXPECT_EQ(e.restamped, 1u);
  EXPECT_FALSE(std::filesystem::exists(dir.file("a.bag.part")));
  EXPECT_THROW(export_bag(dir.file("a.vantage"), dir.file("a.bag"), {}), Error);  // never overwritten

  BagImportOptions o;
  o.cloud_topic = "/vantage/scan";
  o.pose_from = "tf:map";
  const BagImportResult r = import_bag(dir.file("a.bag"), dir.file("b.vantage"), o);
  ASSERT_EQ(r.scans.size(), 3u);
  const ScanStore a(dir.file("a.vantage"), {.read_only = true}), b(dir.file("b.vantage"), {.read_only = true});
  const auto sa = a.scans(), sb = b.scans();
  for (std::size_t k = 0; k < 3; ++k) {
    expect_near(sb[k].meta.T_world_scan, sa[k].T_world_scan_registered.value_or(sa[k].meta.T_world_scan), 1e-9);
    const PointCloud pa = a.read_scan(sa[k].id), pb = b.read_scan(sb[k].id);
    EXPECT_EQ(pa.x, pb.x);
    EXPECT_EQ(pa.z, pb.z);
    EXPECT_EQ(pa.intensity, pb.intensity);
    EXPECT_EQ(pa.time, pb.time);
  }
}

void expect_bad_input(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no error; expected: " << needle;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(RosBag, BadBagsAndTopicsAreBadInputAndAddNothing) {
  const TempDir dir;
  write_drive(dir.file("drive.bag"), false);
  test::write_text(dir.file("not.bag"), "#ROSBAG V2.0\nthis is not a bag\n");
  BagImportOptions o;
  o.cloud_topic = "/points";
  const std::string store = dir.file("s.vantage");
  expect_bad_input([&] { import_bag(dir.file("not.bag"), store, o); }, "not a readable ROS bag");
  expect_bad_input([&] { import_bag(dir.file("missing.bag"), store, o); }, "no such bag");
  o.cloud_topic = "/velodyne_points";
  expect_bad_input([&] { import_bag(dir.file("drive.bag"), store, o); }, "topic /velodyne_points is not in the bag");
  o.cloud_topic = "/note";
  expect_bad_input([&] { import_bag(dir.file("drive.bag"), store, o); }, "/note is std_msgs/String, not sensor_msgs/PointCloud2");
  o.cloud_topic = "/points";
  o.pose_from = "odom:/odom";
  expect_bad_input([&] { import_bag(dir.file("drive.bag"), store, o); }, "topic /odom is not in the bag");
  o.pose_from = "odom:/note";
  expect_bad_input([&] { import_bag(dir.file("drive.bag"), store, o); }, "not nav_msgs/Odometry");
  o.pose_from = "compass:/x";
  expect_bad_input([&] { import_bag(dir.file("drive.bag"), store, o); }, "expected tf:FRAME");
  o.pose_from = "tf:nowhere";  // no pose for any cloud
  expect_bad_input([&] { import_bag(dir.file("drive.bag"), store, o); }, "no scan in the bag");
  o.pose_from = "tf:map";
  o.scan_by = "time:-1";
  expect_bad_input([&] { import_bag(dir.file("drive.bag"), store, o); }, "--scan-by");
  EXPECT_FALSE(std::filesystem::exists(store));  // nothing left behind

  // Into an existing store, a failed import adds nothing either.
  o.scan_by = "stop";
  import_bag(dir.file("drive.bag"), store, o);
  o.pose_from = "tf:nowhere";
  EXPECT_THROW(import_bag(dir.file("drive.bag"), store, o), Error);
  EXPECT_EQ(ScanStore(store, {.read_only = true}).scans().size(), 3u);
}

TEST(RosBag, CliImportAndExportExitTwoOnBadInput) {
  const TempDir dir;
  write_drive(dir.file("drive.bag"), false);
  auto r = test::run_vantage("store import-bag " + dir.file("drive.bag") + " " + dir.file("s.vantage") +
                             " --cloud-topic /points --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["scans"].size(), 3u);
  r = test::run_vantage("store import-bag " + dir.file("drive.bag") + " " + dir.file("t.vantage") +
                        " --cloud-topic /scan");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("topic /scan is not in the bag"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("/points (sensor_msgs/PointCloud2)"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("t.vantage")));
  r = test::run_vantage("store export-bag " + dir.file("s.vantage") + " " + dir.file("out.bag") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["scans"], 3);
  r = test::run_vantage("store export-bag " + dir.file("s.vantage") + " " + dir.file("out.bag"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("exists already"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace vantage::ros
