#pragma once
// The registration jobs (seed section 4.3 and the end of section 6).
// - align_files: two point files, pairwise ICP. Jobs: "read target" and "read source"
//   (io, in parallel), then "align" (cpu).
// - register_store: every scan of a store, batch (registration/batch.hpp). Jobs: "read
//   scans" (io), "prepare" (cpu: levels, normals, trees per scan), "pairwise ICP" (cpu:
//   every candidate pair in parallel), "pose graph" (cpu), "write poses" (io: one
//   transaction; the initial poses stay).
// - register_new_scans: incremental (registration/incremental.hpp), as the mission does
//   after every scan. One cpu job "incremental".
#include <cstdint>
#include <string>
#include <vector>

#include "vantage/engine/engine.hpp"
#include "vantage/registration/batch.hpp"
#include "vantage/registration/data_scale.hpp"
#include "vantage/registration/icp.hpp"
#include "vantage/registration/incremental.hpp"

namespace vantage::jobs {

struct AlignRequest {
  std::string source_path, target_path;  ///< PLY / PCD / XYZ
  Pose T_target_source_init = Pose::Identity();
  registration::IcpConfig config;
  /// Shrink config's distances to the clouds' scale first (registration/data_scale.hpp).
  bool scale_to_data = false;
};

struct AlignJobResult {
  registration::IcpResult icp;
  registration::DataScale scale;  ///< measured when scale_to_data, else factor 1
  std::size_t source_points = 0, target_points = 0;  ///< as read
  RunReport report;
};

/// BadInput naming the file when one cannot be read.
AlignJobResult align_files(Engine& engine, const AlignRequest& request, const RunOptions& options = {});

struct RegisterRequest {
  std::string store_path;
  registration::BatchConfig config;
  /// Shrink config's distances to the scans' scale first (registration/data_scale.hpp),
  /// except the pair distance and the prior sigma when the caller set them itself.
  bool scale_to_data = false;
  bool pair_distance_set = false, prior_sigma_set = false;
};

struct RegisterJobResult {
  std::vector<std::int64_t> ids;  ///< scan ids, in the order of batch's per-scan vectors
  registration::DataScale scale;  ///< measured when scale_to_data, else factor 1
  registration::BatchResult batch;
  RunReport report;
};

/// Registers every scan of the store from its initial pose (and covariance), then writes
/// each scan's outcome with ScanStore::set_registration in one transaction: registered
/// scans get their pose-graph pose, failed ones keep theirs. BadInput when the store is
/// missing or has no scans.
RegisterJobResult register_store(Engine& engine, const RegisterRequest& request, const RunOptions& options = {});

struct IncrementalRequest {
  std::string store_path;
  registration::IncrementalConfig config;
  bool scale_to_data = false;  ///< as RegisterRequest's
};

struct IncrementalJobResult {
  std::vector<std::int64_t> ids;  ///< the scans registered now, in id order
  std::vector<registration::IncrementalOutcome> outcomes;
  std::size_t already = 0;  ///< registered scans that formed the model first
  registration::DataScale scale;  ///< measured when scale_to_data, else factor 1
  RunReport report;
};

/// Registers, in id order, every scan of the store whose status is not `registered`
/// against the model of the registered ones (which enter it at their registered pose)
/// and of those registered before it now; writes each outcome as it is found
/// (set_registration: a failed scan keeps its pose, status failed).
IncrementalJobResult register_new_scans(Engine& engine, const IncrementalRequest& request,
                                        const RunOptions& options = {});

}  // namespace vantage::jobs
