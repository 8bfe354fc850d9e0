#pragma once
// What the mission's steps share (private to jobs/src/mission_*.cpp): the request, the
// site and what was learned about it (obstacles added), the robot, the store, the
// models, the localization and the state that the checkpoint saves.
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "mission_state.hpp"
#include "vantage/hw/simulator.hpp"
#include "vantage/hw/site_scene.hpp"
#include "vantage/jobs/mission.hpp"
#include "vantage/mapping/voxel_grid.hpp"
#include "vantage/planning/planning_scene.hpp"
#include "vantage/planning/view_planner.hpp"
#include "vantage/planning/roadmap.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage::jobs::mission {

class Localizer;
class ModelBuilder;
class RegionCheck;

/// Injected faults beyond the simulator's own (FaultModel): block=N.
struct MissionFaults {
  hw::FaultModel sim;
  int block = 0;  ///< unmapped obstacles on the first N legs of the tour
};
/// Parses the --inject text; BadInput naming the bad item.
MissionFaults parse_mission_faults(const std::string& spec);

struct Paths {
  std::string out, store, voxels, mesh, cloud, summary, report, nbv_dir;
  explicit Paths(const std::string& out_dir);
};

struct Context {
  const MissionRequest& request;
  Engine& engine;
  const RunOptions& options;
  Paths paths;
  MissionFaults faults;
  hw::SiteInput site;               ///< map as given (the scene's truth is built from it)
  SiteMap map;                      ///< the robot's map: the site's plus obstacles found
  std::shared_ptr<hw::Scene> scene;
  /// The in-process simulator; null when the mission drives another robot (`external`).
  std::unique_ptr<hw::Simulator> sim;
  std::unique_ptr<hw::Robot> external;
  hw::Robot* robot = nullptr;  ///< what the mission drives: sim or external
  hw::SimConfig robot_cfg;     ///< the robot's geometry (radius, heights, safety), either way
  std::unique_ptr<planning::Roadmap> roadmap;
  std::unique_ptr<planning::PlanningScene> planning_scene;
  std::unique_ptr<ScanStore> store;
  std::unique_ptr<mapping::VoxelGrid> voxels;
  std::unique_ptr<Localizer> localizer;
  std::unique_ptr<ModelBuilder> model;
  std::unique_ptr<RegionCheck> regions;  ///< null when the site has no regions
  MissionState state;
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();

  Context(const MissionRequest& r, Engine& e, const RunOptions& o);
  ~Context();

  double elapsed_s() const;
  bool cancelled() const { return options.cancel.cancelled(); }
  void progress(int stage, int view, int of, const std::string& doing) const;
  /// The roadmap and planning scene of the current map (after an obstacle is added).
  /// Free space for views and candidates is where the robot can drive: the roadmap
  /// component that the robot's estimated position joins, or before the robot is put
  /// down (or when it joins none) the main one.
  void rebuild_navigation();
  /// The robot's true position now, when its robot knows it (the simulator does).
  std::optional<Point2> true_position() const;
  /// The true pose of the scan just taken (T_world_scan), when the robot knows it.
  std::optional<Pose> true_scan_pose() const;
  /// Views taken in both stages (scanned or skipped).
  int views_attempted() const;
  /// A budget (views, distance, time) is spent: the reason, else empty.
  std::string budget_spent() const;
};

// ---- steps (mission_steps.cpp) ------------------------------------------------------------

/// Drives to `target` along the roadmap from the estimated position, replanning around
/// unmapped obstacles. Returns false (with `why`) when the target cannot be reached.
bool drive_to(Context& ctx, const Point2& target, ViewRecord& view, std::string& why);
/// Scans with retries, stores the scan with its initial pose and covariance, and writes
/// the checkpoint in the same transaction. Returns false when every attempt failed.
bool scan_and_store(Context& ctx, ViewRecord& view);
/// Writes the checkpoint alone (a view skipped, a stage ended).
void save_checkpoint(Context& ctx);

// ---- setup (mission_setup.cpp) -------------------------------------------------------------

/// Loads the site, builds the scene (with injected obstacles), the robot and the store;
/// plans stage 1 or restores the state from the checkpoint.
void set_up(Context& ctx);
/// Stage 1's view planning settings (the seed's method's with --method seed).
planning::InitialViewConfig stage1_view_config(const MissionRequest& request);
/// Turns stage 1's settings into the seed's method's: no targeted resampling, no
/// pruning, its own range (MissionConfig::Stage1::seed_planner_range_m).
void seed_method_views(planning::InitialViewConfig& cfg, const MissionRequest& request);

}  // namespace vantage::jobs::mission
