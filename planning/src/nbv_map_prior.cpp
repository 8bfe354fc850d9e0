// The map prior of the next-best-view decision (nbv.hpp, assume_open_air).
#include <algorithm>
#include <cmath>

#include "vantage/engine/error.hpp"
#include "vantage/planning/map_prior.hpp"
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

/// The highest seen-occupied voxel (absolute z index) of column (x, y), if above `top`.
int column_top(const DenseVolume& v, int x, int y, int top) {
  for (int z = v.dims.z() - 1; z >= 0 && z + v.origin.z() > top; --z)
    if (v.states[v.offset(v.origin + Index3(x, y, z))] == VoxelState::occupied) return z + v.origin.z();
  return top;
}

/// seen_top's verdict from the highest seen voxel `top` over the footprint, and the
/// distance from each scanner to its outline (-1: the scanner stands inside it).
template <class Distance>
std::optional<double> seen_top_from(int top, double vs, const std::vector<Eigen::Vector3d>& scanners, double tan_up,
                                    double max_range, Distance&& distance) {
  if (top < 1) return std::nullopt;  // nothing seen above the ground's layer
  const double z_top = (top + 1) * vs, above = z_top + 3 * vs;
  for (std::size_t i = 0; i < scanners.size(); ++i) {
    const double d = distance(i);
    if (d < 0) continue;
    const Eigen::Vector3d& s = scanners[i];
    if (s.z() + d * tan_up >= above && std::hypot(d, above - s.z()) <= max_range) return z_top;
  }
  return std::nullopt;
}

/// The seen top (metres) of a footprint, or nullopt: see with_seen_heights.
std::optional<double> seen_top(const Polygon2& footprint, const DenseVolume& v,
                               const std::vector<Eigen::Vector3d>& scanners, double tan_up, double max_range) {
  if (footprint.outer.size() < 3) return std::nullopt;
  const double vs = v.voxel_size;
  int top = -1;  // voxel z index, absolute
  for_each_column_near(v, footprint.outer, 1, [&](int x, int y, const Point2& c) {
    if (!in_polygon(footprint, c) && ring_distance(footprint.outer, c) > vs) return;
    top = column_top(v, x, y, top);
  });
  return seen_top_from(top, vs, scanners, tan_up, max_range, [&](std::size_t i) {
    const Point2 p = scanners[i].head<2>();
    return in_polygon(footprint, p) ? -1.0 : ring_distance(footprint.outer, p);
  });
}

/// assume_open_air's second half: above each column's solid_to (voxels, volume-relative;
/// 0 outside every footprint), unseen voxels become air, and on the ground's layer
/// outside the footprints, ground.
void fill_open_air(DenseVolume& volume, const std::vector<int>& solid_to) {
  const Index3& o = volume.origin;
  const int nx = volume.dims.x(), ny = volume.dims.y(), nz = volume.dims.z();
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

/// A column's solid top (voxel index, absolute, exclusive) for a mapped height.
int solid_top(const std::optional<double>& h, const DenseVolume& v) {
  return h ? static_cast<int>(std::ceil(*h / v.voxel_size)) + 1 : v.dims.z() + v.origin.z();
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
  const Index3& o = volume.origin;
  const int nx = volume.dims.x(), ny = volume.dims.y();
  // Per column: the height (voxel index, exclusive) below which it is solid by the map;
  // 0 outside every footprint.
  std::vector<int> solid_to(static_cast<std::size_t>(nx) * ny, 0);
  for (const MapFeature& f : map.features) {
    if (f.kind != FeatureKind::building && f.kind != FeatureKind::obstacle) continue;
    for_each_column_near(volume, f.polygon.outer, 0, [&](int x, int y, const Point2& c) {
      if (!in_polygon(f.polygon, c)) return;
      int& s = solid_to[static_cast<std::size_t>(y) * nx + x];
      s = std::max(s, solid_top(mapped_height_at(f, c), volume) - o.z());
    });
  }
  fill_open_air(volume, solid_to);
}

// MapPrior (map_prior.hpp): the same two steps over rasters built once.

void MapPrior::rasterize(const DenseVolume& v) {
  origin_ = v.origin.head<2>();
  dims_ = v.dims.head<2>();
  voxel_size_ = v.voxel_size;
  footprints_.clear();
  solids_.clear();
  scanners_.clear();
  const int nx = v.dims.x();
  auto add_footprint = [&](std::size_t i, int part, const Polygon2& polygon) {
    if (polygon.outer.size() < 3) return;  // seen_top: holds nothing
    Footprint fp{i, part, {}, {}};
    for_each_column_near(v, polygon.outer, 1, [&](int x, int y, const Point2& c) {
      if (in_polygon(polygon, c) || ring_distance(polygon.outer, c) <= v.voxel_size) fp.near.push_back(y * nx + x);
    });
    footprints_.push_back(std::move(fp));
  };
  for (std::size_t i = 0; i < map_.features.size(); ++i) {
    const MapFeature& f = map_.features[i];
    if (f.kind != FeatureKind::building && f.kind != FeatureKind::obstacle) continue;
    if (f.parts.empty() && !f.height) add_footprint(i, -1, f.polygon);
    for (std::size_t j = 0; j < f.parts.size(); ++j)
      if (!f.parts[j].height) add_footprint(i, static_cast<int>(j), f.parts[j].polygon);
    Solid solid{i, {}, {}};
    for_each_column_near(v, f.polygon.outer, 0, [&](int x, int y, const Point2& c) {
      if (!in_polygon(f.polygon, c)) return;
      solid.columns.push_back(y * nx + x);
      if (f.parts.empty()) return;
      std::vector<std::uint16_t>& holding = solid.parts.emplace_back();
      for (std::size_t j = 0; j < f.parts.size(); ++j)
        if (in_polygon(f.parts[j].polygon, c)) holding.push_back(static_cast<std::uint16_t>(j));
    });
    solids_.push_back(std::move(solid));
  }
}

void MapPrior::apply(DenseVolume& volume, const std::vector<Eigen::Vector3d>& scanners, double max_elevation,
                     double max_range) {
  for (const MapFeature& f : map_.features)
    if (f.parts.size() > 65535) throw bad_input("map prior: a block of more than 65535 parts");
  if (volume.origin.head<2>() != origin_ || volume.dims.head<2>() != dims_ || volume.voxel_size != voxel_size_ ||
      (footprints_.empty() && solids_.empty()))
    rasterize(volume);
  // The scanners' distances to each outline, for the scans not seen before.
  const bool same = scanners.size() >= scanners_.size() && std::equal(scanners_.begin(), scanners_.end(), scanners.begin());
  if (!same) {
    scanners_.clear();
    for (Footprint& fp : footprints_) fp.scanner_distance.clear();
  }
  for (Footprint& fp : footprints_) {
    const MapFeature& f = map_.features[fp.feature];
    const Polygon2& polygon = fp.part < 0 ? f.polygon : f.parts[static_cast<std::size_t>(fp.part)].polygon;
    for (std::size_t i = scanners_.size(); i < scanners.size(); ++i) {
      const Point2 p = scanners[i].head<2>();
      fp.scanner_distance.push_back(in_polygon(polygon, p) ? -1.0 : ring_distance(polygon.outer, p));
    }
  }
  scanners_ = scanners;
  // with_seen_heights: the heights the map leaves unknown, from what was seen.
  const double tan_up = std::tan(std::min(max_elevation, 1.5));
  const int nx = volume.dims.x();
  std::vector<std::optional<double>> height(map_.features.size());
  std::vector<std::vector<std::optional<double>>> part_height(map_.features.size());
  for (std::size_t i = 0; i < map_.features.size(); ++i) {
    height[i] = map_.features[i].height;
    for (const FootprintPart& part : map_.features[i].parts) part_height[i].push_back(part.height);
  }
  for (const Footprint& fp : footprints_) {
    int top = -1;
    for (std::int32_t col : fp.near) top = column_top(volume, col % nx, col / nx, top);
    const std::optional<double> h = seen_top_from(top, volume.voxel_size, scanners, tan_up, max_range,
                                                  [&](std::size_t i) { return fp.scanner_distance[i]; });
    (fp.part < 0 ? height[fp.feature] : part_height[fp.feature][static_cast<std::size_t>(fp.part)]) = h;
  }
  // assume_open_air, with mapped_height_at over the parts that hold each column.
  std::vector<int> solid_to(static_cast<std::size_t>(nx) * volume.dims.y(), 0);
  for (const Solid& solid : solids_) {
    const std::vector<std::optional<double>>& parts = part_height[solid.feature];
    std::optional<double> lowest;  // between parts: the lowest, unless one is unknown
    bool unknown = false;
    for (const std::optional<double>& h : parts) {
      unknown = unknown || !h;
      if (h) lowest = std::min(lowest.value_or(*h), *h);
    }
    auto column_height = [&](std::size_t k) -> std::optional<double> {
      if (parts.empty()) return height[solid.feature];
      const std::vector<std::uint16_t>& holding = solid.parts[k];
      if (holding.empty()) return unknown ? std::nullopt : lowest;
      double tallest = -1e300;
      for (std::uint16_t j : holding) {
        if (!parts[j]) return std::nullopt;
        tallest = std::max(tallest, *parts[j]);
      }
      return tallest;
    };
    for (std::size_t k = 0; k < solid.columns.size(); ++k) {
      const std::optional<double> h = column_height(k);
      int& s = solid_to[static_cast<std::size_t>(solid.columns[k])];
      s = std::max(s, solid_top(h, volume) - volume.origin.z());
    }
  }
  fill_open_air(volume, solid_to);
}

}  // namespace vantage::planning
