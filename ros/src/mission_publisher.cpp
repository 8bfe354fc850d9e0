// MissionPublisher (mission_publisher.hpp): the mission's state as ROS messages for RViz.
#include "vantage/ros/mission_publisher.hpp"

#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <cmath>

#include "ros_init.hpp"
#include "vantage/hw/sensors.hpp"
#include "vantage/ros/messages.hpp"

namespace vantage::ros {

namespace {

geometry_msgs::Point point(double x, double y, double z) {
  geometry_msgs::Point p;
  p.x = x;
  p.y = y;
  p.z = z;
  return p;
}

std_msgs::ColorRGBA colour(float r, float g, float b, float a = 1) {
  std_msgs::ColorRGBA c;
  c.r = r;
  c.g = g;
  c.b = b;
  c.a = a;
  return c;
}

}  // namespace

struct MissionPublisher::Impl {
  std::string frame;
  std::unique_ptr<::ros::NodeHandle> nh;
  ::ros::Publisher tour, views, path, paths, scan, occupied, frontier, nbv;
  std::unique_ptr<tf2_ros::StaticTransformBroadcaster> tf;
  visualization_msgs::MarkerArray driven;

  std_msgs::Header header() const {
    std_msgs::Header h;
    h.stamp = ::ros::Time::now();
    h.frame_id = frame;
    return h;
  }
  nav_msgs::Path as_path(const std::vector<Point2>& pts) const {
    nav_msgs::Path p;
    p.header = header();
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Point2 d = pts[std::min(i + 1, pts.size() - 1)] - pts[i + 1 < pts.size() ? i : (i > 0 ? i - 1 : 0)];
      Pose T = Pose::Identity();
      T.linear() = Eigen::AngleAxisd(std::atan2(d.y(), d.x()), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      T.translation() = Eigen::Vector3d(pts[i].x(), pts[i].y(), 0);
      geometry_msgs::PoseStamped s;
      s.header = p.header;
      s.pose = to_pose_msg(T);
      p.poses.push_back(s);
    }
    return p;
  }
};

MissionPublisher::MissionPublisher(std::string map_frame) : impl_(std::make_unique<Impl>()) {
  ensure_ros_init("vantage_mission");
  if (!::ros::master::check())
    throw hw::DeviceError("ROS", hw::DeviceFault::not_ready,
                          "--publish: no ROS master at " + ::ros::master::getURI() + " (is roscore running?)");
  Impl& m = *impl_;
  m.frame = std::move(map_frame);
  m.nh = std::make_unique<::ros::NodeHandle>();
  m.tour = m.nh->advertise<nav_msgs::Path>("/vantage/tour", 1, true);
  m.views = m.nh->advertise<visualization_msgs::MarkerArray>("/vantage/views", 1, true);
  m.path = m.nh->advertise<nav_msgs::Path>("/vantage/path", 1, true);
  m.paths = m.nh->advertise<visualization_msgs::MarkerArray>("/vantage/paths", 1, true);
  m.scan = m.nh->advertise<sensor_msgs::PointCloud2>("/vantage/scan", 16, true);
  m.occupied = m.nh->advertise<sensor_msgs::PointCloud2>("/vantage/voxels/occupied", 1, true);
  m.frontier = m.nh->advertise<sensor_msgs::PointCloud2>("/vantage/voxels/frontier", 1, true);
  m.nbv = m.nh->advertise<visualization_msgs::MarkerArray>("/vantage/nbv", 1, true);
  m.tf = std::make_unique<tf2_ros::StaticTransformBroadcaster>();
}

MissionPublisher::~MissionPublisher() = default;

void MissionPublisher::tour(const std::vector<Point2>& views) {
  Impl& m = *impl_;
  m.tour.publish(m.as_path(views));
  visualization_msgs::MarkerArray a;
  for (std::size_t i = 0; i < views.size(); ++i) {
    visualization_msgs::Marker k;
    k.header = m.header();
    k.ns = "views";
    k.id = static_cast<int>(i);
    k.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
    k.pose.position = point(views[i].x(), views[i].y(), 2.0);
    k.pose.orientation.w = 1;
    k.scale.z = 1.5;
    k.color = colour(1, 1, 1);
    k.text = std::to_string(i + 1);
    a.markers.push_back(k);
  }
  m.views.publish(a);
}

void MissionPublisher::path(const std::vector<Point2>& pts) {
  Impl& m = *impl_;
  m.path.publish(m.as_path(pts));
  visualization_msgs::Marker k;
  k.header = m.header();
  k.ns = "driven";
  k.id = static_cast<int>(m.driven.markers.size());
  k.type = visualization_msgs::Marker::LINE_STRIP;
  k.pose.orientation.w = 1;
  k.scale.x = 0.3;
  k.color = colour(0.2f, 0.6f, 1.0f);
  for (const Point2& p : pts) k.points.push_back(point(p.x(), p.y(), 0.1));
  m.driven.markers.push_back(k);
  m.paths.publish(m.driven);
}

void MissionPublisher::scan(std::int64_t id, const Pose& T_world_scan, const PointCloud& points) {
  Impl& m = *impl_;
  geometry_msgs::TransformStamped t;
  t.header = m.header();
  t.child_frame_id = "vantage_scan_" + std::to_string(id);
  t.transform = to_transform_msg(T_world_scan);
  m.tf->sendTransform(t);  // static: every scan's frame stays for RViz
  std_msgs::Header h = m.header();
  h.frame_id = t.child_frame_id;
  m.scan.publish(to_cloud2(points, h));
}

void MissionPublisher::voxels(const PointCloud& occupied, const PointCloud& frontier, double /*voxel_size*/) {
  Impl& m = *impl_;
  m.occupied.publish(to_cloud2(occupied, m.header()));
  m.frontier.publish(to_cloud2(frontier, m.header()));
}

void MissionPublisher::candidates(const std::vector<Eigen::Vector3d>& where, const std::vector<std::int64_t>& gains,
                                  const std::vector<double>& scores, const std::optional<Eigen::Vector3d>& chosen) {
  Impl& m = *impl_;
  visualization_msgs::MarkerArray a;
  visualization_msgs::Marker clear;
  clear.action = visualization_msgs::Marker::DELETEALL;
  a.markers.push_back(clear);
  double top = 0;
  for (double s : scores) top = std::max(top, s);
  visualization_msgs::Marker k;
  k.header = m.header();
  k.ns = "candidates";
  k.id = 0;
  k.type = visualization_msgs::Marker::SPHERE_LIST;
  k.pose.orientation.w = 1;
  k.scale.x = k.scale.y = k.scale.z = 0.6;
  for (std::size_t i = 0; i < where.size(); ++i) {
    k.points.push_back(point(where[i].x(), where[i].y(), where[i].z()));
    const float f = i < scores.size() && top > 0 ? static_cast<float>(std::max(0.0, scores[i]) / top) : 0.f;
    k.colors.push_back(colour(f, 0.2f, 1 - f, 0.8f));  // blue (nothing to gain) to red (the most)
  }
  a.markers.push_back(k);
  // The gains (targets resolved) of the ten best candidates by gain, as text above them.
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < where.size() && i < gains.size(); ++i) order.push_back(i);
  const std::size_t shown = std::min<std::size_t>(10, order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(shown), order.end(),
                    [&](std::size_t a, std::size_t b) { return gains[a] > gains[b]; });
  for (std::size_t r = 0; r < shown; ++r) {
    const std::size_t i = order[r];
    visualization_msgs::Marker t;
    t.header = k.header;
    t.ns = "gains";
    t.id = static_cast<int>(r);
    t.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
    t.pose.position = point(where[i].x(), where[i].y(), where[i].z() + 1.5);
    t.pose.orientation.w = 1;
    t.scale.z = 1.2;
    t.color = colour(1, 1, 1);
    t.text = std::to_string(gains[i]);
    a.markers.push_back(t);
  }
  if (chosen) {
    visualization_msgs::Marker c;
    c.header = k.header;
    c.ns = "chosen";
    c.id = 1;
    c.type = visualization_msgs::Marker::ARROW;
    c.points = {point(chosen->x(), chosen->y(), chosen->z() + 6), point(chosen->x(), chosen->y(), chosen->z() + 0.5)};
    c.pose.orientation.w = 1;
    c.scale.x = 0.4;
    c.scale.y = 0.8;
    c.color = colour(1, 0.9f, 0);
    a.markers.push_back(c);
  }
  m.nbv.publish(a);
}

}  // namespace vantage::ros
