// vantage store import-bag: a bag's clouds into scans (bag.hpp).
#include <cmath>
#include <filesystem>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>

#include "bag_poses.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/ros/bag.hpp"
#include "vantage/ros/messages.hpp"
#include "vantage/storage/store_lock.hpp"

namespace vantage::ros {

void BagImportOptions::validate() const {
  const auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) throw bad_input(std::string("BagImportOptions.") + name + " must be > 0");
  };
  if (cloud_topic.empty()) throw bad_input("--cloud-topic is required");
  positive(rest_window, "rest_window");
  positive(rest_translation, "rest_translation");
  positive(rest_rotation, "rest_rotation");
  positive(same_place_translation, "same_place_translation");
  positive(same_place_rotation, "same_place_rotation");
  if (scan_by != "stop" && scan_by.rfind("time:", 0) != 0)
    throw bad_input("--scan-by '" + scan_by + "': expected stop or time:SECONDS");
  store.validate();
}

namespace {

double rotation_between(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd(a.rotation().transpose() * b.rotation()).angle();
}

/// The scan being gathered: its first cloud's frame is the scan frame.
struct Pending {
  double stamp = 0;
  std::string frame;
  Pose T_world_scan = Pose::Identity();
  std::optional<PoseCovariance> covariance;
  PointCloud points;
  std::size_t messages = 0;
};

/// Appends `from` moved by T_into_from. `times` are its points' seconds after its stamp
/// (empty: none), `offset` its stamp's seconds after the scan's first: the scan keeps each
/// point's seconds after its start when its first cloud had per-point times.
void append_moved(PointCloud& into, const CloudPoints& from, const Pose& T_into_from, double offset) {
  const Eigen::Matrix3f R = T_into_from.rotation().cast<float>();
  const Eigen::Vector3f t = T_into_from.translation().cast<float>();
  const bool first = into.empty();
  const bool intensity = into.has_intensity() || first;
  const bool time = into.has_time() || (first && !from.time.empty());
  for (std::size_t i = 0; i < from.points.size(); ++i) {
    const Eigen::Vector3f p = R * from.points.point(i) + t;
    into.x.push_back(p.x());
    into.y.push_back(p.y());
    into.z.push_back(p.z());
    if (intensity && from.points.has_intensity()) into.intensity.push_back(from.points.intensity[i]);
    if (time) into.time.push_back(static_cast<float>(offset + (from.time.empty() ? 0.0 : from.time[i])));
  }
  // Keep the intensity column whole: all of the scan's clouds have one, or none is kept.
  if (!into.intensity.empty() && into.intensity.size() != into.size()) into.intensity.clear();
}

/// Opens the bag and checks that `topic` is in it as PointCloud2 (BadInput naming it).
void open_bag(rosbag::Bag& bag, const std::string& bag_path, const std::string& topic) {
  try {
    bag.open(bag_path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw bad_input(std::string("not a readable ROS bag: ") + e.what(), {.file = bag_path});
  }
  const std::string type = detail::topic_type(bag, topic);
  if (type.empty())
    throw bad_input("topic " + topic + " is not in the bag (its topics: " + detail::topic_list(bag) + ")",
                    {.file = bag_path});
  if (type != "sensor_msgs/PointCloud2")
    throw bad_input("topic " + topic + " is " + type + ", not sensor_msgs/PointCloud2", {.file = bag_path});
}

/// The clouds of the topic as scans in `store` (in the caller's transaction): one per stop
/// (`window` 0) or per `window` seconds, counted in `result`.
void gather_scans(const rosbag::Bag& bag, const std::string& bag_path, detail::PoseSource& src,
                  const BagImportOptions& options, double window, ScanStore& store, BagImportResult& result) {
  Pending pending;
  const auto flush = [&] {
    if (pending.messages > 0 && pending.points.size() >= options.min_points) {
      ScanMetadata meta;
      meta.name = options.cloud_topic + " " + std::to_string(pending.stamp);
      meta.sensor = "ros bag " + std::filesystem::path(bag_path).filename().string() + ", " + options.cloud_topic +
                    " in frame " + pending.frame + ", pose from " + options.pose_from;
      meta.acquired_at = pending.stamp;
      meta.T_world_scan = pending.T_world_scan;
      meta.covariance = pending.covariance;
      const std::int64_t id = store.add_scan(meta, pending.points);
      result.scans.push_back({id, pending.stamp, pending.messages, pending.points.size()});
    }
    pending = Pending{};
  };
  const auto at_rest = [&](double t, const std::string& frame, const Pose& T) {
    const double floor = std::max(options.rest_translation, src.motion_floor());
    for (double s : src.samples(t - options.rest_window, t + options.rest_window)) {
      const auto P = src.at(s, frame);
      if (!P) continue;
      if ((P->translation() - T.translation()).norm() > floor || rotation_between(*P, T) > options.rest_rotation)
        return false;
    }
    return true;
  };
  rosbag::View view(bag, rosbag::TopicQuery(options.cloud_topic));
  std::size_t index = 0;
  for (const rosbag::MessageInstance& m : view) {
    const std::string what = "topic " + options.cloud_topic + ", message " + std::to_string(index++);
    const auto msg = m.instantiate<sensor_msgs::PointCloud2>();
    if (!msg) throw bad_input(what + ": not a readable sensor_msgs/PointCloud2", {.file = bag_path});
    ++result.messages;
    CloudPoints cloud = from_cloud2(*msg, what);
    result.dropped_invalid += cloud.dropped_invalid;
    const double t = to_seconds(msg->header.stamp);
    const auto T = src.at(t, msg->header.frame_id);
    if (!T) {
      ++result.skipped_no_pose;
      continue;
    }
    bool same_scan = false;
    if (window == 0) {
      if (!at_rest(t, msg->header.frame_id, *T)) {
        ++result.skipped_moving;
        flush();
        continue;
      }
      same_scan = pending.messages > 0 &&
                  (T->translation() - pending.T_world_scan.translation()).norm() <= options.same_place_translation &&
                  rotation_between(*T, pending.T_world_scan) <= options.same_place_rotation;
    } else {
      same_scan = pending.messages > 0 && t - pending.stamp < window;
    }
    if (!same_scan) {
      flush();
      pending.stamp = t;
      pending.frame = msg->header.frame_id;
      pending.T_world_scan = *T;
      pending.covariance = src.covariance(t);
    }
    append_moved(pending.points, cloud, pending.T_world_scan.inverse() * *T, t - pending.stamp);
    ++pending.messages;
  }
  flush();
}

}  // namespace

BagImportResult import_bag(const std::string& bag_path, const std::string& store_path,
                           const BagImportOptions& options) {
  options.validate();
  double window = 0;
  if (options.scan_by != "stop") {
    window = parse_numbers(options.scan_by.substr(5), "--scan-by time:S", 1, 1, "time:SECONDS")[0];
    if (!(window > 0)) throw bad_input("--scan-by '" + options.scan_by + "': the window must be > 0 seconds");
  }
  if (!std::filesystem::is_regular_file(bag_path)) throw bad_input("no such bag", {.file = bag_path});
  rosbag::Bag bag;
  open_bag(bag, bag_path, options.cloud_topic);
  auto source = detail::make_pose_source(bag, bag_path, options.pose_from);

  StoreOptions store_options = options.store;
  store_options.create_if_missing = true;
  std::error_code ec;
  const bool existed = std::filesystem::exists(store_path, ec);
  const StoreWriterLock lock(store_path);
  BagImportResult result;
  try {
    ScanStore store(store_path, store_options);
    ScanStore::Transaction tx(store);
    gather_scans(bag, bag_path, *source, options, window, store, result);
    if (result.scans.empty())
      throw bad_input("no scan in the bag: " + std::to_string(result.messages) + " clouds on " + options.cloud_topic +
                          ", " + std::to_string(result.skipped_moving) + " taken while moving, " +
                          std::to_string(result.skipped_no_pose) + " without a pose from " + options.pose_from,
                      {.file = bag_path});
    tx.commit();
  } catch (...) {
    if (!existed)
      for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(store_path + suffix, ec);
    throw;
  }
  result.notes = source->notes;
  return result;
}

}  // namespace vantage::ros
