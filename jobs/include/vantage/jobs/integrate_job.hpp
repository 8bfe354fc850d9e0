#pragma once
// The integrate job (seed section 5): the scans of a store into the three-state voxel
// grid, saved as a .vdb file. Incremental: the file's metadata "integrated_scans" lists
// the scan ids already in it, and only the others are integrated (each scan's rays
// once). Points go to the world frame by the registered pose, or the initial one.
// Jobs: "load" (io), one "integrate scan N" (cpu, parallel over points) per new scan,
// then "save" (io, temporary file renamed into place).
#include <cstdint>
#include <string>
#include <vector>

#include "vantage/engine/engine.hpp"
#include "vantage/jobs/scan_poses.hpp"
#include "vantage/mapping/integrate.hpp"
#include "vantage/mapping/voxel_grid.hpp"

namespace vantage::jobs {

struct IntegrateRequest {
  std::string store_path;
  std::string grid_path;    ///< .vdb; read first when it exists, then written
  double voxel_size = 1.0;  ///< metres; must match an existing grid file's
  double max_range = 0;     ///< metres; 0 = unlimited
};

struct IntegrateResult {
  std::vector<std::int64_t> integrated;  ///< scan ids integrated now
  std::size_t already = 0;               ///< scans that were in the grid before
  std::uint64_t points = 0;
  std::uint64_t empty = 0, occupied = 0;  ///< voxel counts after the run
  RunReport report;
};

IntegrateResult integrate(Engine& engine, const IntegrateRequest& request, const RunOptions& options = {});

/// Integrates every scan of `store_path` into `grid` (those not listed in its
/// "integrated_scans" metadata), updating the list; progress in points through `ctx`.
/// Returns the scan ids integrated. Scans go where pose_of(scan, poses) puts them.
std::vector<std::int64_t> integrate_store(mapping::VoxelGrid& grid, const std::string& store_path,
                                          const mapping::IntegrateConfig& config, JobContext* ctx,
                                          std::uint64_t* points = nullptr, const ScanPoses* poses = nullptr);

/// World-frame positions of the store's scanners (registered pose, else initial).
std::vector<Eigen::Vector3d> scan_positions(const std::string& store_path);

}  // namespace vantage::jobs
