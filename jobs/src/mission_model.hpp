#pragma once
// The mission's models of what has been acquired: each stored scan is registered against
// the scans before it, integrated into the three-state voxel grid (stage 2 decides from
// it) and into the truth's facade coverage (the simulator knows the true facades).
#include <memory>
#include <optional>

#include "mission_context.hpp"
#include "vantage/hw/facade_coverage.hpp"
#include "vantage/planning/nbv.hpp"

namespace vantage::jobs::mission {

/// What registering and integrating one scan gave (applied to the state by the caller,
/// on the mission's thread: the job that computes it runs while the robot drives).
struct ScanOutcome {
  std::int64_t scan_id = 0;
  RegistrationQuality quality;
  std::optional<Pose> registered;  ///< T_world_scan when registration succeeded
  PoseCovariance covariance = PoseCovariance::Identity();  ///< of the registered pose
  Pose truth = Pose::Identity();
  Pose initial = Pose::Identity();
  double coverage_after = 0;
  std::int64_t surface_after = -1;  ///< seen facade after it (ModelBuilder: occupied voxels near the map's walls)
};

/// One stage-2 decision (seed section 5).
struct NbvChoice {
  planning::NbvResult nbv;
  std::string figure;  ///< relative to the output folder, when written
  double time_s = 0;
  double tally_s = 0;  ///< of time_s: the tally and the scores (the rest: volume, targets, candidates, figure)
};

class ModelBuilder {
 public:
  /// On a resume, rebuilds the models from the scans already processed in the store.
  explicit ModelBuilder(Context& ctx);
  ~ModelBuilder();

  /// Registers scan `id` against the model, records the outcome in the store and
  /// integrates the scan (registered pose, else the initial one). Thread: a cpu job;
  /// uses the store, the models, the simulator's recorded truth (read-only).
  ScanOutcome process(std::int64_t id);
  /// The simulator's true pose of scan `id` (for the quality figures only).
  void record_truth(std::int64_t id, const Pose& T_world_scan);
  std::optional<Pose> truth(std::int64_t id) const;
  /// Rebuilds the voxel grid, the facade coverage and the merged cloud from these scans
  /// (scanner frame) at these poses, in order (after the final pose graph), and the
  /// coverage the same scans give at their true poses. Returns the coverage after each scan.
  std::vector<double> rebuild(const std::vector<std::int64_t>& ids, const std::vector<const PointCloud*>& clouds,
               const std::vector<Pose>& poses);
  /// The next-best view from the voxel grid, from the robot's position; writes the
  /// seed's Fig. 14 as nbv/step-NN.png.
  NbvChoice next_best_view(const Point2& from, int step);

  double coverage() const;
  /// Coverage of the scans at their true poses (what registration errors cost); after rebuild().
  std::optional<double> coverage_at_truth() const;
  /// The registered scans merged in the world frame, one point per 8 cm cell.
  const PointCloud& merged_cloud() const;
  const hw::FacadeCoverage& facade_coverage() const;
  mapping::VoxelGrid& voxels();
  /// Scanner positions of the scans integrated so far (world).
  const std::vector<Eigen::Vector3d>& scan_positions() const;
  /// The minimum gain of stage 2 in frontier voxels.
  std::int64_t min_gain() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vantage::jobs::mission
