// Gap filling before meshing (tsdf_mesh.cpp). Where a scan's rays are sparser than the
// voxels (far from the scanner: 0.2 degree steps are 10 cm apart at 30 m), the voxels
// between two rays are never crossed, and a cell with an unseen corner makes no surface:
// the mesh would be a lace of holes. A voxel that is unseen but lies midway between two
// seen ones (any of the 13 opposite pairs of its 3x3x3 neighbourhood) takes the mean of
// their distances and weights, averaged over all such pairs: exact for a distance field
// that is linear across the gap (a plane), and it never grows the seen region's outer
// boundary (a pair must straddle the voxel), so no new false surface appears where the
// band ends. Each pass reads the previous pass's grids only: deterministic, parallel.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <vector>

#include "tsdf_impl.hpp"

namespace vantage::mapping {

void fill_gaps(openvdb::FloatGrid& distance, openvdb::FloatGrid& weight, float min_weight, int passes) {
  using Leaf = openvdb::FloatTree::LeafNodeType;
  // The 13 offsets o whose pairs (o, -o) span the 3x3x3 neighbourhood.
  std::vector<openvdb::Coord> pairs;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if (dz > 0 || (dz == 0 && (dy > 0 || (dy == 0 && dx > 0)))) pairs.emplace_back(dx, dy, dz);
  struct Fill {
    openvdb::Index n;
    float d, w;
  };
  for (int pass = 0; pass < passes; ++pass) {
    std::vector<Leaf*> wleaves;
    weight.tree().getNodes(wleaves);
    std::vector<std::vector<Fill>> fills(wleaves.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, wleaves.size(), 8), [&](const tbb::blocked_range<std::size_t>& r) {
      openvdb::FloatGrid::ConstAccessor wa = weight.getConstAccessor(), da = distance.getConstAccessor();
      for (std::size_t k = r.begin(); k != r.end(); ++k) {
        const Leaf& leaf = *wleaves[k];
        for (auto it = leaf.cbeginValueOff(); it; ++it) {
          const openvdb::Coord c = it.getCoord();
          double sd = 0, sw = 0;
          int count = 0;
          for (const openvdb::Coord& o : pairs) {
            float w1 = 0, w2 = 0;
            if (!wa.probeValue(c + o, w1) || !(w1 > 0 && w1 >= min_weight)) continue;
            if (!wa.probeValue(c - o, w2) || !(w2 > 0 && w2 >= min_weight)) continue;
            sd += 0.5 * (double(da.getValue(c + o)) + da.getValue(c - o));
            sw += 0.5 * (double(w1) + w2);
            ++count;
          }
          if (count > 0) fills[k].push_back({it.pos(), float(sd / count), float(sw / count)});
        }
      }
    });
    std::size_t total = 0;
    for (const auto& f : fills) total += f.size();
    if (total == 0) break;
    // Each leaf's fills touch that leaf only; the distance tree has the same leaves.
    std::vector<Leaf*> dleaves(wleaves.size());
    {
      openvdb::FloatGrid::Accessor acc = distance.getAccessor();
      for (std::size_t k = 0; k < wleaves.size(); ++k) dleaves[k] = acc.touchLeaf(wleaves[k]->origin());
    }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, wleaves.size(), 8), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t k = r.begin(); k != r.end(); ++k)
        for (const Fill& f : fills[k]) {
          wleaves[k]->setValueOn(f.n, f.w);
          dleaves[k]->setValueOn(f.n, f.d);
        }
    });
  }
}

}  // namespace vantage::mapping
