#pragma once
// Where a bag's clouds get their poses (bag_import.cpp): /tf, an odometry topic or a GPS
// topic, read whole from the bag and looked up at a cloud's stamp.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <rosbag/bag.h>

#include "vantage/storage/pose.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage::ros::detail {

class PoseSource {
 public:
  virtual ~PoseSource() = default;
  /// The pose of a cloud in `frame` at `stamp` (UNIX seconds); nullopt where the source
  /// does not cover the stamp.
  virtual std::optional<Pose> at(double stamp, const std::string& frame) = 0;
  /// Its covariance there, when the source states one.
  virtual std::optional<PoseCovariance> covariance(double /*stamp*/) { return std::nullopt; }
  /// The stamps of the source's own samples within [t0, t1] (where it could show motion).
  virtual std::vector<double> samples(double t0, double t1) const = 0;
  /// The least translation that counts as motion (a GPS source's noise is larger).
  virtual double motion_floor() const { return 0; }
  /// How the source placed the cloud's frame, when it had to assume something.
  std::vector<std::string> notes;
};

/// "tf:FRAME", "odom:TOPIC" or "gps:TOPIC" over the bag; BadInput naming the topic when it
/// is missing or of the wrong type.
std::unique_ptr<PoseSource> make_pose_source(const rosbag::Bag& bag, const std::string& bag_path,
                                             const std::string& spec);

/// "TOPIC (TYPE), ..." of every topic in the bag, for error messages.
std::string topic_list(const rosbag::Bag& bag);
/// The type of `topic` in the bag, or "" when it has none.
std::string topic_type(const rosbag::Bag& bag, const std::string& topic);

}  // namespace vantage::ros::detail
