#include "vantage/ros/messages.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <sensor_msgs/image_encodings.h>

#include "vantage/engine/error.hpp"

namespace vantage::ros {

Pose to_pose(const geometry_msgs::Pose& msg) {
  Eigen::Quaterniond q(msg.orientation.w, msg.orientation.x, msg.orientation.y, msg.orientation.z);
  // An all-zero quaternion is a driver's "no orientation": the identity.
  q = q.norm() > 1e-12 ? q.normalized() : Eigen::Quaterniond::Identity();
  Pose p = Pose::Identity();
  p.linear() = q.toRotationMatrix();
  p.translation() = Eigen::Vector3d(msg.position.x, msg.position.y, msg.position.z);
  return p;
}

Pose to_pose(const geometry_msgs::Transform& msg) {
  geometry_msgs::Pose p;
  p.position.x = msg.translation.x;
  p.position.y = msg.translation.y;
  p.position.z = msg.translation.z;
  p.orientation = msg.rotation;
  return to_pose(p);
}

geometry_msgs::Pose to_pose_msg(const Pose& pose) {
  geometry_msgs::Pose m;
  const Eigen::Quaterniond q(pose.rotation());
  m.position.x = pose.translation().x();
  m.position.y = pose.translation().y();
  m.position.z = pose.translation().z();
  m.orientation.x = q.x();
  m.orientation.y = q.y();
  m.orientation.z = q.z();
  m.orientation.w = q.w();
  return m;
}

geometry_msgs::Transform to_transform_msg(const Pose& pose) {
  const geometry_msgs::Pose p = to_pose_msg(pose);
  geometry_msgs::Transform t;
  t.translation.x = p.position.x;
  t.translation.y = p.position.y;
  t.translation.z = p.position.z;
  t.rotation = p.orientation;
  return t;
}

std::optional<PoseCovariance> to_covariance(const boost::array<double, 36>& msg) {
  PoseCovariance c;
  bool any = false;
  for (int r = 0; r < 6; ++r)
    for (int k = 0; k < 6; ++k) {
      const double v = msg[static_cast<std::size_t>(6 * r + k)];
      if (!std::isfinite(v)) return std::nullopt;
      c(r, k) = v;
      any = any || v != 0;
    }
  if (!any) return std::nullopt;
  return c;
}

boost::array<double, 36> to_covariance_msg(const std::optional<PoseCovariance>& cov) {
  boost::array<double, 36> m{};
  if (cov)
    for (int r = 0; r < 6; ++r)
      for (int k = 0; k < 6; ++k) m[static_cast<std::size_t>(6 * r + k)] = (*cov)(r, k);
  return m;
}

double heading_of(const Eigen::Quaterniond& q) {
  // Yaw of the ZYX Euler angles: atan2 of the rotated x axis.
  const Eigen::Vector3d x = q.normalized() * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

// ---- point clouds -------------------------------------------------------------------------

namespace {

using sensor_msgs::PointField;

std::size_t field_size(std::uint8_t datatype) {
  switch (datatype) {
    case PointField::INT8:
    case PointField::UINT8: return 1;
    case PointField::INT16:
    case PointField::UINT16: return 2;
    case PointField::INT32:
    case PointField::UINT32:
    case PointField::FLOAT32: return 4;
    case PointField::FLOAT64: return 8;
    default: return 0;
  }
}

/// One numeric field of a point as double (byte-swapped for big-endian clouds).
double read_field(const std::uint8_t* p, std::uint8_t datatype, bool swap) {
  std::uint8_t b[8];
  const std::size_t n = field_size(datatype);
  std::memcpy(b, p, n);
  if (swap) std::reverse(b, b + n);
  switch (datatype) {
    case PointField::INT8: { std::int8_t v; std::memcpy(&v, b, 1); return v; }
    case PointField::UINT8: return b[0];
    case PointField::INT16: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
    case PointField::UINT16: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
    case PointField::INT32: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
    case PointField::UINT32: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
    case PointField::FLOAT32: { float v; std::memcpy(&v, b, 4); return v; }
    default: { double v; std::memcpy(&v, b, 8); return v; }
  }
}

const PointField* find_field(const sensor_msgs::PointCloud2& msg, std::initializer_list<const char*> names) {
  for (const char* name : names)
    for (const PointField& f : msg.fields)
      if (f.name == name) return &f;
  return nullptr;
}

}  // namespace

CloudPoints from_cloud2(const sensor_msgs::PointCloud2& msg, const std::string& what) {
  const auto fail = [&](const std::string& why) { return bad_input(what + ": PointCloud2: " + why); };
  const std::size_t n = std::size_t{msg.width} * msg.height;
  if (msg.point_step == 0 && n > 0) throw fail("point_step is 0");
  if (std::size_t{msg.row_step} < std::size_t{msg.width} * msg.point_step)
    throw fail("row_step " + std::to_string(msg.row_step) + " is less than width x point_step");
  if (msg.data.size() < std::size_t{msg.row_step} * msg.height)
    throw fail("data holds " + std::to_string(msg.data.size()) + " bytes, its layout needs " +
               std::to_string(std::size_t{msg.row_step} * msg.height));
  for (const PointField& f : msg.fields) {
    if (field_size(f.datatype) == 0) throw fail("field '" + f.name + "' has unknown datatype " + std::to_string(f.datatype));
    if (std::size_t{f.offset} + field_size(f.datatype) > msg.point_step)
      throw fail("field '" + f.name + "' runs past point_step " + std::to_string(msg.point_step));
  }
  const PointField* fx = find_field(msg, {"x"});
  const PointField* fy = find_field(msg, {"y"});
  const PointField* fz = find_field(msg, {"z"});
  if (!fx || !fy || !fz) throw fail("no x, y and z fields");
  for (const PointField* f : {fx, fy, fz})
    if (f->datatype != PointField::FLOAT32 && f->datatype != PointField::FLOAT64)
      throw fail("field '" + f->name + "' is not float32 or float64");
  const PointField* fi = find_field(msg, {"intensity", "i"});
  const PointField* ft = find_field(msg, {"time", "t", "timestamp", "time_stamp"});
  const bool swap = msg.is_bigendian != 0;
  const double stamp = to_seconds(msg.header.stamp);

  CloudPoints out;
  out.points.reserve(n, fi != nullptr, false);
  if (ft) out.time.reserve(n);
  for (std::size_t row = 0; row < msg.height; ++row)
    for (std::size_t col = 0; col < msg.width; ++col) {
      const std::uint8_t* p = msg.data.data() + row * msg.row_step + col * msg.point_step;
      const double x = read_field(p + fx->offset, fx->datatype, swap);
      const double y = read_field(p + fy->offset, fy->datatype, swap);
      const double z = read_field(p + fz->offset, fz->datatype, swap);
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
        ++out.dropped_invalid;
        continue;
      }
      out.points.x.push_back(static_cast<float>(x));
      out.points.y.push_back(static_cast<float>(y));
      out.points.z.push_back(static_cast<float>(z));
      if (fi) out.points.intensity.push_back(static_cast<float>(read_field(p + fi->offset, fi->datatype, swap)));
      if (ft) {
        double t = read_field(p + ft->offset, ft->datatype, swap);
        if (ft->datatype == PointField::FLOAT32 || ft->datatype == PointField::FLOAT64) {
          if (t > 1e9) t -= stamp;  // absolute UNIX seconds
        } else {
          t *= 1e-9;  // nanoseconds after the stamp
        }
        out.time.push_back(t);
      }
    }
  return out;
}

sensor_msgs::PointCloud2 to_cloud2(const PointCloud& points, const std_msgs::Header& header,
                                   const std::vector<double>* time) {
  if (time && time->size() != points.size())
    throw bad_input("to_cloud2: " + std::to_string(time->size()) + " times for " + std::to_string(points.size()) +
                    " points");
  sensor_msgs::PointCloud2 m;
  m.header = header;
  std::vector<std::string> names = {"x", "y", "z"};
  if (points.has_intensity()) names.push_back("intensity");
  if (time) names.push_back("time");
  for (std::size_t k = 0; k < names.size(); ++k) {
    PointField f;
    f.name = names[k];
    f.offset = static_cast<std::uint32_t>(4 * k);
    f.datatype = PointField::FLOAT32;
    f.count = 1;
    m.fields.push_back(f);
  }
  m.height = 1;
  m.width = static_cast<std::uint32_t>(points.size());
  m.is_bigendian = false;
  m.point_step = static_cast<std::uint32_t>(4 * names.size());
  m.row_step = m.point_step * m.width;
  m.is_dense = true;
  m.data.resize(std::size_t{m.row_step});
  for (std::size_t i = 0; i < points.size(); ++i) {
    float v[5] = {points.x[i], points.y[i], points.z[i], 0, 0};
    std::size_t k = 3;
    if (points.has_intensity()) v[k++] = points.intensity[i];
    if (time) v[k++] = static_cast<float>((*time)[i]);
    std::memcpy(m.data.data() + i * m.point_step, v, m.point_step);
  }
  return m;
}

// ---- odometry, GPS, compass, camera ------------------------------------------------------

hw::OdometryReading to_odometry_reading(const nav_msgs::Odometry& msg) {
  const Pose p = to_pose(msg.pose.pose);
  hw::OdometryReading r;
  r.x = p.translation().x();
  r.y = p.translation().y();
  r.heading = heading_of(Eigen::Quaterniond(p.rotation()));
  r.time = to_seconds(msg.header.stamp);
  return r;
}

std::optional<hw::GpsFix> to_gps_fix(const sensor_msgs::NavSatFix& msg, const MapProjection& projection,
                                     double altitude_origin, double default_sigma) {
  if (msg.status.status == sensor_msgs::NavSatStatus::STATUS_NO_FIX) return std::nullopt;
  if (!std::isfinite(msg.latitude) || !std::isfinite(msg.longitude)) return std::nullopt;
  const Point2 local = projection.to_local({msg.longitude, msg.latitude});
  if (!std::isfinite(local.x()) || !std::isfinite(local.y())) return std::nullopt;
  hw::GpsFix fix;
  fix.x = local.x();
  fix.y = local.y();
  fix.z = std::isfinite(msg.altitude) ? msg.altitude - altitude_origin : 0.0;
  fix.quality = msg.status.status >= sensor_msgs::NavSatStatus::STATUS_SBAS_FIX ? hw::GpsQuality::differential
                                                                               : hw::GpsQuality::standalone;
  const double vxx = msg.position_covariance[0], vyy = msg.position_covariance[4];
  const bool stated = msg.position_covariance_type != sensor_msgs::NavSatFix::COVARIANCE_TYPE_UNKNOWN &&
                      std::isfinite(vxx) && std::isfinite(vyy) && vxx > 0 && vyy > 0;
  fix.sigma = stated ? std::sqrt(0.5 * (vxx + vyy)) : default_sigma;
  fix.satellites = 0;  // NavSatFix does not say
  fix.time = to_seconds(msg.header.stamp);
  return fix;
}

hw::CompassReading to_compass_reading(const sensor_msgs::Imu& msg, double default_sigma, const std::string& what) {
  if (msg.orientation_covariance[0] == -1) throw bad_input(what + ": the IMU reports no orientation (covariance[0] = -1)");
  const Eigen::Quaterniond q(msg.orientation.w, msg.orientation.x, msg.orientation.y, msg.orientation.z);
  if (!(q.norm() > 1e-12)) throw bad_input(what + ": the IMU's orientation is a zero quaternion");
  hw::CompassReading r;
  r.heading = heading_of(q);
  const double var = msg.orientation_covariance[8];
  r.sigma = std::isfinite(var) && var > 0 ? std::sqrt(var) : default_sigma;
  r.time = to_seconds(msg.header.stamp);
  return r;
}

hw::RgbImage to_rgb_image(const sensor_msgs::Image& msg, const std::string& what) {
  namespace enc = sensor_msgs::image_encodings;
  int channels = 0;
  bool bgr = false;
  if (msg.encoding == enc::RGB8) channels = 3;
  else if (msg.encoding == enc::BGR8) channels = 3, bgr = true;
  else if (msg.encoding == enc::RGBA8) channels = 4;
  else if (msg.encoding == enc::BGRA8) channels = 4, bgr = true;
  else if (msg.encoding == enc::MONO8) channels = 1;
  else throw bad_input(what + ": image encoding '" + msg.encoding + "' is not rgb8, bgr8, rgba8, bgra8 or mono8");
  if (std::size_t{msg.step} < std::size_t{msg.width} * channels || msg.data.size() < std::size_t{msg.step} * msg.height)
    throw bad_input(what + ": image data is shorter than height x step");
  hw::RgbImage img;
  img.width = static_cast<int>(msg.width);
  img.height = static_cast<int>(msg.height);
  img.pixels.resize(std::size_t{msg.width} * msg.height * 3);
  for (std::size_t r = 0; r < msg.height; ++r)
    for (std::size_t c = 0; c < msg.width; ++c) {
      const std::uint8_t* s = msg.data.data() + r * msg.step + c * channels;
      std::uint8_t* d = img.pixels.data() + 3 * (r * msg.width + c);
      if (channels == 1) d[0] = d[1] = d[2] = s[0];
      else {
        d[0] = s[bgr ? 2 : 0];
        d[1] = s[1];
        d[2] = s[bgr ? 0 : 2];
      }
    }
  return img;
}

sensor_msgs::Image to_image_msg(const hw::RgbImage& image, const std_msgs::Header& header) {
  sensor_msgs::Image m;
  m.header = header;
  m.width = static_cast<std::uint32_t>(image.width);
  m.height = static_cast<std::uint32_t>(image.height);
  m.encoding = sensor_msgs::image_encodings::RGB8;
  m.is_bigendian = false;
  m.step = 3 * m.width;
  m.data = image.pixels;
  return m;
}

double to_seconds(const ::ros::Time& t) { return t.toSec(); }

::ros::Time to_ros_time(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return ::ros::Time(0, 0);
  const double s = std::floor(seconds);
  auto ns = static_cast<std::uint32_t>(std::llround((seconds - s) * 1e9));
  auto sec = static_cast<std::uint32_t>(s);
  if (ns >= 1000000000u) ++sec, ns -= 1000000000u;
  return ::ros::Time(sec, ns);
}

void move_cloud(PointCloud& c, const Pose& T) {
  if (T.isApprox(Pose::Identity(), 1e-12)) return;
  const Eigen::Matrix3d R = T.rotation();
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3d p = T * c.point(i).cast<double>();
    c.x[i] = static_cast<float>(p.x()), c.y[i] = static_cast<float>(p.y()), c.z[i] = static_cast<float>(p.z());
    if (c.has_normals()) {
      const Eigen::Vector3d n = R * c.normal(i).cast<double>();
      c.nx[i] = static_cast<float>(n.x()), c.ny[i] = static_cast<float>(n.y()), c.nz[i] = static_cast<float>(n.z());
    }
  }
}

}  // namespace vantage::ros
