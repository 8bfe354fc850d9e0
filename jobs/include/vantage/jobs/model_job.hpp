#pragma once
// The model job (seed, end of section 6; issue 7 "Model"): every scan of a store merged
// into a truncated signed-distance field (Curless & Levoy 1996, mapping/tsdf.hpp), its
// zero set meshed and written as a binary PLY, and optionally a merged, voxel-
// downsampled point cloud of all scans (PLY or PCD). Points go to the world frame by
// each scan's registered pose, or its initial pose when it has none.
// Jobs: "integrate scans" (cpu: streams each scan chunk by chunk into the volume,
// parallel over points), then "mesh" (cpu) and "write" (io, temporary files renamed
// into place; nothing is written when anything fails).
#include <cstdint>
#include <string>

#include "vantage/engine/engine.hpp"
#include "vantage/jobs/scan_poses.hpp"
#include "vantage/mapping/tsdf.hpp"

namespace vantage::jobs {

struct ModelRequest {
  std::string store_path;
  std::string mesh_path;    ///< .ply (binary little endian)
  std::string points_path;  ///< optional merged cloud: .ply or .pcd; empty = none
  double points_voxel = 0;  ///< metres; 0 = the TSDF's voxel size
  mapping::TsdfConfig tsdf;
  mapping::MeshConfig mesh;
};

struct ModelResult {
  std::size_t scans = 0;
  std::uint64_t points_in = 0;      ///< points read from the store
  std::uint64_t voxels = 0;         ///< observed TSDF voxels
  std::size_t vertices = 0, triangles = 0;
  std::size_t points_out = 0;       ///< points of the merged cloud (0 without one)
  double area = 0;                  ///< mesh area, square metres
  RunReport report;
};

/// BadInput (exit 2) for a missing or empty store, bad settings, an output that cannot
/// be written or a store whose scans give no surface; nothing is left behind.
ModelResult build_model(Engine& engine, const ModelRequest& request, const RunOptions& options = {});

/// Integrates every scan of `store_path` into `volume` (and `merged`, when given),
/// streaming chunk by chunk; progress in points through `ctx`. Returns the points read.
/// Scans go where pose_of(scan, poses) puts them.
std::uint64_t integrate_store_tsdf(mapping::TsdfVolume& volume, const std::string& store_path, JobContext* ctx,
                                   mapping::VoxelDownsampler* merged = nullptr, const ScanPoses* poses = nullptr);

}  // namespace vantage::jobs
