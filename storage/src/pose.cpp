#include "vantage/storage/pose.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <vector>

#include "vantage/engine/error.hpp"

namespace vantage {

Pose parse_pose(const std::string& text, const std::string& what) {
  std::vector<double> values;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    const std::string field = text.substr(start, comma - start);
    double v = 0;
    const char* first = field.data();
    const char* last = field.data() + field.size();
    while (first < last && *first == ' ') ++first;
    auto [ptr, ec] = std::from_chars(first, last, v);
    if (ec != std::errc() || ptr != last || !std::isfinite(v)) {
      throw bad_input(what + ": '" + field + "' is not a finite number in pose '" + text +
                      "' (expected tx,ty,tz,qx,qy,qz,qw)");
    }
    values.push_back(v);
    start = comma + 1;
  }
  if (values.size() != 7) {
    throw bad_input(what + ": expected 7 comma-separated numbers tx,ty,tz,qx,qy,qz,qw, got " +
                    std::to_string(values.size()) + " in '" + text + "'");
  }
  Eigen::Quaterniond q(values[6], values[3], values[4], values[5]);
  if (q.norm() < 1e-9) throw bad_input(what + ": quaternion has zero length in '" + text + "'");
  q.normalize();
  Pose pose = Pose::Identity();
  pose.linear() = q.toRotationMatrix();
  pose.translation() = Eigen::Vector3d(values[0], values[1], values[2]);
  return pose;
}

std::vector<double> parse_numbers(const std::string& text, const std::string& what, std::size_t min_count,
                                  std::size_t max_count, const std::string& form) {
  std::vector<double> values;
  std::size_t start = 0;
  while (start <= text.size() && values.size() <= max_count) {
    std::size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    const char* first = text.data() + start;
    const char* last = text.data() + comma;
    while (first < last && *first == ' ') ++first;
    while (last > first && last[-1] == ' ') --last;
    double v = 0;
    const auto [ptr, ec] = std::from_chars(first, last, v);
    if (first == last || ec != std::errc() || ptr != last || !std::isfinite(v)) {
      values.clear();
      break;
    }
    values.push_back(v);
    start = comma + 1;
  }
  if (values.size() < min_count || values.size() > max_count)
    throw bad_input(what + " '" + text + "': expected " + form);
  return values;
}

std::string format_pose(const Pose& pose) {
  const Eigen::Quaterniond q(pose.rotation());
  const Eigen::Vector3d t = pose.translation();
  char buf[256];
  std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g", t.x(), t.y(), t.z(),
                q.x(), q.y(), q.z(), q.w());
  return buf;
}

std::array<double, 16> pose_to_row_major(const Pose& pose) {
  std::array<double, 16> m{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m[static_cast<std::size_t>(r * 4 + c)] = pose.matrix()(r, c);
  return m;
}

Pose pose_from_row_major(const std::array<double, 16>& m) {
  Pose pose = Pose::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) pose.matrix()(r, c) = m[static_cast<std::size_t>(r * 4 + c)];
  return pose;
}

}  // namespace vantage
