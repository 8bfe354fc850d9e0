#pragma once
// The mobile robot (seed section 3: the AVENUE ATRV-2 base): drives a path and carries
// the sensors of sensors.hpp. The pose estimate is not the robot's job: it exposes the
// inputs (odometry, GPS, compass, camera, WiFi) and the localization module fuses them.
// A real-robot driver implements this class beside the simulator (simulator.hpp).
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vantage/hw/sensors.hpp"
#include "vantage/storage/site_map.hpp"

namespace vantage::hw {

struct FollowOptions {
  double speed = 1.0;  ///< metres per second along the path
  /// Called at every control step with the distance driven so far along the path and
  /// the path's length (metres). Returning false stops the robot (like stop()).
  std::function<bool(double done_m, double total_m)> on_progress{};
  void validate() const;  ///< BadInput naming the field
};

enum class FollowStatus { arrived, blocked, stopped };
const char* to_string(FollowStatus s) noexcept;

struct FollowResult {
  FollowStatus status = FollowStatus::stopped;
  double distance = 0;   ///< metres driven along the path
  double duration = 0;   ///< seconds
  /// For `blocked`: where the robot stopped (world, metres; it stands in front of the
  /// obstacle), the point of the obstacle that blocked it, and what it is.
  Point2 stopped_at{0, 0};
  Point2 obstacle_at{0, 0};
  std::string obstacle;  ///< e.g. "vehicle 'car-2'" (the scene object's kind and id)
  std::string reason;    ///< human-readable sentence
};

class Robot {
 public:
  virtual ~Robot() = default;
  /// Drives the polyline `path` (world frame, metres; the first point should be near
  /// the robot). Returns when it arrives at the last point, is blocked (it stops in
  /// front of the obstacle, a safety distance short) or is stopped. Throws BadInput for
  /// a path of fewer than 2 points or bad options, DeviceError on a drive fault.
  virtual FollowResult follow(const std::vector<Point2>& path, const FollowOptions& options) = 0;
  /// Asks a running follow() to stop at its next control step; thread-safe.
  virtual void stop() = 0;
  /// Robot clock, seconds.
  virtual double time() const = 0;

  /// What a simulator knows and a real robot does not: the true pose T_world_robot now,
  /// for evaluation only (pose errors in the report), never for a decision.
  virtual std::optional<Pose> ground_truth() { return std::nullopt; }

  virtual Scanner& scanner() = 0;
  virtual Odometry& odometry() = 0;
  virtual Gps& gps() = 0;
  virtual Compass& compass() = 0;
  virtual OmniCamera& camera() = 0;
  virtual WifiScanner& wifi() = 0;
};

}  // namespace vantage::hw
