// What the simulator node and a RosRobot add to the standard messages (ros/src/
// sim_protocol.hpp): the goal report, the scan answer and the scan settings come back to
// the bit, and another driver's texts read as "nothing said".
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sim_protocol.hpp"

namespace vantage::ros {
namespace {

TEST(RosProtocol, AGoalReportComesBackToTheBit) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e4, 1e4);
  for (int k = 0; k < 200; ++k) {
    hw::FollowResult r;
    r.status = k % 3 == 0 ? hw::FollowStatus::arrived : k % 3 == 1 ? hw::FollowStatus::blocked : hw::FollowStatus::stopped;
    r.distance = std::abs(u(rng)) * (k % 5 == 0 ? 1e-12 : 1);
    r.stopped_at = {u(rng), u(rng)};
    r.obstacle_at = {u(rng), u(rng)};
    r.obstacle = "vehicle 'van'";
    r.reason = "a return 0.8 m ahead; stopped";
    const std::int64_t end = 1234567890123 + k;
    const GoalReport g = parse_goal_report(format_goal_report(r, 17 + k, end));
    ASSERT_TRUE(g.has_distance && g.has_end);
    EXPECT_EQ(g.distance, r.distance);  // exactly: a nanometre here was centimetres later
    EXPECT_EQ(g.steps, 17u + k);
    EXPECT_EQ(g.end_ns, end);
    ASSERT_EQ(g.has_obstacle, r.status == hw::FollowStatus::blocked);
    if (g.has_obstacle) {
      EXPECT_EQ(g.stopped_at, r.stopped_at);
      EXPECT_EQ(g.obstacle_at, r.obstacle_at);
      EXPECT_EQ(g.what, r.obstacle);
      EXPECT_EQ(g.reason, r.reason);
    }
  }
  const GoalReport other = parse_goal_report("Goal reached.");  // move_base's own text
  EXPECT_FALSE(other.has_distance || other.has_end || other.has_obstacle);
}

TEST(RosProtocol, AScanAnswerAndScanSettingsComeBack) {
  std::int64_t cloud = 0, now = 0;
  parse_scan_answer(format_scan_answer(1000000000123, 1000000009999), cloud, now);
  EXPECT_EQ(cloud, 1000000000123);
  EXPECT_EQ(now, 1000000009999);
  parse_scan_answer("scan started", cloud, now);  // a driver's own Trigger answer
  EXPECT_EQ(cloud, -1);
  EXPECT_EQ(now, -1);

  hw::ScanSettings s;
  s.h_fov = 1.25, s.v_min = -0.6, s.v_max = 0.17, s.h_resolution = 0.0175, s.v_resolution = 0.02;
  s.min_range = 0.7, s.max_range = 5, s.intensity = false, s.duration = 2;
  s.range_noise = 0.003, s.max_grazing = 1.5, s.ground_max_grazing = 1.55;
  const hw::ScanSettings t = scan_settings(scan_request(s));
  for (const auto& [a, b] : {std::pair{s.h_fov, t.h_fov}, {s.v_min, t.v_min}, {s.v_max, t.v_max},
                             {s.h_resolution, t.h_resolution}, {s.v_resolution, t.v_resolution},
                             {s.min_range, t.min_range}, {s.max_range, t.max_range}, {s.duration, t.duration},
                             {s.range_noise, t.range_noise}, {s.max_grazing, t.max_grazing},
                             {s.ground_max_grazing, t.ground_max_grazing}})
    EXPECT_EQ(a, b);
  EXPECT_EQ(t.intensity, s.intensity);
}

}  // namespace
}  // namespace vantage::ros
