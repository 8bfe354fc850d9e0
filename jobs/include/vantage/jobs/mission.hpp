#pragma once
// The mission (issue 9, seed sections 4 and 5): autonomous site modeling end to end on
// a robot behind the hw interfaces (the simulator by default).
//
// Stage 1 plans the initial views from the 2-D map and orders them as a tour; for each
// view the robot drives the roadmap path, keeps its fused pose, checks its region,
// scans, stores the scan with its initial pose and covariance, registers it against
// the model and integrates it into the voxel grid. Stage 2 repeats next-best view,
// drive, scan, register, integrate until the best gain falls below the threshold or a
// budget is spent. The outputs go to OUTDIR: site.vantage, voxels.vdb, model.ply,
// cloud.ply, summary.json and report.html (nbv/step-NN.png for each stage-2 step).
//
// Every step is a graph on the engine: the drive and the scan are `device` jobs, the
// registration and integration of scan k are `cpu` jobs that run while the robot
// drives to view k + 1 in stage 1 (stage 2 needs them first: they decide the view).
//
// Crash safety: the mission's state is a checkpoint in the store, written in the same
// transaction as each scan. Killed at any moment, `--resume` continues from the last
// completed step with the simulator, the filter and the plan as they were, so it ends
// with the same views as an uninterrupted run of the same seed.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "vantage/engine/engine.hpp"
#include "vantage/hw/robot.hpp"
#include "vantage/hw/simulator.hpp"
#include "vantage/hw/sensors.hpp"
#include "vantage/jobs/mission_config.hpp"
#include "vantage/jobs/mission_observer.hpp"

namespace vantage::jobs {

/// What the progress display shows: stage, view k of n, what the robot is doing.
struct MissionProgress {
  int stage = 1;
  int view = 0;      ///< 1-based number of the current view in its stage
  int of = 0;        ///< views planned in stage 1; 0 in stage 2 (open-ended)
  std::string doing;  ///< "driving 12/55 m", "scanning", "registering", ...
};

struct MissionRequest {
  std::string site;      ///< a folder with site.geojson (+ scene.json), or a GeoJSON file
  std::string out_dir;   ///< created when missing
  std::uint64_t seed = 1;
  int max_views = 0;          ///< both stages together; 0 = no limit
  double max_distance = 0;    ///< metres driven; 0 = no limit
  double time_limit = 0;      ///< wall-clock seconds; 0 = no limit
  double voxel_size = 1.0;    ///< metres, the voxel model of stage 2 (the seed's)
  bool resume = false;        ///< continue the mission in out_dir
  /// Faults: scanner-fail=P, scanner-timeout=P, gps-off=A:B[;C:D]|all (robot seconds),
  /// block=N (an unmapped obstacle on each of the first N legs of the tour).
  std::string inject;
  bool compare_baseline = false;  ///< also run stage 1 alone and the seed's method
  int scan_attempts = 3;          ///< tries per view before it is skipped
  /// Every other constant, stage 2's stopping rules included (--config FILE.json).
  MissionConfig config;
  int samples = 1000;  ///< stage-1 candidate samples (the seed's 1000)
  double speed = 1.0;             ///< metres per second
  /// Where the facade coverage ceiling is cached per site; empty: $VANTAGE_CACHE_DIR,
  /// $XDG_CACHE_HOME/vantage or ~/.cache/vantage.
  std::string cache_dir;
  /// "vantage": both stages; "stage1": stage 1 alone; "seed": the seed's method as
  /// written (random samples only, no targeting or pruning) and no stage 2. The same
  /// robot, noise, faults and registration in each: `vantage evaluate` compares them.
  std::string method = "vantage";
  hw::ScanSettings scan = mission_scan_settings();
  std::function<void(const MissionProgress&)> on_progress;
  /// The robot to drive instead of the in-process simulator (`--robot ros`): made once the
  /// site is loaded, from its map and the start the mission plans from. The simulator's
  /// scene is still built (coverage, the ceiling, the baselines), but not driven.
  std::function<std::unique_ptr<hw::Robot>(const SiteMap& map, const Point2& start)> robot;
  /// Told of every step for a person to watch (`--publish`); none when null.
  std::shared_ptr<MissionObserver> observer;

  /// 0.25 deg steps, 80 m range: the mission's default sweep.
  static hw::ScanSettings mission_scan_settings();
  /// BadInput naming the field.
  void validate() const;
};

struct MissionResult {
  bool finished = false;         ///< false when stopped (SIGINT) before the end: resumable
  std::string stop_reason;
  int stage1_views = 0, stage2_views = 0;
  double distance_m = 0;
  double surface_coverage = 0;   ///< share of the true facade area (summary.json)
  std::string summary_json;      ///< the whole summary.json text
};

/// Runs (or resumes) the mission. BadInput for a bad site, request or out_dir (one that
/// holds another mission, or none to resume); Runtime when the hardware fails beyond
/// recovery. Cancelling options.cancel stops after the current step (not an error:
/// MissionResult::finished is false); a step it cuts short (one whose graph had not
/// started its robot part, the delivery's pose graph or mesh) is left out of the
/// checkpoint, and --resume redoes it.
MissionResult run_mission(Engine& engine, const MissionRequest& request,
                          const RunOptions& options = {});

/// Reads a mission checkpoint's text as --resume does (the fuzz target's entry);
/// BadInput naming `store_path` and the damaged key when it is not one to continue.
/// The simulator a mission with this seed drives (sensor noise, the camera of the region
/// check): what `vantage sim ros` serves so that a mission over ROS sees the same robot.
hw::SimConfig mission_sim_config(std::uint64_t seed);

void check_mission_checkpoint(const std::string& text, const std::string& store_path);

}  // namespace vantage::jobs
