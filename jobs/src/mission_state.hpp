#pragma once
// The mission's state between steps: what summary.json reports and what the checkpoint
// in the store holds (the checkpoint is this state as JSON, written in the same
// transaction as the scan of the step, so the two never disagree).
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vantage/hw/simulator.hpp"
#include "vantage/storage/scan_store.hpp"
#include "vantage/storage/site_map.hpp"

namespace vantage::jobs::mission {

inline constexpr const char* kCheckpointKey = "mission";
inline constexpr int kStateVersion = 2;  // 2: obstacles as outlines

struct ViewRecord {
  int index = 0;
  int stage = 1;
  Point2 target{0, 0};
  std::string status = "scanned";  ///< scanned | skipped
  std::string skip_reason;
  int attempts = 0;
  std::int64_t scan_id = 0;
  double distance_m = 0;  ///< driven to reach it
  Point2 position_true{0, 0}, position_estimated{0, 0};
  std::uint64_t points = 0;
  nlohmann::json region;        ///< {"name", "probability", "true"} or null
  nlohmann::json registration;  ///< {"status", "rmse", "inlier_fraction", "note"} or null
  nlohmann::json pose_error;    ///< registered vs truth, or null
  nlohmann::json pose_error_initial;
  double coverage_after = 0;
  nlohmann::json nbv;  ///< stage 2: gain, score, frontier, candidates, figure, time_s
};

struct PathRecord {
  int to_view = 0;
  std::vector<Point2> points;  ///< as driven (planned; a blocked one up to the stop)
  std::string status;          ///< arrived | blocked
  double length_m = 0;
};

/// An unmapped obstacle found on the way, as put on the robot's map.
struct AddedObstacle {
  Ring2 outline;     ///< footprint grown by the stopping distance
  std::string what;  ///< what the robot ran into
  std::string note;  ///< how the footprint was found when not by looking at it
  Point2 centre() const;
  double radius() const;  ///< of the smallest circle about centre() holding the outline
};

/// The planar pose filter's state as the checkpoint keeps it.
struct FilterState {
  double x = 0, y = 0, heading = 0, time = 0;
  std::vector<double> covariance;  ///< 9 numbers, row-major
  nlohmann::json extra;            ///< counters of the filter
};

struct MissionState {
  int version = kStateVersion;
  std::string request_key;         ///< seed, site, voxel, inject: a resume must match
  std::string phase = "stage1";    ///< stage1 | stage2 | model | done
  std::vector<Point2> tour;        ///< stage-1 views in tour order
  std::size_t views_planned = 0;   ///< by the planner (before unreachable ones were skipped)
  std::size_t next_tour = 0;       ///< index into tour of the next stage-1 view
  std::vector<ViewRecord> views;
  std::vector<PathRecord> paths;
  std::vector<AddedObstacle> obstacles;
  /// Stops at the map's own edge and the scan-to-map match that followed each
  /// (mission_steps.cpp): [{"view", "what", "inliers", "correction", "accepted", ...}].
  nlohmann::json relocalizations = nlohmann::json::array();
  /// Injected unmapped obstacles (block=N): [{"at": [x, y], "heading": rad}], part of
  /// the simulated scene, so a resume rebuilds the same scene.
  nlohmann::json injected = nlohmann::json::array();
  std::vector<std::int64_t> pending_registration;  ///< scans stored, not yet registered
  double distance_m = 0;
  double stage1_coverage = -1;  ///< of the stage-1 scans (at their final poses once delivered); -1 before
  std::string stop_reason;
  hw::SimState sim;
  FilterState filter;
  nlohmann::json times = nlohmann::json::object();   ///< seconds per stage (wall)
  nlohmann::json faults = nlohmann::json::object();  ///< counters

  void add_time(const std::string& stage, double seconds);
  void count_fault(const std::string& name, int n = 1);
};

nlohmann::json to_json(const MissionState& state);
/// BadInput naming the checkpoint when it is not a state this version can continue.
MissionState state_from_json(const nlohmann::json& j);

nlohmann::json view_json(const ViewRecord& v);
nlohmann::json path_json(const PathRecord& p);
nlohmann::json point_json(const Point2& p);
/// {"at": centre, "radius", "outline": [[x, y], ...], "what"[, "note"]}
nlohmann::json obstacle_json(const AddedObstacle& o);
/// A scan's pose as registered, else its initial (fused) estimate.
Pose final_pose(const ScanInfo& s);
double seconds_since(std::chrono::steady_clock::time_point t0);
/// {"translation_m", "rotation_deg"} of `estimate` against `truth`.
nlohmann::json pose_error_json(const Pose& truth, const Pose& estimate);

}  // namespace vantage::jobs::mission
