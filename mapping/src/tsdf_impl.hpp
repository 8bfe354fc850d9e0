#pragma once
// TsdfVolume's OpenVDB side, shared by the TSDF translation units (tsdf_volume.cpp,
// tsdf_integrate.cpp, tsdf_mesh.cpp). Two FloatGrids with the same topology: distance
// (metres, background +T: "far in front", inactive) and weight (background 0). A voxel
// is active in both exactly when it has been observed.
#include <openvdb/openvdb.h>

#include <memory>

#include "vantage/mapping/tsdf.hpp"

namespace vantage::mapping {

/// Integration scratch kept between calls (tsdf_integrate.cpp); never copied.
struct TsdfScratch;
struct TsdfScratchDeleter {
  void operator()(TsdfScratch* s) const noexcept;
};

struct TsdfVolume::Impl {
  openvdb::FloatGrid::Ptr distance;
  openvdb::FloatGrid::Ptr weight;
  std::unique_ptr<TsdfScratch, TsdfScratchDeleter> scratch;
};

/// Fixed-point scale of the per-call sums (tsdf.hpp, "deterministic"): weights and
/// weight * d / T are summed as integers in units of 2^-24.
inline constexpr double kFixedScale = 16777216.0;

/// One call's sums for an 8^3 block of voxels laid out as an OpenVDB FloatTree leaf
/// (bit n = the leaf's linear offset n).
struct TsdfBlock {
  openvdb::Coord origin;          // the leaf's origin (multiples of 8)
  std::int64_t w[512] = {};       // sum of weights, fixed point
  std::int64_t wd[512] = {};      // sum of weight * d / T, fixed point
};

/// Fills unseen voxels midway between seen ones (weight >= min_weight), `passes` times;
/// tsdf_fill.cpp says why and how. Both grids must have the same topology.
void fill_gaps(openvdb::FloatGrid& distance, openvdb::FloatGrid& weight, float min_weight, int passes);

/// The linear transform whose voxel centres are (index + 0.5) * voxel_size.
openvdb::math::Transform::Ptr tsdf_transform(double voxel_size);

}  // namespace vantage::mapping
