#pragma once
// Simulator: the embedded default robot. It drives a true pose through a Scene and
// implements Robot and every sensor of sensors.hpp with the models of sim_models.hpp.
// The true pose is known only here (true_pose(), trajectory(), scan_truth()): what
// the rest of Vantage sees goes through the Robot interface, as with a real robot.
//
// Motion: follow() moves along the path at the set speed in control steps of
// SimConfig::control_dt; before each step it casts a fan of rays ahead over the
// robot's width and height, and stops `safety` metres short of anything it would hit
// (buildings included: a path into a wall is blocked too), reporting the object.
//
// Thread-safety: one thread drives the simulator; stop() may be called from any thread.
#include <atomic>
#include <memory>

#include "vantage/hw/robot.hpp"
#include "vantage/hw/sim_models.hpp"

namespace vantage::hw {

struct SimConfig {
  std::uint64_t seed = 1;
  double scanner_height = 1.0;  ///< scanner origin above the ground, metres
  double robot_radius = 0.5;    ///< half the robot's width, metres
  double body_height = 1.2;     ///< obstacles below this height block, metres
  double safety = 0.5;          ///< stop this far in front of an obstacle, metres
  double control_dt = 0.1;      ///< seconds per control step
  double clearance = 0.15;      ///< ground bumps lower than this do not block, metres
  /// Metres a planner adds for the error of the robot's pose estimate near buildings
  /// (GPS + odometry), on top of radius and safety: see drive_clearance().
  double pose_margin = 0.2;
  OdometryModel odometry;
  GpsModel gps;
  CompassModel compass;
  WifiModel wifi;
  CameraModel camera;
  FaultModel faults;
  void validate() const;  ///< BadInput naming the field

  /// The clearance (metres) that paths and views keep from everything mapped so that
  /// the safety stop never fires on the map itself: radius + safety + pose_margin. A
  /// path that keeps it has nothing within `safety` ahead of the robot's front, even
  /// where it turns (issue 14: the robot was stopped by mapped buildings).
  double drive_clearance() const { return robot_radius + safety + pose_margin; }
  /// The robot's width (metres): narrower gaps between footprints are closed
  /// (dissolve_footprints) rather than planned into.
  double width() const { return 2 * robot_radius; }
};

/// A true pose of the robot at a time (T_world_robot, robot on the ground).
struct TruePoseSample {
  double time = 0;
  Pose T_world_robot = Pose::Identity();
};

/// Ground truth of one scan.
struct ScanTruth {
  double time = 0;
  Pose T_world_scan = Pose::Identity();
};

/// Everything that moves during a simulation: with it a checkpointed mission continues
/// exactly as an uninterrupted one would (odometry and scan noise come from hash(seed,
/// counter), so those counters are the random state; GPS, compass and WiFi noise from
/// hash(seed, time of the reading), their counters only count). The trajectory log is not
/// part of it.
struct SimState {
  double x = 0, y = 0, heading = 0, time = 0;
  OdometryReading odometry;
  std::uint64_t odo_steps = 0, scans = 0, gps_reads = 0, compass_reads = 0, wifi_reads = 0;
  std::vector<ScanTruth> scan_truth;
};

class Simulator final : public Robot {
 public:
  /// Places the robot at (x, y) with `heading` (world frame) on the scene's ground.
  Simulator(std::shared_ptr<const Scene> scene, SimConfig config, double x, double y,
            double heading);
  ~Simulator() override;

  FollowResult follow(const std::vector<Point2>& path, const FollowOptions& options) override;
  void stop() override { stop_requested_ = true; }
  double time() const override;
  Scanner& scanner() override;
  Odometry& odometry() override;
  Gps& gps() override;
  Compass& compass() override;
  OmniCamera& camera() override;
  WifiScanner& wifi() override;

  // Ground truth, for evaluation and tests only.
  Pose true_pose() const;                      ///< T_world_robot now
  std::optional<Pose> ground_truth() override { return true_pose(); }
  Pose true_scanner_pose() const;              ///< T_world_scan of a scan taken now
  const std::vector<TruePoseSample>& trajectory() const;
  const std::vector<ScanTruth>& scan_truth() const;
  /// Moves the robot without driving (no odometry change); for set-ups only.
  void teleport(double x, double y, double heading);
  const Scene& scene() const;
  const SimConfig& config() const;
  void set_faults(const FaultModel& faults);
  SimState state() const;
  /// Continues from a state taken with state() of a simulator of the same scene and
  /// config (the scene and seed are not part of the state).
  void restore(const SimState& state);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> stop_requested_{false};
};

/// Writes the simulator's ground truth as JSON, atomically: {"trajectory": [{"time",
/// "T_world_robot"}], "scans": [{"time", "T_world_scan"}]}, poses as row-major 4x4
/// (world frame, metres). BadInput naming the path when it cannot be written.
void write_ground_truth(const std::string& path, const Simulator& sim);

}  // namespace vantage::hw
