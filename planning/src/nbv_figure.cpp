// Seed Fig. 14: the voxel map projected on the ground plane.
#include <algorithm>
#include <cmath>

#include "vantage/planning/nbv.hpp"
#include "vantage/storage/polygon2.hpp"

namespace vantage::planning {

namespace {

/// The map's buildings with their bounding boxes: a box test first, so that a cell
/// runs the polygon test only for the few buildings around it.
struct Footprints {
  struct Box {
    const MapFeature* f;
    Point2 lo, hi;
  };
  std::vector<Box> boxes;
  explicit Footprints(const SiteMap* map) {
    if (!map) return;
    for (const MapFeature& f : map->features) {
      if (f.kind != FeatureKind::building || f.polygon.outer.empty()) continue;
      Box b{&f, f.polygon.outer.front(), f.polygon.outer.front()};
      for (const Point2& q : f.polygon.outer) b.lo = b.lo.cwiseMin(q), b.hi = b.hi.cwiseMax(q);
      boxes.push_back(b);
    }
  }
  bool contain(const Point2& p) const {
    for (const Box& b : boxes)
      if ((p.array() >= b.lo.array()).all() && (p.array() <= b.hi.array()).all() && in_polygon(b.f->polygon, p))
        return true;
    return false;
  }
};

}  // namespace

mapping::RgbImage nbv_figure(const DenseVolume& v, int layer, const SiteMap* map,
                             const std::vector<Eigen::Vector3d>& scan_positions,
                             const std::optional<Eigen::Vector3d>& chosen, int scale) {
  const int nx = v.dims.x(), ny = v.dims.y();
  if (scale <= 0) scale = std::max(1, 600 / std::max(nx, ny));
  mapping::RgbImage img(nx * scale, ny * scale);
  std::vector<std::uint32_t> cell(static_cast<std::size_t>(nx) * ny);
  const Footprints footprints(map);
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      const Index3 i(v.origin.x() + x, v.origin.y() + y, layer);
      std::uint32_t c = 0xFFFF00;  // unseen: yellow
      switch (v.at(i)) {
        case mapping::VoxelState::occupied: c = 0x000000; break;
        case mapping::VoxelState::empty: c = 0xFFFFFF; break;
        case mapping::VoxelState::unseen:
          if (footprints.contain({(i.x() + 0.5) * v.voxel_size, (i.y() + 0.5) * v.voxel_size})) c = 0x00A000;
          break;
      }
      cell[static_cast<std::size_t>(y) * nx + x] = c;
    }
  auto mark = [&](const Eigen::Vector3d& p, std::uint32_t color) {
    const int x = static_cast<int>(std::floor(p.x() / v.voxel_size)) - v.origin.x();
    const int y = static_cast<int>(std::floor(p.y() / v.voxel_size)) - v.origin.y();
    if (x >= 0 && y >= 0 && x < nx && y < ny) cell[static_cast<std::size_t>(y) * nx + x] = color;
  };
  for (const auto& p : scan_positions) mark(p, 0xFF0000);
  if (chosen) mark(*chosen, 0xFF8000);
  for (int py = 0; py < img.height; ++py)
    for (int px = 0; px < img.width; ++px)
      img.put(px, py, cell[static_cast<std::size_t>(ny - 1 - py / scale) * nx + px / scale]);
  return img;
}

}  // namespace vantage::planning
