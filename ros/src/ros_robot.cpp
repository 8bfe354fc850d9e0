// RosRobot (ros_robot.hpp): hw::Robot over ROS 1, on a private callback queue.
#include "vantage/ros/ros_robot.hpp"

#include <actionlib/client/simple_action_client.h>
#include <move_base_msgs/MoveBaseAction.h>
#include <nav_msgs/Path.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <std_msgs/UInt64.h>
#include <vantage_msgs/WifiScan.h>

#include <atomic>
#include <deque>
#include <cmath>
#include <cstdio>
#include <functional>

#include "ros_init.hpp"
#include "sim_protocol.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/ros/messages.hpp"
#include "vantage/ros/obstacle_ahead.hpp"
#include "vantage/storage/site_projection.hpp"

namespace vantage::ros {

namespace {

using MoveBaseClient = actionlib::SimpleActionClient<move_base_msgs::MoveBaseAction>;

double polyline_length(const std::vector<Point2>& p) {
  double s = 0;
  for (std::size_t i = 1; i < p.size(); ++i) s += (p[i] - p[i - 1]).norm();
  return s;
}

geometry_msgs::PoseStamped pose_stamped(const Point2& p, double heading, const std::string& frame, const ::ros::Time& t) {
  geometry_msgs::PoseStamped m;
  m.header.frame_id = frame;
  m.header.stamp = t;
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.x(), p.y(), 0);
  m.pose = to_pose_msg(T);
  return m;
}

}  // namespace

struct RosRobot::Impl final : hw::Scanner, hw::Odometry, hw::OmniCamera {
  RosConfig cfg;
  MapProjection projection;
  ::ros::CallbackQueue queue;
  std::unique_ptr<::ros::NodeHandle> nh;
  ::ros::Subscriber odom_sub, fix_sub, imu_sub, image_sub, wifi_sub, cloud_sub, truth_sub;
  ::ros::Publisher plan_pub, ack_pub;
  ::ros::ServiceClient scan_client;
  /// The scan that takes settings, when the robot serves it (checked once at connect).
  std::optional<::ros::ServiceClient> settings_client;
  std::unique_ptr<MoveBaseClient> move_base;
  std::unique_ptr<tf2_ros::Buffer> tf;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener;
  std::atomic<bool> stop_requested{false};
  std::int64_t clock_origin = 0;  ///< ROS seconds of robot time 0 (the simulator's; 0 for a real robot)

  // The robot's "now": the stamp of the control step whose feedback is being handled, or of
  // the last answer (a goal's end, a scan's). Readings are the latest at or before it, so
  // that a reader sees the step it is at even when the base has run ahead (the simulator
  // drives faster than the feedback is read). With the simulator (it says so with
  // /vantage_sim/clock_origin) every sensor publishes at every step and a read waits for
  // the one of this step; a real robot's latest reading is taken as it is.
  ::ros::Time cursor;
  bool synchronous = false;
  struct Odom {
    nav_msgs::Odometry msg;
    double distance = 0;  ///< metres along the odometry's positions up to it
  };
  std::deque<Odom> odoms;
  std::deque<sensor_msgs::NavSatFix> fixes;
  std::deque<sensor_msgs::Imu> imus;
  std::optional<nav_msgs::Odometry> odom, truth;  ///< the latest
  sensor_msgs::Image::ConstPtr image;
  std::optional<vantage_msgs::WifiScan> wifi_msg;
  sensor_msgs::PointCloud2::ConstPtr cloud;
  // Odometry::reset() as an offset on the readings (no standard reset service), and the
  // distance integrated from the odometry's positions since the reset.
  Eigen::Vector3d offset{0, 0, 0};  ///< x, y, heading of the frame the readings are moved by
  double distance_at_reset = 0;
  std::optional<Eigen::Vector2d> last_xy;
  std::optional<double> mount;
  /// The scanner's frame in base_link's, from tf. Vantage's scanner frame is base_link's
  /// axes at the scanner's height: a cloud is turned by the mount's rotation and moved by
  /// its horizontal offset into it (a tilted, yawed or upside-down scanner, or one ahead of
  /// the axle, gives the world the right points; only the ray origin the voxel model carves
  /// from stays above base_link).
  Pose mount_pose = Pose::Identity();

  Impl(const RosConfig& c, const MapFrame& frame) : cfg(c), projection(c.geodetic_frame(frame)) {
    cfg.validate();
    ensure_ros_init("vantage_robot");
    if (!::ros::master::check())
      throw hw::DeviceError("ROS", hw::DeviceFault::not_ready,
                            "no ROS master at " + ::ros::master::getURI() + " (is roscore running? ROS_MASTER_URI)");
    nh = std::make_unique<::ros::NodeHandle>();
    nh->setCallbackQueue(&queue);
    // Unbounded queues (0): the simulator drives faster than the steps are read, and a step
    // lost is one the mission's localization misses.
    odom_sub = nh->subscribe<nav_msgs::Odometry>(cfg.odom_topic, 0, [this](const nav_msgs::Odometry::ConstPtr& m) {
      if (odom && m->header.stamp == odom->header.stamp) return;  // the same step again
      if (last_xy) total_distance += (Eigen::Vector2d(m->pose.pose.position.x, m->pose.pose.position.y) - *last_xy).norm();
      last_xy = Eigen::Vector2d(m->pose.pose.position.x, m->pose.pose.position.y);
      odom = *m;
      keep(odoms, Odom{*m, total_distance});
    });
    fix_sub = nh->subscribe<sensor_msgs::NavSatFix>(cfg.fix_topic, 0, [this](const sensor_msgs::NavSatFix::ConstPtr& m) { keep(fixes, *m); });
    imu_sub = nh->subscribe<sensor_msgs::Imu>(cfg.imu_topic, 0, [this](const sensor_msgs::Imu::ConstPtr& m) { keep(imus, *m); });
    image_sub = nh->subscribe<sensor_msgs::Image>(cfg.image_topic, 2, [this](const sensor_msgs::Image::ConstPtr& m) { image = m; });
    wifi_sub = nh->subscribe<vantage_msgs::WifiScan>(cfg.wifi_topic, 10, [this](const vantage_msgs::WifiScan::ConstPtr& m) { wifi_msg = *m; });
    cloud_sub = nh->subscribe<sensor_msgs::PointCloud2>(cfg.cloud_topic, 4, [this](const sensor_msgs::PointCloud2::ConstPtr& m) { cloud = m; });
    truth_sub = nh->subscribe<nav_msgs::Odometry>(cfg.ground_truth_topic, 10, [this](const nav_msgs::Odometry::ConstPtr& m) { truth = *m; });
    plan_pub = nh->advertise<nav_msgs::Path>(cfg.plan_topic, 1, /*latch=*/true);

    scan_client = nh->serviceClient<std_srvs::Trigger>(cfg.scan_service);
    tf = std::make_unique<tf2_ros::Buffer>();
    tf_listener = std::make_unique<tf2_ros::TransformListener>(*tf, *nh, /*spin_thread=*/false);
    move_base = std::make_unique<MoveBaseClient>(*nh, cfg.move_base_action, /*spin_thread=*/false);
    wait_until([&] { return move_base->isServerConnected(); }, cfg.connect_timeout_s, "drive", hw::DeviceFault::not_ready,
               "no move_base action server on '" + cfg.move_base_action + "'");
    if (!scan_client.waitForExistence(::ros::Duration(cfg.connect_timeout_s)))
      throw hw::DeviceError("scanner", hw::DeviceFault::not_ready, "no scan service " + cfg.scan_service);
    // The simulator advertises the settings service before the Trigger one.
    if (!cfg.scan_settings_service.empty() && ::ros::service::exists(cfg.scan_settings_service, false))
      settings_client = nh->serviceClient<vantage_msgs::Scan>(cfg.scan_settings_service);
    // The simulator says so with its clock's origin (it is up once its action server is).
    int origin = 0;
    synchronous = nh->getParam(kClockOriginParam, origin);
    clock_origin = origin;
    if (synchronous) {
      ack_pub = nh->advertise<std_msgs::UInt64>(kStepAckTopic, 0);
      wait_until([&] { return ack_pub.getNumSubscribers() > 0; }, cfg.connect_timeout_s, "drive",
                 hw::DeviceFault::not_ready, "the simulator did not subscribe to " + std::string(kStepAckTopic));
    }
    wait_until([&] { return odom.has_value(); }, cfg.connect_timeout_s, "odometry", hw::DeviceFault::not_ready,
               "nothing on " + cfg.odom_topic);
    cursor = odom->header.stamp;
  }

  template <class T>
  void keep(std::deque<T>& q, T m) {
    q.push_back(std::move(m));
    while (q.size() > 4096 && !in_follow) q.pop_front();
  }
  static const ::ros::Time& stamp_of(const Odom& o) { return o.msg.header.stamp; }
  template <class M>
  static const ::ros::Time& stamp_of(const M& m) { return m.header.stamp; }

  /// The latest message at or before the cursor; with the simulator, after waiting for the
  /// one of the cursor's step. nullptr when there is none.
  template <class T>
  const T* at_cursor(std::deque<T>& q, const char* device, const std::string& topic) {
    spin(0);
    if (synchronous)
      wait_until([&] { return !q.empty() && stamp_of(q.back()) >= cursor; }, cfg.sensor_timeout_s, device,
                 hw::DeviceFault::timeout, "nothing on " + topic + " for the robot's time");
    const T* best = nullptr;
    for (const T& m : q)
      if (stamp_of(m) <= cursor) best = &m;
    return best ? best : (q.empty() || synchronous ? nullptr : &q.front());
  }

  /// Robot seconds of a stamp (sim_protocol.hpp: back to the bit from the simulator).
  double seconds(const ::ros::Time& t) const { return seconds_of_ns(ns_of_stamp(t, clock_origin)); }
  ::ros::Time ros_time_of(std::int64_t ns) const { return stamp_of_ns(ns, clock_origin); }

  void spin(double seconds) { queue.callAvailable(::ros::WallDuration(seconds)); }

  /// Spins until `done` or `timeout` wall seconds; DeviceError(device, fault, what) then.
  void wait_until(const std::function<bool()>& done, double timeout, const char* device, hw::DeviceFault fault,
                  const std::string& what) {
    const ::ros::WallTime end = ::ros::WallTime::now() + ::ros::WallDuration(timeout);
    while (!done()) {
      if (!::ros::ok()) throw hw::DeviceError(device, hw::DeviceFault::hardware, "ROS shut down");
      if (::ros::WallTime::now() > end) throw hw::DeviceError(device, fault, what + " within " + std::to_string(timeout) + " s");
      spin(0.01);
    }
  }

  /// Waits until the odometry has caught up with `stamp` (messages on different topics
  /// arrive in no set order).
  void sync_odometry(const ::ros::Time& stamp) {
    wait_until([&] { return odom && odom->header.stamp >= stamp; }, cfg.sensor_timeout_s, "odometry",
               hw::DeviceFault::timeout, "no odometry as recent as the last answer");
    cursor = std::max(cursor, synchronous ? stamp : odom->header.stamp);
  }

  double now() const { return seconds(cursor); }

  // ---- drive ------------------------------------------------------------------------------
  hw::FollowResult follow(const std::vector<Point2>& path, const hw::FollowOptions& options) {
    if (path.size() < 2) throw bad_input("follow: a path needs at least 2 points");
    options.validate();
    stop_requested = false;
    const double total = polyline_length(path), t0 = now();
    const ::ros::Time stamp = to_ros_time(to_seconds(odom->header.stamp) + 1e-6 * static_cast<double>(++goal_count));
    std::vector<std::size_t> goals;  // indices of the waypoints sent as goals
    if (cfg.send_path) {
      nav_msgs::Path plan;
      plan.header.frame_id = cfg.map_frame;
      plan.header.stamp = stamp;  // the goal carries the same stamp: the base matches them
      for (std::size_t i = 0; i < path.size(); ++i) {
        const Point2 d = path[std::min(i + 1, path.size() - 1)] - path[i == path.size() - 1 ? i - 1 : i];
        plan.poses.push_back(pose_stamped(path[i], std::atan2(d.y(), d.x()), cfg.map_frame, stamp));
      }
      plan_pub.publish(plan);
      goals.push_back(path.size() - 1);
    } else {
      for (std::size_t i = 1; i < path.size(); ++i) goals.push_back(i);
    }
    hw::FollowResult out;
    double before = 0;  // metres of the legs already done
    for (std::size_t g : goals) {
      const Point2 from = cfg.send_path ? path.front() : path[g - 1];
      const Point2 d = path[g] - path[g - 1];
      move_base_msgs::MoveBaseGoal goal;
      goal.target_pose = pose_stamped(path[g], std::atan2(d.y(), d.x()), cfg.map_frame, stamp);
      bool keep_going = true;
      // Progress, one call per control step of the base: its feedback messages, handled
      // here and never inside a callback (a read spins the queue). The simulator's feedback
      // is stamped with its step, and its odometry of that step came first: each step
      // becomes the robot's "now" in turn, so that what on_progress reads is what it reads
      // in process.
      std::deque<move_base_msgs::MoveBaseFeedback> feedback;
      move_base->sendGoal(goal, MoveBaseClient::SimpleDoneCallback(), MoveBaseClient::SimpleActiveCallback(),
                          [&](const move_base_msgs::MoveBaseFeedbackConstPtr& f) { feedback.push_back(*f); });
      in_follow = true;
      if (g == goals.front()) distance_at_start = odometer();
      std::size_t steps = 0;
      const auto take_steps = [&] {
        while (!feedback.empty()) {
          const move_base_msgs::MoveBaseFeedback f = feedback.front();
          feedback.pop_front();
          ++steps;
          sync_odometry(synchronous ? f.base_position.header.stamp : odom->header.stamp);
          const Point2 at(f.base_position.pose.position.x, f.base_position.pose.position.y);
          const double done = cfg.send_path ? std::min(total, odometer() - distance_at_start)
                                            : before + std::min((path[g] - from).norm(), (at - from).norm());
          if (options.on_progress && !options.on_progress(done, total)) keep_going = false;
          if (synchronous) {  // the simulator takes its next step once this one is read
            std_msgs::UInt64 ack;
            ack.data = steps;
            ack_pub.publish(ack);
          }
        }
      };
      const ::ros::WallTime started = ::ros::WallTime::now();
      while (!move_base->getState().isDone()) {
        take_steps();
        if (!::ros::ok()) throw hw::DeviceError("drive", hw::DeviceFault::hardware, "ROS shut down");
        if (!move_base->isServerConnected())
          throw hw::DeviceError("drive", hw::DeviceFault::hardware, "the connection to move_base was lost");
        if (cfg.goal_timeout_s > 0 && (::ros::WallTime::now() - started).toSec() > cfg.goal_timeout_s) {
          move_base->cancelGoal();
          throw hw::DeviceError("drive", hw::DeviceFault::timeout,
                                "move_base did not reach a goal within " + std::to_string(cfg.goal_timeout_s) + " s");
        }
        if ((!keep_going || stop_requested) && move_base->getState() == actionlib::SimpleClientGoalState::ACTIVE) {
          move_base->cancelGoal();
          keep_going = false;
          stop_requested = false;
        }
        spin(0.005);
      }
      const actionlib::SimpleClientGoalState state = move_base->getState();
      const GoalReport text = parse_goal_report(state.getText());
      if (synchronous && text.has_end) {
        // Every step's feedback, then the odometry of the end (another topic each).
        wait_until([&] { take_steps(); return steps >= text.steps; }, cfg.sensor_timeout_s, "drive",
                   hw::DeviceFault::timeout, "the base's feedback of every step");
        sync_odometry(ros_time_of(text.end_ns));
      } else {
        spin(0.02);
        take_steps();
        sync_odometry(odom->header.stamp);
      }
      in_follow = false;
      out.duration = now() - t0;
      out.distance = text.has_distance ? before + text.distance : std::min(total, odometer() - distance_at_start);
      if (state == actionlib::SimpleClientGoalState::SUCCEEDED) {
        before = cfg.send_path ? total : before + (path[g] - from).norm();
        out.distance = text.has_distance ? out.distance : before;
        out.status = hw::FollowStatus::arrived;
        continue;
      }
      if (state == actionlib::SimpleClientGoalState::ABORTED) {
        out.status = hw::FollowStatus::blocked;
        if (text.has_obstacle) {
          out.stopped_at = text.stopped_at;
          out.obstacle_at = text.obstacle_at;
          out.obstacle = text.what;
          out.reason = text.reason;
          return out;
        }
        // move_base says only that it gave up: the obstacle is the nearest return of the
        // latest scan in the robot's way, else a metre ahead.
        const hw::OdometryReading r = read();
        const Point2 here(r.x, r.y), ahead(std::cos(r.heading), std::sin(r.heading));
        out.stopped_at = here;
        out.obstacle_at = here + ahead;
        out.obstacle = "an obstacle move_base met";
        out.reason = "move_base aborted the goal: " + state.getText();
        if (const auto o = obstacle_in_latest_scan()) {
          out.obstacle_at = here + o->x() * ahead + o->y() * Point2(-ahead.y(), ahead.x());
          out.reason += "; the latest scan has a return in the way " + std::to_string(o->x()) + " m ahead";
        }
        return out;
      }
      if (state == actionlib::SimpleClientGoalState::PREEMPTED || state == actionlib::SimpleClientGoalState::RECALLED) {
        out.status = hw::FollowStatus::stopped;
        out.reason = "stopped on request";
        return out;
      }
      throw hw::DeviceError("drive", hw::DeviceFault::hardware,
                            "move_base answered " + state.toString() + ": " + state.getText());
    }
    return out;
  }
  std::uint64_t goal_count = 0;
  double distance_at_start = 0, total_distance = 0;
  bool in_follow = false;  ///< the histories are not trimmed while a goal's steps are read
  /// Metres the odometry's positions have moved up to the cursor.
  double odometer() {
    const Odom* o = at_cursor(odoms, "odometry", cfg.odom_topic);
    return o ? o->distance : 0.0;
  }
  /// The latest cloud (at most 2 s old) in the base frame by tf, and its nearest return in
  /// the robot's way (obstacle_ahead.hpp); nullopt without a recent cloud or a transform.
  std::optional<Point2> obstacle_in_latest_scan() {
    spin(0);
    if (!cloud || !odom || (odom->header.stamp - cloud->header.stamp).toSec() > 2.0) return std::nullopt;
    if (!tf->canTransform(cfg.base_frame, cloud->header.frame_id, ::ros::Time(0))) return std::nullopt;
    const Pose T = to_pose(tf->lookupTransform(cfg.base_frame, cloud->header.frame_id, ::ros::Time(0)).transform);
    PointCloud base;
    const CloudPoints pts = from_cloud2(*cloud, cfg.cloud_topic);
    for (std::size_t i = 0; i < pts.points.size(); ++i) {
      const Eigen::Vector3d p = T * pts.points.point(i).cast<double>();
      base.x.push_back(static_cast<float>(p.x()));
      base.y.push_back(static_cast<float>(p.y()));
      base.z.push_back(static_cast<float>(p.z()));
    }
    return obstacle_ahead(base, cfg.body);
  }
  std::unique_ptr<hw::Gps> gps_if;
  std::unique_ptr<hw::Compass> compass_if;
  std::unique_ptr<hw::WifiScanner> wifi_if;

  // ---- scanner ----------------------------------------------------------------------------
  hw::ScanResult scan(const hw::ScanSettings& settings) override {
    settings.validate();
    bool success = false;
    std::string message;
    const std::string& service = settings_client ? cfg.scan_settings_service : cfg.scan_service;
    const auto call = [&](::ros::ServiceClient& client, auto& srv) {
      if (!client.call(srv))
        throw hw::DeviceError("scanner", hw::DeviceFault::hardware, "the scan service " + service + " did not answer");
      success = srv.response.success, message = srv.response.message;
    };
    if (settings_client) {
      vantage_msgs::Scan srv;
      srv.request = scan_request(settings);
      call(*settings_client, srv);
    } else {
      std_srvs::Trigger srv;
      call(scan_client, srv);
    }
    if (!success) throw hw::DeviceError("scanner", hw::DeviceFault::hardware, service + ": " + message);
    // The answer names its cloud's stamp ("cloud at SECONDS"); another driver's does not,
    // and then the first cloud after the call is the one.
    std::int64_t want = -1, after = -1;  // nanoseconds of robot time
    parse_scan_answer(message, want, after);
    const auto matches = [&] { return cloud && (want < 0 || cloud->header.stamp == ros_time_of(want)); };
    if (want < 0) cloud.reset();
    wait_until(matches, cfg.scan_timeout_s, "scanner", hw::DeviceFault::timeout, "no cloud on " + cfg.cloud_topic);
    CloudPoints pts = from_cloud2(*cloud, cfg.cloud_topic);
    hw::ScanResult r;
    r.start_time = seconds(cloud->header.stamp);
    r.rays = pts.points.size() + pts.dropped_invalid;
    r.no_return = pts.dropped_invalid;
    r.timestamp = pts.time.empty() ? std::vector<double>(pts.points.size(), 0.0) : std::move(pts.time);
    r.cloud = std::move(pts.points);
    if (!mount) mount_height();
    Pose horizontal = mount_pose;  // into base_link's axes at the scanner's height
    horizontal.translation().z() = 0;
    move_cloud(r.cloud, horizontal);
    sync_odometry(after >= 0 ? ros_time_of(after) : cloud->header.stamp);
    // The driver scanned with its own settings: the window asked for is cut from it.
    return settings_client ? r : hw::crop_to_window(std::move(r), settings);
  }
  double mount_height() const override {
    if (!mount) {
      auto* self = const_cast<Impl*>(this);  // the first call waits for tf, then it is kept
      self->wait_until([&] { return self->tf->canTransform(cfg.base_frame, cfg.scanner_frame, ::ros::Time(0)); },
                       cfg.sensor_timeout_s, "scanner", hw::DeviceFault::not_ready,
                       "no tf from " + cfg.base_frame + " to " + cfg.scanner_frame);
      self->mount_pose = to_pose(tf->lookupTransform(cfg.base_frame, cfg.scanner_frame, ::ros::Time(0)).transform);
      self->mount = self->mount_pose.translation().z();
    }
    return *mount;
  }

  // ---- odometry ---------------------------------------------------------------------------
  hw::OdometryReading read() override {
    const Odom* o = at_cursor(odoms, "odometry", cfg.odom_topic);
    if (!o) throw hw::DeviceError("odometry", hw::DeviceFault::not_ready, "nothing on " + cfg.odom_topic);
    hw::OdometryReading r = to_odometry_reading(o->msg);
    const double c = std::cos(offset.z()), s = std::sin(offset.z());
    const double x = r.x, y = r.y;
    r.x = offset.x() + c * x - s * y;
    r.y = offset.y() + s * x + c * y;
    r.heading = std::remainder(r.heading + offset.z(), 2 * M_PI);
    r.distance = o->distance - distance_at_reset;
    r.time = seconds(o->msg.header.stamp);
    return r;
  }
  void reset(double x, double y, double heading) override {
    const Odom* o = at_cursor(odoms, "odometry", cfg.odom_topic);
    if (!o) throw hw::DeviceError("odometry", hw::DeviceFault::not_ready, "nothing on " + cfg.odom_topic);
    const hw::OdometryReading raw = to_odometry_reading(o->msg);
    offset.z() = heading - raw.heading;
    const double c = std::cos(offset.z()), s = std::sin(offset.z());
    offset.x() = x - (c * raw.x - s * raw.y);
    offset.y() = y - (s * raw.x + c * raw.y);
    distance_at_reset = o->distance;
  }

  // ---- GPS, compass, camera, WiFi -------------------------------------------------------------
  std::optional<hw::GpsFix> read_fix() {
    const sensor_msgs::NavSatFix* fix = at_cursor(fixes, "gps", cfg.fix_topic);
    if (!fix) return std::nullopt;
    auto f = to_gps_fix(*fix, projection, cfg.datum_alt, cfg.default_gps_sigma);
    if (f) f->time = seconds(fix->header.stamp);
    return f;
  }
  std::optional<hw::GpsFix> read_gps() { return read_fix(); }
  double antenna_height() const { return cfg.antenna_height; }

  hw::CompassReading read_compass() {
    if (imus.empty()) wait_until([&] { return !imus.empty(); }, cfg.sensor_timeout_s, "compass", hw::DeviceFault::timeout,
                                 "nothing on " + cfg.imu_topic);
    const sensor_msgs::Imu* imu = at_cursor(imus, "compass", cfg.imu_topic);
    if (!imu) imu = &imus.back();
    hw::CompassReading r = to_compass_reading(*imu, cfg.default_compass_sigma, cfg.imu_topic);
    r.time = seconds(imu->header.stamp);
    return r;
  }
  hw::RgbImage capture() override {
    spin(0);
    // The simulator's panorama of this moment (it comes after each goal and scan, on a topic
    // of its own); another camera's latest.
    wait_until([&] { return image != nullptr && (!synchronous || image->header.stamp >= cursor); },
               cfg.sensor_timeout_s, "camera", hw::DeviceFault::timeout, "nothing on " + cfg.image_topic);
    return to_rgb_image(*image, cfg.image_topic);
  }
  std::vector<hw::WifiObservation> scan_wifi() {
    spin(0);
    wait_until([&] { return wifi_msg.has_value() && (!synchronous || wifi_msg->header.stamp >= cursor); },
               cfg.sensor_timeout_s, "wifi", hw::DeviceFault::timeout, "nothing on " + cfg.wifi_topic);
    std::vector<hw::WifiObservation> out;
    for (std::size_t i = 0; i < wifi_msg->bssid.size() && i < wifi_msg->rssi_dbm.size(); ++i)
      out.push_back({wifi_msg->bssid[i], wifi_msg->rssi_dbm[i]});
    return out;
  }
};

namespace {
// The interfaces whose method names collide inside Impl (read, scan) get thin adapters.
struct GpsView final : hw::Gps {
  RosRobot::Impl& r;
  explicit GpsView(RosRobot::Impl& i) : r(i) {}
  std::optional<hw::GpsFix> read() override { return r.read_gps(); }
  double antenna_height() const override { return r.antenna_height(); }
};
struct CompassView final : hw::Compass {
  RosRobot::Impl& r;
  explicit CompassView(RosRobot::Impl& i) : r(i) {}
  hw::CompassReading read() override { return r.read_compass(); }
};
struct WifiView final : hw::WifiScanner {
  RosRobot::Impl& r;
  explicit WifiView(RosRobot::Impl& i) : r(i) {}
  std::vector<hw::WifiObservation> scan() override { return r.scan_wifi(); }
};
}  // namespace

RosRobot::RosRobot(const RosConfig& config, const MapFrame& frame) : impl_(std::make_unique<Impl>(config, frame)) {
  impl_->gps_if = std::make_unique<GpsView>(*impl_);
  impl_->compass_if = std::make_unique<CompassView>(*impl_);
  impl_->wifi_if = std::make_unique<WifiView>(*impl_);
}
RosRobot::~RosRobot() = default;

hw::FollowResult RosRobot::follow(const std::vector<Point2>& path, const hw::FollowOptions& options) {
  return impl_->follow(path, options);
}
void RosRobot::stop() { impl_->stop_requested = true; }
double RosRobot::time() const { return impl_->now(); }
hw::Scanner& RosRobot::scanner() { return *impl_; }
hw::Odometry& RosRobot::odometry() { return *impl_; }
hw::Gps& RosRobot::gps() { return *impl_->gps_if; }
hw::Compass& RosRobot::compass() { return *impl_->compass_if; }
hw::OmniCamera& RosRobot::camera() { return *impl_; }
hw::WifiScanner& RosRobot::wifi() { return *impl_->wifi_if; }

std::optional<Pose> RosRobot::ground_truth() {
  impl_->spin(0);
  if (!impl_->truth) return std::nullopt;
  return to_pose(impl_->truth->pose.pose);
}

}  // namespace vantage::ros
