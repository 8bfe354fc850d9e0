#pragma once
// The mission's state between steps: what summary.json reports and what the checkpoint
// in the store holds (the checkpoint is this state as JSON, written in the same
// transaction as the scan of the step, so the two never disagree).
//
// Numbers that are not finite. JSON has no NaN or infinity: a non-finite double, in a
// field of these structs or inside one of their JSON members, is written as null (what
// nlohmann's dump() does), and a null read where the format has a number reads back as
// NaN; an infinity therefore comes back as NaN (no field gives the sign of an infinity
// a meaning: the "not yet" sentinels are -1 or null). The JSON members whose layout the
// mission writes (a view's region, registration, pose_error[_initial], nbv, link; injected;
// times) read back with NaN in place of such nulls too, so a state read back equals the
// one written, NaN for NaN (the filter's `extra` is the filter's own: Localizer::load
// reads it by the same convention). Fields that may be absent or null:
// a view's skip_reason, scan_id (0: no scan) and its JSON members (null: none, e.g. no
// region on a map without regions, no registration yet, a failed registration's
// pose_error); an obstacle's note. Anything else missing, or of the wrong type, is a
// BadInput "mission checkpoint is damaged: views[3].target is missing" naming the key.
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
  double coverage_after = 0;  ///< the simulator's truth: for reports, never for decisions
  /// The robot's seen facade after this scan (occupied voxels near the map's walls, the
  /// stall rule's measure); -1 before it is processed (or in a checkpoint older than the
  /// field).
  std::int64_t surface_after = -1;
  nlohmann::json nbv;  ///< stage 2: gain, score, frontier, candidates, figure, time_s
  /// The scan's own returns at body height matched to the map's walls before its pose
  /// was taken: returns, inliers, rmse_m, correction [dx, dy, dheading], strong,
  /// accepted; null when nothing was matched.
  nlohmann::json map_match;
  /// A stage-2 link view (mission_link.hpp): {"scan", "to", "apart_m"}; null otherwise.
  nlohmann::json link;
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
  std::string config;              ///< MissionConfig::to_json_text(): a resume must match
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
  /// Scans the robot's registration did not place, as stage 2 judged them
  /// (mission_link.hpp): [{"scan", "pairs", "accepted", "note", "link": null or
  /// {"scan", "to", "apart_m", "target"}}].
  nlohmann::json lone_scans = nlohmann::json::array();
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
/// BadInput naming the checkpoint when it is not a state this version can continue:
/// another version (the message names it), a missing key or a wrong type (the message
/// names its path, e.g. "views[3].target").
MissionState state_from_json(const nlohmann::json& j);
/// The checkpoint's stored text to a state: depth-limited JSON (json_limits.hpp), then
/// state_from_json(); BadInput naming the store otherwise.
MissionState state_from_text(const std::string& text, const std::string& store_path);
/// A JSON checkpoint other than the state ("mission_model", ...), parsed the same way;
/// BadInput naming the store and the key.
nlohmann::json checkpoint_json(const std::string& text, const std::string& store_path, const std::string& key);

/// The number `key` of a JSON member of the state (a view's pose_error, registration,
/// ...), NaN when `j` is not an object, or the member is missing, null or not a number:
/// for the readers that summarize the state (summary.json).
double number_in(const nlohmann::json& j, const char* key);

/// A value of a checkpoint with the path that names it in errors ("views[3].target"),
/// for the readers of the checkpoint (this file's and the filter's, mission_localize).
/// Every accessor throws BadInput "mission checkpoint is damaged: PATH ..." when the
/// value is missing or of another type. Not thread-safe to share; cheap to copy.
class CheckpointValue {
 public:
  CheckpointValue(const nlohmann::json& j, std::string path) : j_(&j), path_(std::move(path)) {}
  const nlohmann::json& json() const { return *j_; }
  const std::string& path() const { return path_; }
  /// The member `key` of an object; BadInput when it is missing.
  CheckpointValue operator[](const char* key) const;
  /// Element `i` of an array; BadInput when there are fewer.
  CheckpointValue operator[](std::size_t i) const;
  /// Whether the member `key` is there and not null.
  bool has(const char* key) const;
  /// The elements of an array (BadInput for anything else).
  std::vector<CheckpointValue> elements() const;
  /// A number; null reads as NaN (the convention above).
  double number() const;
  std::int64_t integer(std::int64_t min, std::int64_t max) const;
  std::uint64_t count() const;  ///< a non-negative integer
  std::string string() const;
  bool boolean() const;
  Point2 point() const;  ///< [x, y]
  std::vector<Point2> points() const;
  void require_object() const;
  void require_array() const;
  [[noreturn]] void damaged(const std::string& what) const;

 private:
  const nlohmann::json* j_;
  std::string path_;
};

nlohmann::json view_json(const ViewRecord& v);
nlohmann::json path_json(const PathRecord& p);
nlohmann::json point_json(const Point2& p);
/// {"at": centre, "radius", "outline": [[x, y], ...], "what"[, "note"]}
nlohmann::json obstacle_json(const AddedObstacle& o);
/// A scan's pose as registered, else its initial (fused) estimate.
Pose final_pose(const ScanInfo& s);
/// A view whose scan's pose was taken after a strong match of its own returns to the
/// map's walls that the pose filter accepted (mission_steps.cpp, fix_on_map).
bool registered_to_map(const ViewRecord& v);
/// The view that took scan `id`, or null.
ViewRecord* view_of_scan(MissionState& state, std::int64_t id);
double seconds_since(std::chrono::steady_clock::time_point t0);
/// {"translation_m", "rotation_deg"} of `estimate` against `truth`.
nlohmann::json pose_error_json(const Pose& truth, const Pose& estimate);

}  // namespace vantage::jobs::mission
