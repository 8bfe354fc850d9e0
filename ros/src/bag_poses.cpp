#include "bag_poses.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <nav_msgs/Odometry.h>
#include <rosbag/view.h>
#include <sensor_msgs/NavSatFix.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>
#include <tf2_msgs/TFMessage.h>

#include "vantage/engine/error.hpp"
#include "vantage/ros/messages.hpp"

namespace vantage::ros::detail {

std::string topic_list(const rosbag::Bag& bag) {
  rosbag::View view(bag);
  std::map<std::string, std::string> topics;
  for (const rosbag::ConnectionInfo* c : view.getConnections()) topics[c->topic] = c->datatype;
  std::string out;
  for (const auto& [t, type] : topics) out += (out.empty() ? "" : ", ") + t + " (" + type + ")";
  return out.empty() ? "none" : out;
}

std::string topic_type(const rosbag::Bag& bag, const std::string& topic) {
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  for (const rosbag::ConnectionInfo* c : view.getConnections()) return c->datatype;
  return "";
}

namespace {

void require_topic(const rosbag::Bag& bag, const std::string& path, const std::string& topic, const std::string& type) {
  const std::string have = topic_type(bag, topic);
  if (have.empty())
    throw bad_input("topic " + topic + " is not in the bag (its topics: " + topic_list(bag) + ")", {.file = path});
  if (have != type) throw bad_input("topic " + topic + " is " + have + ", not " + type, {.file = path});
}

/// Every /tf and /tf_static transform of the bag in one buffer that keeps them all.
std::unique_ptr<tf2::BufferCore> load_tf(const rosbag::Bag& bag, std::vector<double>* dynamic_stamps) {
  rosbag::View all(bag);
  const double span = (all.getEndTime() - all.getBeginTime()).toSec();
  auto buffer = std::make_unique<tf2::BufferCore>(::ros::Duration(std::max(10.0, span + 10.0)));
  rosbag::View view(bag, rosbag::TopicQuery(std::vector<std::string>{"/tf", "/tf_static"}));
  for (const rosbag::MessageInstance& m : view) {
    const auto msg = m.instantiate<tf2_msgs::TFMessage>();
    if (!msg) continue;
    const bool is_static = m.getTopic() == "/tf_static";
    for (const auto& t : msg->transforms) {
      buffer->setTransform(t, "bag", is_static);
      if (!is_static && dynamic_stamps) dynamic_stamps->push_back(to_seconds(t.header.stamp));
    }
  }
  if (dynamic_stamps) std::sort(dynamic_stamps->begin(), dynamic_stamps->end());
  return buffer;
}

std::vector<double> stamps_within(const std::vector<double>& sorted, double t0, double t1) {
  return {std::lower_bound(sorted.begin(), sorted.end(), t0), std::upper_bound(sorted.begin(), sorted.end(), t1)};
}

std::optional<Pose> lookup(tf2::BufferCore& tf, const std::string& target, const std::string& source, double t) {
  try {
    return to_pose(tf.lookupTransform(target, source, to_ros_time(t)).transform);
  } catch (const tf2::TransformException&) {
    return std::nullopt;
  }
}

class TfSource final : public PoseSource {
 public:
  TfSource(const rosbag::Bag& bag, std::string frame) : frame_(std::move(frame)), tf_(load_tf(bag, &stamps_)) {}
  std::optional<Pose> at(double t, const std::string& frame) override { return lookup(*tf_, frame_, frame, t); }
  std::vector<double> samples(double t0, double t1) const override { return stamps_within(stamps_, t0, t1); }

 private:
  std::string frame_;
  std::vector<double> stamps_;
  std::unique_ptr<tf2::BufferCore> tf_;
};

/// Timed samples of a topic (odometry, GPS), interpolated linearly in translation and by
/// slerp in rotation; a stamp up to `slack` seconds outside their span takes the end sample.
class SampledSource : public PoseSource {
 public:
  struct Sample {
    double t = 0;
    Pose pose = Pose::Identity();
    std::optional<PoseCovariance> cov;
  };
  SampledSource(const rosbag::Bag& bag, std::vector<Sample> samples, std::string child_frame)
      : samples_(std::move(samples)), child_(std::move(child_frame)), tf_(load_tf(bag, nullptr)) {
    std::stable_sort(samples_.begin(), samples_.end(), [](const Sample& a, const Sample& b) { return a.t < b.t; });
    for (const Sample& s : samples_) stamps_.push_back(s.t);
  }

  std::optional<Pose> at(double t, const std::string& frame) override {
    const auto base = interpolate(t);
    if (!base) return std::nullopt;
    if (frame.empty() || frame == child_) return *base;
    if (auto mount = lookup(*tf_, child_, frame, t)) return *base * *mount;
    if (placed_.insert(frame).second)
      notes.push_back("no tf from " + (child_.empty() ? std::string("the pose's frame") : child_) + " to " + frame +
                      " in the bag: the clouds in " + frame + " are taken as being in it");
    return *base;
  }
  std::optional<PoseCovariance> covariance(double t) override {
    const std::size_t k = nearest(t);
    return k < samples_.size() ? samples_[k].cov : std::nullopt;
  }
  std::vector<double> samples(double t0, double t1) const override { return stamps_within(stamps_, t0, t1); }

 private:
  static constexpr double slack = 0.1;
  std::size_t nearest(double t) const {
    if (samples_.empty()) return 0;
    auto it = std::lower_bound(stamps_.begin(), stamps_.end(), t);
    if (it == stamps_.end()) return samples_.size() - 1;
    const std::size_t k = static_cast<std::size_t>(it - stamps_.begin());
    return k > 0 && t - stamps_[k - 1] < stamps_[k] - t ? k - 1 : k;
  }
  std::optional<Pose> interpolate(double t) const {
    if (samples_.empty() || t < stamps_.front() - slack || t > stamps_.back() + slack) return std::nullopt;
    if (t <= stamps_.front()) return samples_.front().pose;
    if (t >= stamps_.back()) return samples_.back().pose;
    const std::size_t k = static_cast<std::size_t>(std::lower_bound(stamps_.begin(), stamps_.end(), t) - stamps_.begin());
    const Sample &a = samples_[k - 1], &b = samples_[k];
    const double w = b.t > a.t ? (t - a.t) / (b.t - a.t) : 0.0;
    Pose p = Pose::Identity();
    p.linear() = Eigen::Quaterniond(a.pose.rotation()).slerp(w, Eigen::Quaterniond(b.pose.rotation())).toRotationMatrix();
    p.translation() = (1 - w) * a.pose.translation() + w * b.pose.translation();
    return p;
  }

  std::vector<Sample> samples_;
  std::vector<double> stamps_;
  std::string child_;
  std::unique_ptr<tf2::BufferCore> tf_;
  std::set<std::string> placed_;
};

std::unique_ptr<PoseSource> odom_source(const rosbag::Bag& bag, const std::string& path, const std::string& topic) {
  require_topic(bag, path, topic, "nav_msgs/Odometry");
  std::vector<SampledSource::Sample> samples;
  std::string child;
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  for (const rosbag::MessageInstance& m : view) {
    const auto msg = m.instantiate<nav_msgs::Odometry>();
    if (!msg) throw bad_input("topic " + topic + ": a message is not a readable nav_msgs/Odometry", {.file = path});
    if (child.empty()) child = msg->child_frame_id;
    samples.push_back({to_seconds(msg->header.stamp), to_pose(msg->pose.pose), to_covariance(msg->pose.covariance)});
  }
  if (samples.empty()) throw bad_input("topic " + topic + " has no messages", {.file = path});
  return std::make_unique<SampledSource>(bag, std::move(samples), child);
}

class GpsSource final : public SampledSource {
 public:
  GpsSource(const rosbag::Bag& bag, std::vector<Sample> samples, double floor)
      : SampledSource(bag, std::move(samples), ""), floor_(floor) {}
  double motion_floor() const override { return floor_; }

 private:
  double floor_;
};

std::unique_ptr<PoseSource> gps_source(const rosbag::Bag& bag, const std::string& path, const std::string& topic) {
  require_topic(bag, path, topic, "sensor_msgs/NavSatFix");
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  std::vector<sensor_msgs::NavSatFix> fixes;
  for (const rosbag::MessageInstance& m : view) {
    const auto msg = m.instantiate<sensor_msgs::NavSatFix>();
    if (!msg) throw bad_input("topic " + topic + ": a message is not a readable sensor_msgs/NavSatFix", {.file = path});
    if (msg->status.status != sensor_msgs::NavSatStatus::STATUS_NO_FIX && std::isfinite(msg->latitude) &&
        std::isfinite(msg->longitude))
      fixes.push_back(*msg);
  }
  if (fixes.empty()) throw bad_input("topic " + topic + " has no GPS fix", {.file = path});
  MapFrame frame;
  frame.crs = MapFrame::Crs::wgs84;
  frame.origin_lon = fixes.front().longitude;
  frame.origin_lat = fixes.front().latitude;
  const MapProjection projection(frame);
  const double alt0 = std::isfinite(fixes.front().altitude) ? fixes.front().altitude : 0.0;
  std::vector<SampledSource::Sample> samples;
  double sigma_max = 0;
  for (const auto& f : fixes) {
    const auto fix = to_gps_fix(f, projection, alt0, 3.0);
    if (!fix) continue;
    sigma_max = std::max(sigma_max, fix->sigma);
    Pose p = Pose::Identity();
    p.translation() = Eigen::Vector3d(fix->x, fix->y, fix->z);
    PoseCovariance c = PoseCovariance::Zero();
    c(0, 0) = c(1, 1) = fix->sigma * fix->sigma;
    c(2, 2) = 4 * fix->sigma * fix->sigma;
    c(3, 3) = c(4, 4) = 0.1 * 0.1;  // a ground robot: tilted a few degrees at most
    c(5, 5) = M_PI * M_PI;           // no heading from GPS
    samples.push_back({fix->time, p, c});
  }
  return std::make_unique<GpsSource>(bag, std::move(samples), 3 * sigma_max);
}

}  // namespace

std::unique_ptr<PoseSource> make_pose_source(const rosbag::Bag& bag, const std::string& path, const std::string& spec) {
  const auto colon = spec.find(':');
  const std::string kind = spec.substr(0, colon), arg = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (arg.empty() || (kind != "tf" && kind != "odom" && kind != "gps"))
    throw bad_input("--pose-from '" + spec + "': expected tf:FRAME, odom:TOPIC or gps:TOPIC");
  if (kind == "tf") {
    const std::string have = topic_type(bag, "/tf"), have_static = topic_type(bag, "/tf_static");
    if (have.empty() && have_static.empty())
      throw bad_input("--pose-from tf: the bag has no /tf or /tf_static (its topics: " + topic_list(bag) + ")",
                      {.file = path});
    for (const auto& [t, type] : {std::pair{"/tf", have}, std::pair{"/tf_static", have_static}})
      if (!type.empty() && type != "tf2_msgs/TFMessage")
        throw bad_input(std::string("topic ") + t + " is " + type + ", not tf2_msgs/TFMessage", {.file = path});
    return std::make_unique<TfSource>(bag, arg);
  }
  return kind == "odom" ? odom_source(bag, path, arg) : gps_source(bag, path, arg);
}

}  // namespace vantage::ros::detail
