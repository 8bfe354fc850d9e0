#pragma once
// rosbag in and out (issue 18, section 3): recorded scans into a scan store, so that users
// bring their own data to `vantage batch` and `vantage register`, and a store's scans back
// out as sensor_msgs/PointCloud2 with their poses on /tf, for RViz and other tools.
// Plain types only: nothing here includes ROS.
#include <cstdint>
#include <string>
#include <vector>

#include "vantage/storage/scan_store.hpp"

namespace vantage::ros {

struct BagImportOptions {
  std::string cloud_topic;  ///< sensor_msgs/PointCloud2
  /// Where each scan's initial pose comes from, at the cloud's stamp:
  ///  "tf:FRAME"    the cloud's own frame in FRAME (map, odom, ...), from /tf and /tf_static;
  ///  "odom:TOPIC"  nav_msgs/Odometry, interpolated; the cloud's frame placed on the
  ///                odometry's child frame by /tf_static (or /tf) when the bag has it;
  ///  "gps:TOPIC"   sensor_msgs/NavSatFix, interpolated, in a local metric frame (x east,
  ///                y north) centred on the first fix; no heading (its variance is pi^2).
  std::string pose_from = "tf:map";
  /// How messages become scans:
  ///  "stop"    one scan per stop-and-scan: consecutive clouds taken while the robot is at
  ///            rest (the pose source moves less than `rest_translation` / `rest_rotation`
  ///            within `rest_window` seconds around the stamp) at the same place (within
  ///            `same_place_translation` / `same_place_rotation` of the scan's first);
  ///            clouds taken while it moves are skipped;
  ///  "time:S"  one scan per S seconds of clouds, each moved into the window's first
  ///            cloud's frame by its own pose (motion compensated at message level).
  std::string scan_by = "stop";
  // Intensities are kept, and per-point times (the cloud's "time", "t" or "timestamp"
  // field) as seconds after the scan's start (PointCloud::time), for deskewing.
  double rest_window = 0.5;             ///< seconds either side of a cloud's stamp
  double rest_translation = 0.05;       ///< metres (GPS: at least 3 sigma of the fixes)
  double rest_rotation = 0.0174532925;  ///< radians (1 deg)
  double same_place_translation = 0.1;  ///< metres
  double same_place_rotation = 0.0349065850;  ///< radians (2 deg)
  std::size_t min_points = 1;           ///< a scan with fewer is skipped
  StoreOptions store{};                 ///< for a store this import creates
  void validate() const;                ///< BadInput naming the field
};

struct ImportedScan {
  std::int64_t id = 0;
  double stamp = 0;              ///< the first cloud's, UNIX seconds
  std::size_t messages = 0;      ///< clouds merged into it
  std::uint64_t points = 0;
};

struct BagImportResult {
  std::vector<ImportedScan> scans;
  std::size_t messages = 0;           ///< clouds on the topic
  std::size_t skipped_moving = 0;     ///< clouds taken while the robot moved ("stop")
  std::size_t skipped_no_pose = 0;    ///< clouds whose stamp the pose source does not cover
  std::size_t dropped_invalid = 0;    ///< NaN or infinite points
  std::vector<std::string> notes;     ///< e.g. how the cloud's frame was placed on the odometry's
};

/// Imports the bag's clouds into the store (created when it does not exist), every scan in
/// one transaction: a bad bag adds nothing, and a store the import created is removed
/// again. BadInput (exit 2) for a file that is not a bag, a topic that is missing or of
/// another type (named, with the bag's topics), a malformed message, or bad options.
BagImportResult import_bag(const std::string& bag_path, const std::string& store_path,
                           const BagImportOptions& options);

struct BagExportOptions {
  std::string cloud_topic = "/vantage/scan";
  std::string world_frame = "map";
  std::string scan_frame = "vantage_scan";  ///< each cloud's frame_id; its pose goes on /tf
  bool registered = true;  ///< the registered pose where there is one, else the initial
  void validate() const;
};

struct BagExportResult {
  std::size_t scans = 0;
  std::uint64_t points = 0;
  std::size_t registered_poses = 0;  ///< scans written at their registered pose
  std::size_t restamped = 0;         ///< scans without a usable acquisition time, stamped 1 s after the one before
};

/// Writes every scan of the store, in id order, as one PointCloud2 on `cloud_topic` in
/// `scan_frame` (with a "time" field when the scan has per-point times), and its pose as world_frame -> scan_frame on /tf at the same stamp (the
/// scan's acquisition time). The bag is written to a temporary file beside `bag_path` and
/// renamed when complete. BadInput when the store cannot be read or the bag exists.
BagExportResult export_bag(const std::string& store_path, const std::string& bag_path,
                           const BagExportOptions& options);

}  // namespace vantage::ros
