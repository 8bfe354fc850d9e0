// The ROS message conversions (ros/messages.hpp) on their own.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include <sensor_msgs/image_encodings.h>

#include "vantage/engine/error.hpp"
#include "vantage/ros/messages.hpp"
#include "vantage/ros/obstacle_ahead.hpp"

namespace vantage::ros {
namespace {

using sensor_msgs::PointField;

PointCloud random_cloud(std::size_t n, bool intensity, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-50, 50);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    c.x.push_back(u(rng));
    c.y.push_back(u(rng));
    c.z.push_back(u(rng));
    if (intensity) c.intensity.push_back(u(rng) + 50);
  }
  return c;
}

TEST(RosMessages, PointCloud2RoundTripsPointsIntensityAndTime) {
  for (bool intensity : {false, true}) {
    const PointCloud c = random_cloud(1000, intensity, 3);
    std::vector<double> time;
    for (std::size_t i = 0; i < c.size(); ++i) time.push_back(0.01 * static_cast<double>(i) / 1000.0);
    std_msgs::Header h;
    h.stamp = to_ros_time(1700000000.25);
    h.frame_id = "lidar";
    const sensor_msgs::PointCloud2 m = to_cloud2(c, h, &time);
    EXPECT_EQ(m.header.frame_id, "lidar");
    EXPECT_EQ(m.width, 1000u);
    const CloudPoints back = from_cloud2(m, "/points");
    EXPECT_EQ(back.points.x, c.x);
    EXPECT_EQ(back.points.y, c.y);
    EXPECT_EQ(back.points.z, c.z);
    EXPECT_EQ(back.points.intensity, c.intensity);
    ASSERT_EQ(back.time.size(), time.size());
    for (std::size_t i = 0; i < time.size(); ++i) EXPECT_NEAR(back.time[i], time[i], 1e-8);
    EXPECT_EQ(back.dropped_invalid, 0u);
  }
}

/// An organized 2 x 3 cloud as an Ouster driver writes it: float64 x y z, uint16
/// intensity under "i"... here "intensity", uint32 "t" in nanoseconds, padding between.
sensor_msgs::PointCloud2 ouster_like(bool big_endian) {
  sensor_msgs::PointCloud2 m;
  m.header.stamp = to_ros_time(100.0);
  m.height = 2;
  m.width = 3;
  const std::vector<std::tuple<const char*, std::uint32_t, std::uint8_t>> fields = {
      {"x", 0, PointField::FLOAT64}, {"y", 8, PointField::FLOAT64}, {"z", 16, PointField::FLOAT64},
      {"intensity", 26, PointField::UINT16}, {"t", 28, PointField::UINT32}};
  for (const auto& [name, off, type] : fields) {
    PointField f;
    f.name = name;
    f.offset = off;
    f.datatype = type;
    f.count = 1;
    m.fields.push_back(f);
  }
  m.point_step = 36;  // 4 bytes of padding at the end
  m.row_step = m.point_step * m.width + 8;  // and 8 at the end of each row
  m.is_bigendian = big_endian;
  m.data.assign(std::size_t{m.row_step} * m.height, 0);
  const auto put = [&](std::uint8_t* p, const void* v, std::size_t n) {
    std::memcpy(p, v, n);
    if (big_endian) std::reverse(p, p + n);
  };
  for (std::uint32_t r = 0; r < 2; ++r)
    for (std::uint32_t c = 0; c < 3; ++c) {
      std::uint8_t* p = m.data.data() + r * m.row_step + c * m.point_step;
      const double k = 3.0 * r + c;
      const double x = (r == 1 && c == 1) ? std::nan("") : k, y = 2 * k, z = -k;
      const std::uint16_t i = static_cast<std::uint16_t>(100 + k);
      const std::uint32_t t = static_cast<std::uint32_t>(1000000 * k);  // k ms
      put(p, &x, 8);
      put(p + 8, &y, 8);
      put(p + 16, &z, 8);
      put(p + 26, &i, 2);
      put(p + 28, &t, 4);
    }
  return m;
}

TEST(RosMessages, ReadsFloat64IntegerFieldsPaddingNanAndBigEndian) {
  for (bool be : {false, true}) {
    const CloudPoints p = from_cloud2(ouster_like(be), "/os_cloud");
    ASSERT_EQ(p.points.size(), 5u);  // the NaN point dropped
    EXPECT_EQ(p.dropped_invalid, 1u);
    const std::vector<float> xs = {0, 1, 2, 3, 5};
    for (std::size_t i = 0; i < 5; ++i) {
      EXPECT_EQ(p.points.x[i], xs[i]);
      EXPECT_EQ(p.points.y[i], 2 * xs[i]);
      EXPECT_EQ(p.points.intensity[i], 100 + xs[i]);
      EXPECT_NEAR(p.time[i], 1e-3 * xs[i], 1e-12);
    }
  }
}

TEST(RosMessages, MalformedCloudsAreBadInputNamingTheTopic) {
  const auto expect_bad = [](const sensor_msgs::PointCloud2& m, const std::string& needle) {
    try {
      from_cloud2(m, "/points, message 4");
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput);
      EXPECT_NE(std::string(e.what()).find("/points, message 4"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  sensor_msgs::PointCloud2 m = ouster_like(false);
  m.data.resize(10);
  expect_bad(m, "data holds 10 bytes");
  m = ouster_like(false);
  m.fields.erase(m.fields.begin() + 2);
  expect_bad(m, "no x, y and z");
  m = ouster_like(false);
  m.fields[3].offset = 35;
  expect_bad(m, "runs past point_step");
  m = ouster_like(false);
  m.fields[0].datatype = PointField::INT32;
  expect_bad(m, "not float32 or float64");
  m = ouster_like(false);
  m.fields[4].datatype = 42;
  expect_bad(m, "unknown datatype");
  m = ouster_like(false);
  m.row_step = 10;
  expect_bad(m, "row_step");
}

TEST(RosMessages, PosesAndCovariancesRoundTrip) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, -0.3, 1).normalized()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(1.5, -2, 0.25);
  EXPECT_TRUE(to_pose(to_pose_msg(p)).isApprox(p, 1e-12));
  EXPECT_TRUE(to_pose(to_transform_msg(p)).isApprox(p, 1e-12));
  EXPECT_FALSE(to_covariance(boost::array<double, 36>{}).has_value());
  PoseCovariance c = PoseCovariance::Identity() * 0.01;
  c(0, 1) = c(1, 0) = 0.002;
  const auto back = to_covariance(to_covariance_msg(c));
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(*back, c);
  geometry_msgs::Pose zero;  // an all-zero quaternion: no orientation
  EXPECT_TRUE(to_pose(zero).linear().isApprox(Eigen::Matrix3d::Identity()));
}

TEST(RosMessages, OdometryHeadingAndTime) {
  nav_msgs::Odometry o;
  o.header.stamp = to_ros_time(12.5);
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(2.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(3, 4, 0);
  o.pose.pose = to_pose_msg(p);
  const hw::OdometryReading r = to_odometry_reading(o);
  EXPECT_DOUBLE_EQ(r.x, 3);
  EXPECT_DOUBLE_EQ(r.y, 4);
  EXPECT_NEAR(r.heading, 2.5, 1e-12);
  EXPECT_DOUBLE_EQ(r.time, 12.5);
}

TEST(RosMessages, NavSatFixToTheLocalFrame) {
  MapFrame frame;
  frame.crs = MapFrame::Crs::wgs84;
  frame.origin_lon = 9.94;
  frame.origin_lat = 53.6;
  const MapProjection proj(frame);
  sensor_msgs::NavSatFix f;
  f.longitude = 9.94;
  f.latitude = 53.6 + 0.001;  // about 111 m north
  f.altitude = 42;
  f.status.status = sensor_msgs::NavSatStatus::STATUS_GBAS_FIX;
  f.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN;
  f.position_covariance[0] = 0.04;
  f.position_covariance[4] = 0.09;
  const auto fix = to_gps_fix(f, proj, 40, 3.0);
  ASSERT_TRUE(fix.has_value());
  EXPECT_NEAR(fix->x, 0, 1e-6);
  EXPECT_NEAR(fix->y, 111.3, 0.5);
  EXPECT_DOUBLE_EQ(fix->z, 2);
  EXPECT_NEAR(fix->sigma, std::sqrt(0.065), 1e-12);
  EXPECT_EQ(fix->quality, hw::GpsQuality::differential);
  f.status.status = sensor_msgs::NavSatStatus::STATUS_FIX;
  f.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_UNKNOWN;
  const auto standalone = to_gps_fix(f, proj, 40, 3.0);
  EXPECT_EQ(standalone->quality, hw::GpsQuality::standalone);
  EXPECT_DOUBLE_EQ(standalone->sigma, 3.0);
  f.status.status = sensor_msgs::NavSatStatus::STATUS_NO_FIX;
  EXPECT_FALSE(to_gps_fix(f, proj, 40, 3.0).has_value());
}

TEST(RosMessages, ImuHeadingIsEnuYaw) {
  sensor_msgs::Imu m;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()));
  m.orientation.w = q.w();
  m.orientation.x = q.x();
  m.orientation.y = q.y();
  m.orientation.z = q.z();
  m.orientation_covariance[8] = 0.0004;
  const hw::CompassReading r = to_compass_reading(m, 0.1, "/imu");
  EXPECT_NEAR(r.heading, M_PI / 6, 1e-9);
  EXPECT_NEAR(r.sigma, 0.02, 1e-12);
  m.orientation_covariance[0] = -1;
  EXPECT_THROW(to_compass_reading(m, 0.1, "/imu"), Error);
}

TEST(RosMessages, ImagesToRgb) {
  sensor_msgs::Image m;
  m.width = 2;
  m.height = 1;
  m.step = 8;  // padded rows
  m.encoding = sensor_msgs::image_encodings::BGR8;
  m.data = {1, 2, 3, 4, 5, 6, 0, 0};
  hw::RgbImage img = to_rgb_image(m, "/camera");
  EXPECT_EQ(img.pixels, (std::vector<std::uint8_t>{3, 2, 1, 6, 5, 4}));
  m.encoding = sensor_msgs::image_encodings::MONO8;
  m.step = 2;
  m.data = {7, 9};
  img = to_rgb_image(m, "/camera");
  EXPECT_EQ(img.pixels, (std::vector<std::uint8_t>{7, 7, 7, 9, 9, 9}));
  const sensor_msgs::Image back = to_image_msg(img, {});
  EXPECT_EQ(to_rgb_image(back, "x").pixels, img.pixels);
  m.encoding = "32FC1";
  EXPECT_THROW(to_rgb_image(m, "/camera"), Error);
  m.encoding = sensor_msgs::image_encodings::RGB8;
  m.data = {1};
  EXPECT_THROW(to_rgb_image(m, "/camera"), Error);
}

TEST(RosMessages, RosTimeRoundTrip) {
  for (double t : {0.0, 1.5, 1700000000.123456789, 12.999999999}) EXPECT_NEAR(to_seconds(to_ros_time(t)), t, 1e-6);
  EXPECT_EQ(to_ros_time(-1).sec, 0u);
}

}  // namespace
}  // namespace vantage::ros

namespace vantage::ros {
namespace {

TEST(RosObstacleAhead, TheNearestReturnInTheRobotsWayAtBodyHeight) {
  PointCloud p;
  const auto add = [&](float x, float y, float z) {
    p.x.push_back(x);
    p.y.push_back(y);
    p.z.push_back(z);
  };
  add(3.0f, 0.1f, 0.5f);   // in the way
  add(2.0f, 0.9f, 0.5f);   // beside it
  add(1.5f, 0.0f, 0.05f);  // the ground
  add(1.0f, 0.0f, 2.0f);   // overhead
  add(-1.0f, 0.0f, 0.5f);  // behind
  add(9.0f, 0.0f, 0.5f);   // too far
  const auto o = obstacle_ahead(p, {});
  ASSERT_TRUE(o.has_value());
  EXPECT_FLOAT_EQ(static_cast<float>(o->x()), 3.0f);
  EXPECT_FLOAT_EQ(static_cast<float>(o->y()), 0.1f);
  BodyShape wide;
  wide.half_width = 1.0;
  EXPECT_FLOAT_EQ(static_cast<float>(obstacle_ahead(p, wide)->x()), 2.0f);
  EXPECT_FALSE(obstacle_ahead(PointCloud{}, {}).has_value());
}

}  // namespace
}  // namespace vantage::ros
