#pragma once
// The registration jobs (seed section 4.3 and the end of section 6).
// - align_files: two point files, pairwise ICP. Jobs: "read target" and "read source"
//   (io, in parallel), then "align" (cpu).
// - register_store: every scan of a store, batch (registration/batch.hpp). Jobs: "read
//   scans" (io), "prepare" (cpu: levels, normals, trees per scan), "pairwise ICP" (cpu:
//   every candidate pair in parallel), "pose graph" (cpu), "write poses" (io: one
//   transaction; the initial poses stay).
#include <cstdint>
#include <string>
#include <vector>

#include "vantage/engine/engine.hpp"
#include "vantage/registration/batch.hpp"
#include "vantage/registration/icp.hpp"

namespace vantage::jobs {

struct AlignRequest {
  std::string source_path, target_path;  ///< PLY / PCD / XYZ
  Pose T_target_source_init = Pose::Identity();
  registration::IcpConfig config;
};

struct AlignJobResult {
  registration::IcpResult icp;
  std::size_t source_points = 0, target_points = 0;  ///< as read
  RunReport report;
};

/// BadInput naming the file when one cannot be read.
AlignJobResult align_files(Engine& engine, const AlignRequest& request, const RunOptions& options = {});

struct RegisterRequest {
  std::string store_path;
  registration::BatchConfig config;
};

struct RegisterJobResult {
  std::vector<std::int64_t> ids;  ///< scan ids, in the order of batch's per-scan vectors
  registration::BatchResult batch;
  RunReport report;
};

/// Registers every scan of the store from its initial pose (and covariance), then writes
/// each scan's outcome with ScanStore::set_registration in one transaction: registered
/// scans get their pose-graph pose, failed ones keep theirs. BadInput when the store is
/// missing or has no scans.
RegisterJobResult register_store(Engine& engine, const RegisterRequest& request, const RunOptions& options = {});

}  // namespace vantage::jobs
