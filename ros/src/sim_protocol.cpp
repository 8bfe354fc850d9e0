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
  char text[512];
  int n = std::snprintf(text, sizeof text, "%s after %.9f m in %zu steps at %lld ns", word, r.distance, steps,
                        static_cast<long long>(end_ns));
  if (r.status == hw::FollowStatus::blocked && n > 0 && static_cast<std::size_t>(n) < sizeof text)
    std::snprintf(text + n, sizeof text - static_cast<std::size_t>(n),
                  "; stopped at %.9f,%.9f; obstacle at %.9f,%.9f; what: %s; reason: %s", r.stopped_at.x(),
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

}  // namespace vantage::ros
