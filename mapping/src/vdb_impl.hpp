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

inline openvdb::Coord to_coord(const Index3& i) { return openvdb::Coord(i.x(), i.y(), i.z()); }

}  // namespace vantage::mapping
