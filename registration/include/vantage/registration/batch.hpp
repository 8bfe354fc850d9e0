#pragma once
// Batch registration of many scans (seed section 4.3, end of section 6): candidate
// pairs from the initial poses (scanners near each other whose world-frame boxes
// meet), point-to-plane ICP per pair from the relative initial pose, and a pose graph
// over all scans with the accepted pairs as edges and the initial poses as priors.
// A pair that fails ICP (too little overlap, no convergence) adds no edge; a scan left
// without any edge keeps its initial pose and is reported as failed.
//
// The stages are separate functions so that a caller (jobs/register_job) can run each
// as an engine job with progress; register_batch() runs them all. Parallel loops run
// in the caller's TBB arena; results are identical at any thread count.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "vantage/registration/icp.hpp"
#include "vantage/registration/pose_graph.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage::registration {

struct ScanInput {
  std::int64_t id = 0;
  PointCloud points;                        ///< scanner frame
  Pose T_world_scan = Pose::Identity();     ///< initial estimate
  std::optional<PoseCovariance> covariance{};  ///< of the estimate; none: the graph's default
  bool fixed = false;                       ///< hold this scan's pose (defines the world frame)
};

/// A stored scan as a batch input: its points, initial pose and covariance.
ScanInput scan_input(const ScanStore& store, const ScanInfo& info);

struct BatchConfig {
  IcpConfig icp;
  PoseGraphConfig graph;
  double max_pair_distance = 40;  ///< metres between scanner positions of a candidate pair
  int max_neighbors = 6;          ///< candidate partners per scan, nearest first
  /// A pair whose ICP result disagrees with the two scans' initial poses by more than
  /// this squared Mahalanobis distance (both estimates' covariances, the target's
  /// rotation carried over the lever arm to the source) adds no edge: ICP converged
  /// into a wrong minimum (repeated facades, too little overlap) more often than the
  /// robot's estimate is that far off. 22.46 is chi-square's 99.9 % quantile for 6
  /// degrees of freedom; 0 turns the gate off.
  double prior_gate = 22.46;
  /// A scan that no pair registered (a side street, the end of a lane: each partner sees
  /// too little of what it sees) gets one more try against a submap, the union of its
  /// `submap_neighbors` nearest registered scans within twice `max_pair_distance` at the graph's
  /// poses, in the nearest one's frame: scan-to-model registration, as the robot does while
  /// it drives. A match that passes the prior gate becomes an edge to that nearest scan and
  /// the graph is solved again. The same try is made for each scan that its pairs join
  /// only to an island, a group of scans with no edge to the main group (the one holding a
  /// fixed scan, else the largest): an island is held in place by its priors alone, and one
  /// wrong pair inside it moves it all (two stage-1 scans of the quad, seed 4, 0.3 m off in
  /// height). Its members are then registered against the main group only. 0 turns the
  /// pass off.
  int submap_neighbors = 8;
  /// Names the bad field; throws a BadInput Error.
  void validate() const;
};

using ScanPair = std::pair<std::size_t, std::size_t>;  ///< (target, source) indices, target < source

struct PairResult {
  std::size_t target = 0, source = 0;  ///< indices into the scans
  IcpResult icp;                       ///< T_target_source and its statistics
  /// 0 for a pair of scans; else the source was registered against a submap of this many
  /// scans, `target` the nearest of them and the submap in its frame.
  std::size_t submap_scans = 0;
};

struct BatchResult {
  bool ok = false;                           ///< the pose graph was solved
  std::vector<Pose> T_world_scan;            ///< per scan: registered, or initial when failed
  std::vector<RegistrationQuality> quality;  ///< per scan (status registered or failed)
  std::vector<PairResult> pairs;             ///< every candidate pair tried
  std::size_t edges = 0;                     ///< pairs accepted into the graph
  std::size_t rejected_by_priors = 0;        ///< converged pairs the prior gate turned away
  /// Per pair (as `pairs`): its index among the graph's edges (graph.edge_error,
  /// graph.edge_outlier), or -1 when it is no edge (ICP did not converge, or it was gated).
  std::vector<int> pair_edge;
  std::vector<bool> pair_gated;              ///< per pair: converged, turned away by the prior gate
  /// Per scan, its group over the accepted edges: 0 the main group (the one holding a fixed
  /// scan, else the largest, the first of equals), 1, 2, ... the islands, -1 no edge.
  std::vector<int> group;
  PoseGraphResult graph;
  std::string message;
  double time_s = 0;
};

/// Candidate pairs: for each scan its nearest `max_neighbors` scanners within
/// `max_pair_distance` whose world boxes (bbox in the scanner frame, moved by the pose)
/// intersect; each pair once, as (lower index, higher index), in index order.
std::vector<ScanPair> candidate_pairs(const std::vector<Pose>& T_world_scan, const std::vector<BoundingBox>& bbox,
                                      const BatchConfig& config);

/// Levels, normals and trees of every scan (scanner frame), in parallel.
std::vector<PreparedCloud> prepare_scans(const std::vector<ScanInput>& scans, const IcpConfig& config);

/// ICP of every pair (in parallel) from T_world_target^-1 T_world_source of the initial
/// poses. `done` (optional) is called once per finished pair, from any thread.
std::vector<PairResult> register_pairs(const std::vector<PreparedCloud>& prepared, const std::vector<Pose>& T_world_scan,
                                       const std::vector<ScanPair>& pairs, const IcpConfig& config,
                                       const std::function<void()>& done = {});

/// The scans the submap pass tries after `solved`: those it left unregistered or on an
/// island; none when the graph was not solved or the pass is off (submap_neighbors 0).
std::vector<std::size_t> submap_candidates(const BatchResult& solved, const BatchConfig& config);

/// The submap pass (BatchConfig::submap_neighbors) for every scan `solved` left failed or
/// on an island: one ICP per such scan, in parallel, from its initial pose relative to the
/// nearest registered scan's graph pose (of the main group, for an island's scan). Returns the tries (PairResult::submap_scans > 0), to be
/// appended to the pairs and solved again. `prepared` as from prepare_scans.
std::vector<PairResult> register_to_submaps(const std::vector<ScanInput>& scans, const std::vector<PreparedCloud>& prepared,
                                            const BatchResult& solved, const BatchConfig& config,
                                            const std::function<void()>& done = {});

/// The pose graph over the scans with the converged pairs as edges, and each scan's
/// quality. `scans` provides ids, poses, covariances and `fixed` (points are not used).
BatchResult solve_batch(const std::vector<ScanInput>& scans, std::vector<PairResult> pairs, const BatchConfig& config);

/// The pose-graph step of every batch: solve_batch, then register_to_submaps for the
/// scans it leaves failed or on an island and, when there were any, solve_batch again
/// with those tries added. `done` as register_to_submaps'.
BatchResult solve_with_submaps(const std::vector<ScanInput>& scans, const std::vector<PreparedCloud>& prepared,
                               std::vector<PairResult> pairs, const BatchConfig& config,
                               const std::function<void()>& done = {});

/// All stages: candidate_pairs, prepare_scans, register_pairs, solve_with_submaps.
BatchResult register_batch(const std::vector<ScanInput>& scans, const BatchConfig& config = {});

}  // namespace vantage::registration
