// The TSDF's zero isosurface as a mesh (tsdf.hpp): OpenVDB's volumeToMesh, then only
// the polygons in well-observed cells are kept.
//
// Why the filter: unobserved voxels hold the background +T, so the back of every band
// (observed -T next to unobserved +T) is a sign change too, which volumeToMesh would
// turn into a false surface behind every wall. Curless & Levoy (1996, section 4) mesh
// only between observed samples; here a polygon stays when every one of its vertices
// lies in a cell whose 8 corner voxels have weight >= MeshConfig::min_weight, which
// removes those false surfaces and carves low-confidence regions. Gaps between sparse
// rays are filled first (tsdf_fill.cpp, MeshConfig::fill_passes).
#include <openvdb/tools/VolumeToMesh.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "tsdf_impl.hpp"

namespace vantage::mapping {

Mesh TsdfVolume::extract_mesh(const MeshConfig& config) const {
  config.validate();
  const float min_w = static_cast<float>(config.min_weight);
  openvdb::FloatGrid::ConstPtr distance = impl_->distance, weight = impl_->weight;
  if (config.fill_passes > 0) {  // on copies: the volume keeps measurements only
    openvdb::FloatGrid::Ptr d = impl_->distance->deepCopy(), w = impl_->weight->deepCopy();
    fill_gaps(*d, *w, min_w, config.fill_passes);
    distance = d;
    weight = w;
  }
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(*distance, points, triangles, quads, 0.0, config.adaptivity, true);

  // A vertex is good when the cell it lies in (index space: voxel centres at integers)
  // has all 8 corners observed with enough weight.
  const double inv = 1.0 / config_.voxel_size;
  std::vector<std::uint8_t> good(points.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 1024),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      openvdb::FloatGrid::ConstAccessor acc = weight->getConstAccessor();
                      for (std::size_t i = r.begin(); i != r.end(); ++i) {
                        int c[3];
                        for (int k = 0; k < 3; ++k) c[k] = static_cast<int>(std::floor(points[i][k] * inv - 0.5));
                        bool ok = true;
                        for (int corner = 0; corner < 8 && ok; ++corner) {
                          const openvdb::Coord ijk(c[0] + (corner & 1), c[1] + ((corner >> 1) & 1),
                                                   c[2] + ((corner >> 2) & 1));
                          float w = 0;
                          ok = acc.probeValue(ijk, w) && w > 0 && w >= min_w;
                        }
                        good[i] = ok;
                      }
                    });

  // Triangles of the kept polygons, in volumeToMesh's orientation: the right-hand
  // normal points to positive distances, the free space the scanner saw.
  Mesh mesh;
  std::vector<std::int32_t> remap(points.size(), -1);
  auto use = [&](unsigned v) {
    if (remap[v] < 0) {
      remap[v] = static_cast<std::int32_t>(mesh.vertices.size());
      mesh.vertices.emplace_back(points[v].x(), points[v].y(), points[v].z());
    }
    return remap[v];
  };
  auto add = [&](unsigned a, unsigned b, unsigned c) { mesh.triangles.emplace_back(use(a), use(b), use(c)); };
  for (const openvdb::Vec4I& q : quads) {
    if (!(good[q[0]] && good[q[1]] && good[q[2]] && good[q[3]])) continue;
    // Split along the shorter diagonal (better-shaped triangles).
    if ((points[q[0]] - points[q[2]]).lengthSqr() <= (points[q[1]] - points[q[3]]).lengthSqr()) {
      add(q[0], q[1], q[2]);
      add(q[0], q[2], q[3]);
    } else {
      add(q[0], q[1], q[3]);
      add(q[1], q[2], q[3]);
    }
  }
  for (const openvdb::Vec3I& t : triangles)
    if (good[t[0]] && good[t[1]] && good[t[2]]) add(t[0], t[1], t[2]);
  return mesh;
}

}  // namespace vantage::mapping
