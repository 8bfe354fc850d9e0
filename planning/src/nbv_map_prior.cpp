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

namespace {

/// Calls fn(x, y, centre) for each column (volume-relative x, y) of `v` whose cell lies
/// in the bounding box of `ring` grown by `pad` cells.
template <class Fn>
void for_each_column_near(const DenseVolume& v, const Ring2& ring, int pad, Fn&& fn) {
  if (ring.empty()) return;
  const double vs = v.voxel_size;
  const Index3& o = v.origin;
  Point2 lo = ring.front(), hi = lo;
  for (const Point2& p : ring) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  for (int y = std::max(0, static_cast<int>(std::floor(lo.y() / vs)) - pad - o.y());
       y <= std::min(v.dims.y() - 1, static_cast<int>(std::floor(hi.y() / vs)) + pad - o.y()); ++y)
    for (int x = std::max(0, static_cast<int>(std::floor(lo.x() / vs)) - pad - o.x());
         x <= std::min(v.dims.x() - 1, static_cast<int>(std::floor(hi.x() / vs)) + pad - o.x()); ++x)
      fn(x, y, Point2((x + o.x() + 0.5) * vs, (y + o.y() + 0.5) * vs));
}

/// The seen top (metres) of a footprint, or nullopt: see with_seen_heights.
std::optional<double> seen_top(const Polygon2& footprint, const DenseVolume& v,
                               const std::vector<Eigen::Vector3d>& scanners, double tan_up, double max_range) {
  if (footprint.outer.size() < 3) return std::nullopt;
  const double vs = v.voxel_size;
  const Index3& o = v.origin;
  int top = -1;  // voxel z index, absolute
  for_each_column_near(v, footprint.outer, 1, [&](int x, int y, const Point2& c) {
    if (!in_polygon(footprint, c) && ring_distance(footprint.outer, c) > vs) return;
    for (int z = v.dims.z() - 1; z >= 0 && z + o.z() > top; --z)
      if (v.states[v.offset(o + Index3(x, y, z))] == VoxelState::occupied) {
        top = z + o.z();
        break;
      }
  });
  if (top < 1) return std::nullopt;  // nothing seen above the ground's layer
  const double z_top = (top + 1) * vs, above = z_top + 3 * vs;
  for (const Eigen::Vector3d& s : scanners) {
    const Point2 p = s.head<2>();
    if (in_polygon(footprint, p)) continue;
    const double d = ring_distance(footprint.outer, p);
    if (s.z() + d * tan_up >= above && std::hypot(d, above - s.z()) <= max_range) return z_top;
  }
  return std::nullopt;
}

}  // namespace

SiteMap with_seen_heights(const SiteMap& map, const DenseVolume& seen, const std::vector<Eigen::Vector3d>& scanners,
                          double max_elevation, double max_range) {
  SiteMap out = map;
  const double tan_up = std::tan(std::min(max_elevation, 1.5));
  for (MapFeature& f : out.features) {
    if (f.kind != FeatureKind::building && f.kind != FeatureKind::obstacle) continue;
    if (f.parts.empty()) {
      if (!f.height) f.height = seen_top(f.polygon, seen, scanners, tan_up, max_range);
      continue;
    }
    for (FootprintPart& part : f.parts)
      if (!part.height) part.height = seen_top(part.polygon, seen, scanners, tan_up, max_range);
  }
  return out;
}

void assume_open_air(DenseVolume& volume, const SiteMap& map) {
  const double vs = volume.voxel_size;
  const Index3& o = volume.origin;
  const int nx = volume.dims.x(), ny = volume.dims.y(), nz = volume.dims.z();
  // Per column: the height (voxel index, exclusive) below which it is solid by the map;
  // 0 outside every footprint.
  std::vector<int> solid_to(static_cast<std::size_t>(nx) * ny, 0);
  for (const MapFeature& f : map.features) {
    if (f.kind != FeatureKind::building && f.kind != FeatureKind::obstacle) continue;
    for_each_column_near(volume, f.polygon.outer, 0, [&](int x, int y, const Point2& c) {
      if (!in_polygon(f.polygon, c)) return;
      const std::optional<double> h = mapped_height_at(f, c);
      const int top = h ? static_cast<int>(std::ceil(*h / vs)) + 1 : nz + o.z();
      int& s = solid_to[static_cast<std::size_t>(y) * nx + x];
      s = std::max(s, top - o.z());
    });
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
