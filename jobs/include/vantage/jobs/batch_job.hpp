#pragma once
// vantage batch STORE -o OUTDIR (issue 16): a store of scans, from a robot, by hand or
// over several days, turned into one registered model, as a graph of engine jobs:
// Under mpirun the ICP steps are spread over the ranks (run_batch below).
//  1. "index" [io]: the store's scans, their boxes, initial poses and covariances; the
//     data's scale (registration/data_scale.hpp) unless the caller set the distances.
//  2. "preprocess" [cpu, parallel over scans, each read by its own read-only store
//     handle]: per scan its ICP levels (voxel downsampling, PCA normals, k-d trees); the
//     raw points are dropped once prepared, so no step holds every point of the store.
//  3. "pairs" [cpu]: every pair of scanners near each other whose boxes meet.
//  4. "pairwise ICP" [cpu, parallel over pairs]: point-to-plane ICP, each link with its
//     diagnostics (overlap, RMSE, inliers, information, converged or why not).
//  5. "pose graph" [cpu]: Ceres with robust losses, the initial poses as priors; links
//     that disagree with the priors are gated, a scan left alone or on an island gets
//     the submap try (registration/batch.hpp), then the graph is solved again.
//  6. "merge" [cpu]: the scans, streamed chunk by chunk at their final poses, into a
//     TSDF (the mesh, model.ply), a voxel-downsampled merged cloud (cloud.ply) and the
//     three-state voxel grid (voxels.vdb).
//  7. "report" [io]: batch.json and report.html (per link overlap, RMSE, inliers, flag,
//     worst first; per scan the pose change from its initial pose; the graph drawn over
//     the map when one is given), then every output moved into OUTDIR. Nothing is
//     written there when a step fails. The store itself is only read.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "vantage/engine/engine.hpp"
#include "vantage/registration/batch.hpp"
#include "vantage/registration/data_scale.hpp"

namespace vantage::jobs {

struct BatchRequest {
  std::string store_path;
  std::string out_dir;
  registration::BatchConfig config;
  /// Shrink every default distance (registration, mesh, cloud and grid voxels) to the
  /// scans' scale; the pair distance and prior sigma stay when the caller set them.
  bool scale_to_data = true;
  bool pair_distance_set = false, prior_sigma_set = false;
  double mesh_voxel = 0.1;   ///< metres, the TSDF's voxel (at street scale)
  double cloud_voxel = 0;    ///< metres, the merged cloud's voxel; 0: the mesh voxel
  double grid_voxel = 1.0;   ///< metres, voxels.vdb's voxel (at street scale)
  std::string map_path;      ///< optional: the site map the report draws the graph over
  std::string truth_path;    ///< optional: true poses (sim survey's JSON) for the pose errors
  /// Add to the last run in OUT_DIR (its batch.json): the links of pairs whose two scans it
  /// had, at the same initial poses, are kept; only pairs with a new scan are registered;
  /// the graph and the merge are done again. The same result as a full run (ICP is
  /// deterministic). Without a batch.json there, a full run. BadInput when the settings differ.
  bool incremental = false;
  void validate() const;     ///< BadInput naming the field
};

/// One link of the report: a pair (or a submap try) and what became of it.
struct BatchLink {
  std::size_t pair = 0;  ///< index into BatchResult::pairs
  /// "outlier" (an edge the robust loss overruled), "weak" (an edge with little overlap or
  /// a direction the geometry does not constrain), "good", "gated" (converged but far from
  /// the initial poses: dropped), or "failed" (no convergence; see the ICP status).
  std::string flag;
  double edge_error = 0;  ///< standard deviations at the solution (edges only)
  double sigma_m = 0;     ///< the link's own translation sigma from its information (edges only)
};

struct BatchScanResult {
  std::int64_t id = 0;
  std::string name;
  double change_m = 0, change_deg = 0;  ///< final pose against the initial one
  bool has_truth = false;
  double error_m = 0, error_deg = 0;    ///< final pose against the truth
};

struct BatchJobResult {
  int rank = 0, ranks = 1;        ///< this process among `mpirun -np N`'s; only rank 0 has the rest
  std::vector<std::int64_t> ids;  ///< scan ids, in the order of batch's per-scan vectors
  registration::DataScale scale;
  registration::BatchResult batch;
  std::vector<BatchLink> links;          ///< worst first
  std::size_t reused_links = 0;          ///< links kept from the last run (--incremental)
  std::vector<BatchScanResult> scans;    ///< as ids
  std::uint64_t points = 0;              ///< read from the store (twice: prepare and merge)
  std::size_t mesh_vertices = 0, mesh_triangles = 0, cloud_points = 0;
  std::uint64_t grid_occupied = 0, grid_empty = 0;
  std::map<std::string, std::string> outputs;  ///< name -> path in OUTDIR
  std::map<std::string, double> phase_s;       ///< wall seconds per step
  RunReport report;
};

/// This process among those `mpirun -np N vantage batch` started (rank 0 of 1 without MPI
/// or mpirun). The first call starts MPI: make it from the main thread, before run_batch.
struct BatchRanks {
  int rank = 0, size = 1;
};
BatchRanks batch_ranks();

/// Under mpirun (N > 1): every rank reads the store itself and prepares and registers its
/// share of the pairs (balanced by their points); the links are gathered in pair order and
/// rank 0 solves the graph, merges and writes, so the poses and outputs are the same on
/// any N. A rank that fails ends the job on every rank with an error naming it and the step.
/// BadInput (exit 2) for a missing or empty store, a scan without points, bad settings,
/// an unreadable map or truth file, or scans that give no surface; nothing is left in
/// OUTDIR then.
BatchJobResult run_batch(Engine& engine, const BatchRequest& request, const RunOptions& options = {});

}  // namespace vantage::jobs
