#pragma once
// vantage sim survey: a large scan store to reconstruct (issue 16), scanned by the
// simulator from many positions without driving, as a surveyor with a tripod scanner
// would: positions on a grid over the site's free space (or given), each scan stored
// with the initial pose a field crew has. The jobs: "load site" [io], "build scene"
// [cpu], "scan" [cpu: one scan after the other, each ray-cast in parallel; each stored
// in its own transaction], "finish" [io: the truth file, then the store renamed into
// place]. A failed or cancelled survey leaves no store behind.
//
// The error model: the scanner stands at the planned position moved by a placement error
// (Gaussian, placement_sigma per axis), turned to a random heading, level on the scene's
// ground (tilted with it). The stored estimate is what the crew knows there: the
// simulated GPS fix (its own sigma) when there is one, else the planned position with
// placement_sigma; the simulated compass's heading, with a sigma of at least
// heading_sigma; the ground under it at the
// fix's height (else z = 0) within z_sigma, and level within tilt_sigma
// (localization::scan_pose, with the mission's sigmas).
// The true poses go to a JSON file beside the store, for evaluation only.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vantage/engine/engine.hpp"
#include "vantage/hw/sensors.hpp"
#include "vantage/storage/pose.hpp"
#include "vantage/storage/site_map.hpp"

namespace vantage::jobs {

struct SurveyRequest {
  std::string site_path;   ///< as `vantage mission SITE` takes it
  std::string store_path;  ///< must not exist yet
  std::string truth_path;  ///< empty: store_path + ".truth.json"
  double spacing = 10;     ///< metres between grid positions
  /// Positions instead of the grid: a Point FeatureCollection in the map's CRS (what
  /// `vantage plan-views` writes). Empty: the grid.
  std::string views_path;
  std::uint64_t seed = 1;  ///< noise of scans, GPS and compass, placement and headings
  std::optional<std::uint64_t> scene_seed;  ///< of the generated scene; unset: scene.json's
  double clearance = 0.5;        ///< metres from every building and obstacle
  double placement_sigma = 0.3;  ///< metres, per horizontal axis
  double z_sigma = 0.3;          ///< metres
  double tilt_sigma = 1e-3;      ///< radians, roll and pitch (the scanner is levelled)
  /// Radians: the stored heading sigma is at least this. The compass's own sigma (1 deg)
  /// leaves out its bias near steel and concrete (up to 10 deg at a facade, hw's
  /// CompassModel), which a crew knows to allow for: stated lower, the registration's
  /// prior gate would turn good links away.
  double heading_sigma = 0.08726646259971647;  // 5 deg
  std::size_t max_scans = 5000;  ///< a grid finer than this is refused (BadInput)
  hw::ScanSettings scan;
  void validate() const;  ///< BadInput naming the field
};

struct SurveyScan {
  std::int64_t id = 0;
  Point2 planned = Point2::Zero();
  Pose T_world_scan_true = Pose::Identity();
  Pose T_world_scan_initial = Pose::Identity();
  bool gps_fix = false;
  std::size_t points = 0;
};

struct SurveyResult {
  std::vector<SurveyScan> scans;
  std::size_t positions_planned = 0;  ///< grid points (or given positions) before the free test
  std::size_t points = 0;
  std::string truth_path;
  RunReport report;
};

/// BadInput naming the file or field: a store already there, no free position, a given
/// position inside a building or outside the site, too many positions.
SurveyResult run_survey(Engine& engine, const SurveyRequest& request, const RunOptions& options = {});

}  // namespace vantage::jobs
