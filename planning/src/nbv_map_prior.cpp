// The map prior of the next-best-view decision (nbv.hpp, assume_open_air).
#include <algorithm>
#include <cmath>

#include "vantage/planning/nbv.hpp"
#include "vantage/storage/polygon2.hpp"

namespace vantage::planning {

using mapping::VoxelState;

std::optional<double> mapped_height_at(const MapFeature& f, const Point2& p) {
  if (f.parts.empty()) return f.height;
  std::optional<double> tallest, lowest;
  bool inside = false, unknown = false;
  for (const FootprintPart& part : f.parts) {
    unknown = unknown || !part.height;
    if (part.height) lowest = std::min(lowest.value_or(*part.height), *part.height);
    if (!in_polygon(part.polygon, p)) continue;
    if (!part.height) return std::nullopt;
    inside = true;
    tallest = std::max(tallest.value_or(*part.height), *part.height);
  }
  if (inside) return tallest;
  return unknown ? std::nullopt : lowest;  // a part of unknown height may be the lowest
}

void assume_open_air(DenseVolume& volume, const SiteMap& map) {
  const double vs = volume.voxel_size;
  const Index3& o = volume.origin;
  const int nx = volume.dims.x(), ny = volume.dims.y(), nz = volume.dims.z();
  // Per column: the height (voxel index, exclusive) below which it is solid by the map;
  // 0 outside every footprint.
  std::vector<int> solid_to(static_cast<std::size_t>(nx) * ny, 0);
  for (const MapFeature& f : map.features) {
    if ((f.kind != FeatureKind::building && f.kind != FeatureKind::obstacle) || f.polygon.outer.empty()) continue;
    Point2 lo = f.polygon.outer.front(), hi = lo;
    for (const Point2& p : f.polygon.outer) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    for (int y = std::max(0, static_cast<int>(std::floor(lo.y() / vs)) - o.y());
         y <= std::min(ny - 1, static_cast<int>(std::floor(hi.y() / vs)) - o.y()); ++y)
      for (int x = std::max(0, static_cast<int>(std::floor(lo.x() / vs)) - o.x());
           x <= std::min(nx - 1, static_cast<int>(std::floor(hi.x() / vs)) - o.x()); ++x) {
        const Point2 c((x + o.x() + 0.5) * vs, (y + o.y() + 0.5) * vs);
        int& s = solid_to[static_cast<std::size_t>(y) * nx + x];
        if (!in_polygon(f.polygon, c)) continue;
        const std::optional<double> h = mapped_height_at(f, c);
        const int top = h ? static_cast<int>(std::ceil(*h / vs)) + 1 : nz + o.z();
        s = std::max(s, top - o.z());
      }
  }
  // The layer that holds z = 0 is the ground where unseen outside the footprints: not
  // a target (the facade is), and it bounds the air from below.
  const int ground = -o.z();
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      const int solid = solid_to[static_cast<std::size_t>(y) * nx + x];
      for (int z = std::max({0, ground, solid}); z < nz; ++z) {
        const Index3 ijk = o + Index3(x, y, z);
        if (volume.at(ijk) != VoxelState::unseen) continue;
        volume.set(ijk, z == ground && solid == 0 ? VoxelState::occupied : VoxelState::empty);
      }
    }
}

}  // namespace vantage::planning
