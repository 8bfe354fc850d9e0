// vantage store export-bag: a store's scans as PointCloud2 with their poses on /tf (bag.hpp).
#include <filesystem>

#include <rosbag/bag.h>
#include <tf2_msgs/TFMessage.h>

#include "vantage/engine/error.hpp"
#include "vantage/ros/bag.hpp"
#include "vantage/ros/messages.hpp"

namespace vantage::ros {

void BagExportOptions::validate() const {
  if (cloud_topic.empty() || cloud_topic[0] != '/') throw bad_input("--cloud-topic must be a topic name such as /vantage/scan");
  if (world_frame.empty() || scan_frame.empty() || world_frame == scan_frame)
    throw bad_input("the world and scan frames must be two different, non-empty names");
}

BagExportResult export_bag(const std::string& store_path, const std::string& bag_path,
                           const BagExportOptions& options) {
  options.validate();
  std::error_code ec;
  if (std::filesystem::exists(bag_path, ec)) throw bad_input("the bag exists already; not overwritten", {.file = bag_path});
  if (!std::filesystem::is_regular_file(store_path, ec)) throw bad_input("no such scan store", {.file = store_path});
  StoreOptions ro;
  ro.read_only = true;
  const ScanStore store(store_path, ro);
  const std::string tmp = bag_path + ".part";
  BagExportResult result;
  try {
    rosbag::Bag bag(tmp, rosbag::bagmode::Write);
    bag.setCompression(rosbag::compression::LZ4);
    double last = 0;
    for (const ScanInfo& info : store.scans()) {
      // The acquisition time as the stamp; one that does not follow the scan before (an
      // imported file without one, two scans in the same second) is moved 1 s after it.
      double t = info.meta.acquired_at;
      if (!(t > last)) {
        t = last + 1.0;
        ++result.restamped;
      }
      last = t;
      const bool reg = options.registered && info.T_world_scan_registered.has_value();
      const Pose& T = reg ? *info.T_world_scan_registered : info.meta.T_world_scan;
      std_msgs::Header header;
      header.stamp = to_ros_time(t);
      header.frame_id = options.scan_frame;
      const PointCloud points = store.read_scan(info.id);
      geometry_msgs::TransformStamped tf;
      tf.header.stamp = header.stamp;
      tf.header.frame_id = options.world_frame;
      tf.child_frame_id = options.scan_frame;
      tf.transform = to_transform_msg(T);
      tf2_msgs::TFMessage tfm;
      tfm.transforms.push_back(tf);
      bag.write("/tf", header.stamp, tfm);
      const std::vector<double> time(points.time.begin(), points.time.end());
      bag.write(options.cloud_topic, header.stamp, to_cloud2(points, header, points.has_time() ? &time : nullptr));
      ++result.scans;
      result.points += points.size();
      result.registered_poses += reg ? 1 : 0;
    }
    bag.close();
    std::filesystem::rename(tmp, bag_path);
  } catch (const rosbag::BagException& e) {
    std::filesystem::remove(tmp, ec);
    throw bad_input(std::string("cannot write the bag: ") + e.what(), {.file = bag_path});
  } catch (...) {
    std::filesystem::remove(tmp, ec);
    throw;
  }
  return result;
}

}  // namespace vantage::ros
