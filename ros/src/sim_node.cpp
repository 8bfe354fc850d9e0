// serve_simulator (sim_node.hpp): the simulator behind the interfaces RosRobot uses.
#include "vantage/ros/sim_node.hpp"

#include <actionlib/server/simple_action_server.h>
#include <move_base_msgs/MoveBaseAction.h>
#include <nav_msgs/Path.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>
#include <std_msgs/UInt64.h>
#include <vantage_msgs/WifiScan.h>

#include <cmath>
#include <cstdio>

#include "ros_init.hpp"
#include "sim_protocol.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/ros/messages.hpp"
#include "vantage/storage/site_projection.hpp"

namespace vantage::ros {

namespace {

using Server = actionlib::SimpleActionServer<move_base_msgs::MoveBaseAction>;

Pose planar(double x, double y, double heading) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(x, y, 0);
  return p;
}

class Node {
 public:
  Node(hw::Simulator& sim, const MapFrame& frame, const SimNodeOptions& o)
      : sim_(sim), o_(o), names_(o.names), projection_(o.names.geodetic_frame(frame)) {
    nh_.setCallbackQueue(&queue_);
    nh_.setParam(kClockOriginParam, static_cast<int>(origin_));
    // Every step's feedback reaches the reader (actionlib's default queue drops under load).
    nh_.setParam("/" + names_.move_base_action + "/actionlib_server_pub_queue_size", 0);
    // Deep queues: the node drives faster than a reader takes the steps, and a step lost is
    // a step the reader's localization misses.
    odom_ = nh_.advertise<nav_msgs::Odometry>(names_.odom_topic, 100000);
    truth_ = nh_.advertise<nav_msgs::Odometry>(names_.ground_truth_topic, 100);
    fix_ = nh_.advertise<sensor_msgs::NavSatFix>(names_.fix_topic, 100000);
    imu_ = nh_.advertise<sensor_msgs::Imu>(names_.imu_topic, 100000);
    image_ = nh_.advertise<sensor_msgs::Image>(names_.image_topic, 2, /*latch=*/true);
    wifi_ = nh_.advertise<vantage_msgs::WifiScan>(names_.wifi_topic, 10, /*latch=*/true);
    cloud_ = nh_.advertise<sensor_msgs::PointCloud2>(names_.cloud_topic, 4);
    clock_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    plan_sub_ = nh_.subscribe<nav_msgs::Path>(names_.plan_topic, 4, [this](const nav_msgs::Path::ConstPtr& p) { plan_ = *p; });
    ack_sub_ = nh_.subscribe<std_msgs::UInt64>(kStepAckTopic, 0, [this](const std_msgs::UInt64::ConstPtr& m) { acked_ = m->data; });
    // The settings service first: a reader that finds the Trigger one finds it too.
    if (!names_.scan_settings_service.empty())
      settings_srv_ = nh_.advertiseService<vantage_msgs::Scan::Request, vantage_msgs::Scan::Response>(
          names_.scan_settings_service, [this](vantage_msgs::Scan::Request& req, vantage_msgs::Scan::Response& res) {
            scan(scan_settings(req), res.success, res.message);
            return true;
          });
    scan_srv_ = nh_.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
        names_.scan_service, [this](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
          scan(o_.scan, res.success, res.message);
          return true;
        });
    server_ = std::make_unique<Server>(nh_, names_.move_base_action, false);
    server_->start();
    geometry_msgs::TransformStamped mount;
    mount.header.stamp = stamp();
    mount.header.frame_id = names_.base_frame;
    mount.child_frame_id = names_.scanner_frame;
    mount.transform = to_transform_msg(mount_pose());
    static_tf_.sendTransform(mount);
    publish(true);
  }

  void run(const std::atomic<bool>& stop) {
    ::ros::WallTime last = ::ros::WallTime::now();
    while (!stop && ::ros::ok()) {
      queue_.callAvailable(::ros::WallDuration(0.01));
      if (server_->isNewGoalAvailable()) drive(*server_->acceptNewGoal());
      // At rest the robot's clock stands still; its odometry, tf and clock are published
      // again ten times a second of wall time, for nodes that join later.
      if ((::ros::WallTime::now() - last).toSec() >= 0.1) {
        publish(false);
        last = ::ros::WallTime::now();
      }
    }
    if (server_->isActive()) server_->setAborted(move_base_msgs::MoveBaseResult(), "the simulator stopped");
  }

 private:
  /// Robot time as a ROS stamp: whole seconds of origin plus the simulator's nanoseconds
  /// (its clock runs on a nanosecond grid), so that a reader gets the time back to the bit.
  ::ros::Time stamp_of(double t) const { return stamp_of_ns(ns_of_seconds(t), origin_); }
  ::ros::Time stamp() const { return stamp_of(sim_.time()); }

  /// Odometry, tf and the clock always; the absolute sensors once a second, or when `all`
  /// (after a goal or a scan) with the panorama and WiFi too.
  void publish(bool all) {
    const ::ros::Time t = stamp();
    rosgraph_msgs::Clock c;
    c.clock = t;
    clock_.publish(c);
    const hw::OdometryReading r = sim_.odometry().read();
    nav_msgs::Odometry o;
    o.header.stamp = t;
    o.header.frame_id = names_.odom_frame;
    o.child_frame_id = names_.base_frame;
    o.pose.pose = to_pose_msg(planar(r.x, r.y, r.heading));
    odom_.publish(o);
    if (t != last_tf_) {  // tf2 warns of a transform sent twice for one stamp
      geometry_msgs::TransformStamped tf;
      tf.header = o.header;
      tf.child_frame_id = names_.base_frame;
      tf.transform = to_transform_msg(planar(r.x, r.y, r.heading));
      tf_.sendTransform(tf);
      last_tf_ = t;
    }
    nav_msgs::Odometry truth;
    truth.header.stamp = t;
    truth.header.frame_id = names_.map_frame;
    truth.child_frame_id = names_.base_frame;
    truth.pose.pose = to_pose_msg(sim_.true_pose());
    truth_.publish(truth);
    if (all || t != last_absolute_) {  // every step: a reading is a function of its time
      last_absolute_ = t;
      publish_gps(t);
      const hw::CompassReading h = sim_.compass().read();
      sensor_msgs::Imu imu;
      imu.header.stamp = t;
      imu.header.frame_id = names_.base_frame;
      const Eigen::Quaterniond q(Eigen::AngleAxisd(h.heading, Eigen::Vector3d::UnitZ()));
      imu.orientation.w = q.w();
      imu.orientation.x = q.x();
      imu.orientation.y = q.y();
      imu.orientation.z = q.z();
      imu.orientation_covariance[0] = imu.orientation_covariance[4] = 1e-4;
      imu.orientation_covariance[8] = h.sigma * h.sigma;
      imu.angular_velocity_covariance[0] = -1;  // no rates
      imu.linear_acceleration_covariance[0] = -1;
      imu_.publish(imu);
    }
    if (all) {
      std_msgs::Header h;
      h.stamp = t;
      h.frame_id = names_.base_frame;
      image_.publish(to_image_msg(sim_.camera().capture(), h));
      vantage_msgs::WifiScan w;
      w.header = h;
      for (const auto& ap : sim_.wifi().scan()) {
        w.bssid.push_back(ap.ap_id);
        w.rssi_dbm.push_back(static_cast<float>(ap.rssi_dbm));
      }
      wifi_.publish(w);
    }
  }

  void publish_gps(const ::ros::Time& t) {
    sensor_msgs::NavSatFix f;
    f.header.stamp = t;
    f.header.frame_id = names_.base_frame;
    const auto fix = sim_.gps().read();
    if (!fix) {
      f.status.status = sensor_msgs::NavSatStatus::STATUS_NO_FIX;
      f.latitude = f.longitude = f.altitude = std::nan("");
    } else {
      const Point2 ll = projection_.to_input({fix->x, fix->y});
      f.longitude = ll.x();
      f.latitude = ll.y();
      f.altitude = fix->z + names_.datum_alt;
      f.status.status = fix->quality == hw::GpsQuality::differential ? sensor_msgs::NavSatStatus::STATUS_GBAS_FIX
                                                                      : sensor_msgs::NavSatStatus::STATUS_FIX;
      f.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN;
      f.position_covariance[0] = f.position_covariance[4] = fix->sigma * fix->sigma;
      f.position_covariance[8] = 4 * fix->sigma * fix->sigma;
    }
    f.status.service = sensor_msgs::NavSatStatus::SERVICE_GPS;
    fix_.publish(f);
  }

  /// base_link -> scanner: the simulator's height, o_.scanner_mount's rotation and offset.
  Pose mount_pose() const {
    Pose m = o_.scanner_mount;
    m.translation().z() = sim_.scanner().mount_height();
    return m;
  }
  /// The simulator's points (base_link's axes at the scanner's height) in the mount's frame.
  PointCloud in_mount_frame(PointCloud c) const {
    Pose m = o_.scanner_mount;
    m.translation().z() = 0;
    move_cloud(c, m.inverse());
    return c;
  }

  /// One scan with `settings`, its cloud published before the answer is set.
  void scan(const hw::ScanSettings& settings, std::uint8_t& success, std::string& message) {
    try {
      const hw::ScanResult r = sim_.scanner().scan(settings);
      std_msgs::Header h;
      h.stamp = stamp_of(r.start_time);
      h.frame_id = names_.scanner_frame;
      cloud_.publish(to_cloud2(in_mount_frame(r.cloud), h, &r.timestamp));
      publish(true);
      success = true;
      message = format_scan_answer(ns_of_seconds(r.start_time), ns_of_seconds(sim_.time()));
    } catch (const std::exception& e) {  // a DeviceError, or settings out of range (BadInput)
      success = false;
      message = e.what();
    }
  }

  void drive(const move_base_msgs::MoveBaseGoal& goal) {
    const Point2 target(goal.target_pose.pose.position.x, goal.target_pose.pose.position.y);
    // The path sent before the goal, matched by stamp (another topic: it may come late).
    const ::ros::WallTime until = ::ros::WallTime::now() + ::ros::WallDuration(1.0);
    const auto matched = [&] { return plan_ && plan_->header.stamp == goal.target_pose.header.stamp; };
    while (!goal.target_pose.header.stamp.isZero() && !matched() && ::ros::WallTime::now() < until)
      queue_.callAvailable(::ros::WallDuration(0.005));
    std::vector<Point2> path;
    if (matched() && !plan_->poses.empty()) {
      for (const auto& p : plan_->poses) path.emplace_back(p.pose.position.x, p.pose.position.y);
      if ((path.back() - target).norm() > 1e-6) path.clear();
    }
    if (path.empty()) path = {sim_.true_pose().translation().head<2>(), target};
    // Paced to the wall clock when /vantage_sim/real_time_factor > 0 (1: real time, for
    // RViz or a person watching); at 0 as fast as it computes (a mission on loopback).
    double factor = o_.real_time_factor;
    nh_.param("/vantage_sim/real_time_factor", factor, factor);
    const ::ros::WallTime wall0 = ::ros::WallTime::now();
    const double sim0 = sim_.time();
    hw::FollowOptions opts;
    opts.speed = o_.speed;
    std::size_t steps = 0;
    acked_ = 0;
    opts.on_progress = [&](double, double) {
      ++steps;
      if (factor > 0) {
        const ::ros::WallTime due = wall0 + ::ros::WallDuration((sim_.time() - sim0) / factor);
        const ::ros::WallTime now = ::ros::WallTime::now();
        if (due > now) (due - now).sleep();
      }
      publish(false);
      move_base_msgs::MoveBaseFeedback fb;
      fb.base_position.header.stamp = stamp();
      fb.base_position.header.frame_id = names_.map_frame;
      fb.base_position.pose = to_pose_msg(sim_.true_pose());
      server_->publishFeedback(fb);
      queue_.callAvailable(::ros::WallDuration(0));
      // A Vantage reader (it acknowledges each step) gets every step before the next: the
      // node never runs ahead of the mission it drives for. Others are not waited for.
      if (ack_sub_.getNumPublishers() > 0) {
        const ::ros::WallTime give_up = ::ros::WallTime::now() + ::ros::WallDuration(kStepAckTimeout);
        while (acked_ < steps && ::ros::ok() && !server_->isPreemptRequested() && ::ros::WallTime::now() < give_up)
          queue_.callAvailable(::ros::WallDuration(0.001));
      }
      return !server_->isPreemptRequested() && ::ros::ok();
    };
    const hw::FollowResult r = sim_.follow(path, opts);
    publish(true);
    const std::string text = format_goal_report(r, steps, ns_of_seconds(sim_.time()));
    const move_base_msgs::MoveBaseResult result;
    if (r.status == hw::FollowStatus::arrived) server_->setSucceeded(result, text);
    else if (r.status == hw::FollowStatus::blocked) server_->setAborted(result, text);
    else server_->setPreempted(result, text);
  }

  hw::Simulator& sim_;
  SimNodeOptions o_;
  std::int64_t origin_ = o_.clock_origin;
  const RosConfig& names_;
  MapProjection projection_;
  ::ros::NodeHandle nh_;
  ::ros::CallbackQueue queue_;
  ::ros::Publisher odom_, truth_, fix_, imu_, image_, wifi_, cloud_, clock_;
  ::ros::Subscriber plan_sub_, ack_sub_;
  std::uint64_t acked_ = 0;  ///< steps of the current goal the reader has taken
  ::ros::ServiceServer scan_srv_, settings_srv_;
  std::unique_ptr<Server> server_;
  tf2_ros::TransformBroadcaster tf_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
  std::optional<nav_msgs::Path> plan_;
  ::ros::Time last_absolute_;
  ::ros::Time last_tf_;
};

}  // namespace

void serve_simulator(hw::Simulator& sim, const MapFrame& frame, const SimNodeOptions& options,
                     const std::atomic<bool>& stop) {
  options.names.validate();
  options.scan.validate();
  ensure_ros_init("vantage_sim");
  if (!::ros::master::check())
    throw hw::DeviceError("ROS", hw::DeviceFault::not_ready,
                          "no ROS master at " + ::ros::master::getURI() + " (is roscore running? ROS_MASTER_URI)");
  Node node(sim, frame, options);
  if (options.ready) options.ready();
  node.run(stop);
}

}  // namespace vantage::ros
