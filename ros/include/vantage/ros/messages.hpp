#pragma once
// Vantage's plain types to and from ROS 1 messages, in one small file so that a ROS 2
// adapter is the same size (issue 18). Frames follow REP 103 and REP 105: x east, y north,
// z up in the world (ENU), headings counter-clockwise from east, as Vantage's own.
//
// Errors: a message that cannot be read (a cloud without x, y and z, a data buffer shorter
// than its layout says, an encoding that is not an image's) throws a BadInput Error that
// names `what` (the topic, say) and what is wrong.
#include <optional>
#include <string>
#include <vector>

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Transform.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>

#include "vantage/hw/sensors.hpp"
#include "vantage/storage/point_cloud.hpp"
#include "vantage/storage/pose.hpp"
#include "vantage/storage/scan_store.hpp"
#include "vantage/storage/site_projection.hpp"

namespace vantage::ros {

// ---- poses ------------------------------------------------------------------------------

Pose to_pose(const geometry_msgs::Pose& msg);
Pose to_pose(const geometry_msgs::Transform& msg);
geometry_msgs::Pose to_pose_msg(const Pose& pose);
geometry_msgs::Transform to_transform_msg(const Pose& pose);
/// A ROS 6x6 covariance (row-major; x, y, z, rotation about x, y, z: Vantage's order too),
/// or nullopt when it is all zeros (a driver's "unknown") or not finite.
std::optional<PoseCovariance> to_covariance(const boost::array<double, 36>& msg);
boost::array<double, 36> to_covariance_msg(const std::optional<PoseCovariance>& cov);
/// Heading (yaw about z, radians, counter-clockwise from x) of a rotation.
double heading_of(const Eigen::Quaterniond& q);

// ---- point clouds -----------------------------------------------------------------------

struct CloudPoints {
  PointCloud points;          ///< in the message's frame; no NaN or infinite point
  /// Per point: seconds after the header's stamp; empty when the cloud has no time field.
  std::vector<double> time;
  std::size_t dropped_invalid = 0;  ///< points with a NaN or infinite coordinate (organized clouds)
};

/// Reads x, y, z (float32 or float64), the intensity when a field "intensity" or "i" of any
/// numeric type exists, and per-point time from a field "time", "t", "timestamp" or
/// "time_stamp": float fields as seconds after the stamp (values over 1e9 as absolute UNIX
/// seconds), integer fields as nanoseconds after it (Ouster's "t"). Big-endian clouds are
/// byte-swapped.
CloudPoints from_cloud2(const sensor_msgs::PointCloud2& msg, const std::string& what);

/// An unorganized cloud (height 1) of float32 x, y, z, intensity when the points have one,
/// and "time" (float32 seconds after the stamp) when `time` is given (one per point).
sensor_msgs::PointCloud2 to_cloud2(const PointCloud& points, const std_msgs::Header& header,
                                   const std::vector<double>* time = nullptr);

/// Moves `cloud` by `T` in place (points, and normals turned), for a frame change tf names:
/// the scanner's mount (ros_robot.cpp, sim_node.cpp). Identity leaves it untouched, bit for bit.
void move_cloud(PointCloud& cloud, const Pose& T);

// ---- odometry, GPS, compass, camera ---------------------------------------------------------

/// x, y and heading of the pose (in the odometry's frame), its stamp as the time. The
/// distance is not in the message: the caller integrates it.
hw::OdometryReading to_odometry_reading(const nav_msgs::Odometry& msg);

/// The fix in the site's local frame through `projection` (a wgs84 MapFrame), z the altitude
/// less `altitude_origin`. nullopt for STATUS_NO_FIX or a non-finite position. Status FIX is
/// a standalone fix, SBAS and GBAS differential; sigma from the covariance's horizontal
/// variances when the driver states them, else `default_sigma` (1 sigma, metres).
std::optional<hw::GpsFix> to_gps_fix(const sensor_msgs::NavSatFix& msg, const MapProjection& projection,
                                     double altitude_origin, double default_sigma);

/// The heading of an IMU's orientation (REP 103: ENU, so 0 is east). Its sigma from the
/// orientation covariance's yaw variance, else `default_sigma`. BadInput when the driver says
/// it has no orientation (covariance[0] == -1, sensor_msgs/Imu's convention).
hw::CompassReading to_compass_reading(const sensor_msgs::Imu& msg, double default_sigma, const std::string& what);

/// rgb8, bgr8, rgba8, bgra8 and mono8 images as 8-bit RGB, honouring `step`.
hw::RgbImage to_rgb_image(const sensor_msgs::Image& msg, const std::string& what);
sensor_msgs::Image to_image_msg(const hw::RgbImage& image, const std_msgs::Header& header);

/// ROS time (seconds since the UNIX epoch) as double and back.
double to_seconds(const ::ros::Time& t);
::ros::Time to_ros_time(double seconds);

}  // namespace vantage::ros
