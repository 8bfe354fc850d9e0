#include "sim_protocol.hpp"

#include <cmath>
#include <cstdio>

namespace vantage::ros {

::ros::Time stamp_of_ns(std::int64_t ns, std::int64_t origin_s) {
  ns += origin_s * 1000000000;
  return ::ros::Time(static_cast<std::uint32_t>(ns / 1000000000), static_cast<std::uint32_t>(ns % 1000000000));
}

std::int64_t ns_of_stamp(const ::ros::Time& t, std::int64_t origin_s) {
  return (static_cast<std::int64_t>(t.sec) - origin_s) * 1000000000 + t.nsec;
}

std::int64_t ns_of_seconds(double t) { return std::llround(t * 1e9); }
double seconds_of_ns(std::int64_t ns) { return static_cast<double>(ns) / 1e9; }

std::string format_goal_report(const hw::FollowResult& r, std::size_t steps, std::int64_t end_ns) {
  const char* word = r.status == hw::FollowStatus::arrived   ? "arrived"
                     : r.status == hw::FollowStatus::blocked ? "blocked"
                                                             : "stopped";
  // %.17g: a double comes back to the bit (with %.9f, a distance or stop rounded to the
  // nanometre set the two missions apart by centimetres some views later).
  char text[640];
  int n = std::snprintf(text, sizeof text, "%s after %.17g m in %zu steps at %lld ns", word, r.distance, steps,
                        static_cast<long long>(end_ns));
  if (r.status == hw::FollowStatus::blocked && n > 0 && static_cast<std::size_t>(n) < sizeof text)
    std::snprintf(text + n, sizeof text - static_cast<std::size_t>(n),
                  "; stopped at %.17g,%.17g; obstacle at %.17g,%.17g; what: %s; reason: %s", r.stopped_at.x(),
                  r.stopped_at.y(), r.obstacle_at.x(), r.obstacle_at.y(), r.obstacle.c_str(), r.reason.c_str());
  return text;
}

GoalReport parse_goal_report(const std::string& text) {
  GoalReport r;
  r.has_distance = std::sscanf(text.c_str(), "%*[a-z] after %lf m", &r.distance) == 1;
  long long ns = 0;
  unsigned long long steps = 0;
  if (const auto at = text.find(" m in "); at != std::string::npos &&
      std::sscanf(text.c_str() + at, " m in %llu steps at %lld ns", &steps, &ns) == 2) {
    r.has_end = true;
    r.steps = steps;
    r.end_ns = ns;
  }
  double sx, sy, ox, oy;
  const auto at = text.find("; stopped at ");
  if (at != std::string::npos &&
      std::sscanf(text.c_str() + at, "; stopped at %lf,%lf; obstacle at %lf,%lf", &sx, &sy, &ox, &oy) == 4) {
    r.has_obstacle = true;
    r.stopped_at = {sx, sy};
    r.obstacle_at = {ox, oy};
    const auto w = text.find("; what: "), why = text.find("; reason: ");
    if (w != std::string::npos) r.what = text.substr(w + 8, why == std::string::npos ? std::string::npos : why - w - 8);
    if (why != std::string::npos) r.reason = text.substr(why + 10);
  }
  return r;
}

std::string format_scan_answer(std::int64_t cloud_ns, std::int64_t now_ns) {
  char msg[96];
  std::snprintf(msg, sizeof msg, "cloud at %lld ns; now %lld ns", static_cast<long long>(cloud_ns),
                static_cast<long long>(now_ns));
  return msg;
}

void parse_scan_answer(const std::string& text, std::int64_t& cloud_ns, std::int64_t& now_ns) {
  long long c = -1, n = -1;
  std::sscanf(text.c_str(), "cloud at %lld ns; now %lld ns", &c, &n);
  cloud_ns = c;
  now_ns = n;
}

vantage_msgs::Scan::Request scan_request(const hw::ScanSettings& s) {
  vantage_msgs::Scan::Request q;
  q.h_fov = s.h_fov, q.v_min = s.v_min, q.v_max = s.v_max;
  q.h_resolution = s.h_resolution, q.v_resolution = s.v_resolution;
  q.min_range = s.min_range, q.max_range = s.max_range;
  q.intensity = s.intensity, q.duration = s.duration;
  q.range_noise = s.range_noise, q.max_grazing = s.max_grazing, q.ground_max_grazing = s.ground_max_grazing;
  return q;
}

hw::ScanSettings scan_settings(const vantage_msgs::Scan::Request& q) {
  hw::ScanSettings s;
  s.h_fov = q.h_fov, s.v_min = q.v_min, s.v_max = q.v_max;
  s.h_resolution = q.h_resolution, s.v_resolution = q.v_resolution;
  s.min_range = q.min_range, s.max_range = q.max_range;
  s.intensity = q.intensity, s.duration = q.duration;
  s.range_noise = q.range_noise, s.max_grazing = q.max_grazing, s.ground_max_grazing = q.ground_max_grazing;
  return s;
}

}  // namespace vantage::ros
