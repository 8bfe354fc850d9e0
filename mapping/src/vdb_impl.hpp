#pragma once
// VoxelGrid's OpenVDB side, shared by the few translation units that include OpenVDB
// (voxel_grid.cpp, integrate.cpp). Values: 0 unseen (background, inactive), 1 seen-empty,
// 2 seen-occupied (active).
#include <openvdb/openvdb.h>

#include <map>
#include <string>

#include "vantage/mapping/voxel_grid.hpp"

namespace vantage::mapping {

struct VoxelGrid::Impl {
  openvdb::Int32Grid::Ptr grid = openvdb::Int32Grid::create(0);
  std::map<std::string, std::string> meta;
};

/// dst = max(dst, src) voxel by voxel; touches only src's active leaves.
void merge_max(openvdb::Int32Tree& dst, const openvdb::Int32Tree& src);

using Accessor = openvdb::tree::ValueAccessor<openvdb::Int32Tree>;
using ConstAccessor = openvdb::tree::ValueAccessor<const openvdb::Int32Tree>;

/// Voxel index i is stored at tree coordinate i + kIndexOffset on every axis (saved
/// files say so in their transform and in "index_offset" metadata). Why: OpenVDB's root
/// children span 4096^3 voxels at multiples of 4096, so a site around the world origin
/// (a scanner-centred scan, a map in a centred local frame) would straddle up to eight
/// of them, each a 32^3 node of 256 KiB that a fresh grid must initialise: an
/// integration's largest fixed cost. Offset by half a child, sites within 2048 voxels
/// of the origin need one. (OctoMap centres its key space the same way.) A multiple of
/// 8, so 8^3 blocks of indices are leaves of the tree.
inline constexpr int kIndexOffset = 2048;
inline openvdb::Coord to_coord(const Index3& i) {
  return openvdb::Coord(i.x() + kIndexOffset, i.y() + kIndexOffset, i.z() + kIndexOffset);
}
inline openvdb::Coord to_coord(const openvdb::Coord& index) { return index.offsetBy(kIndexOffset); }
inline Index3 from_coord(const openvdb::Coord& c) {
  return {c.x() - kIndexOffset, c.y() - kIndexOffset, c.z() - kIndexOffset};
}

}  // namespace vantage::mapping
