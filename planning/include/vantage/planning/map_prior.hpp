#pragma once
// The next-best view's map prior for a whole mission: assume_open_air(volume,
// with_seen_heights(map, volume, scanners, ...)) (nbv.hpp) with the map's footprints
// rasterized once on the decision volume's x-y grid. A mission decides on the same map
// and the same x-y grid every time (only the volume's height and states change), and the
// point-in-polygon and edge-distance tests per column were most of a decision's time
// outside the tally on a real campus (Oulu: about a second per decision volume).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "vantage/mapping/voxel_grid.hpp"
#include "vantage/storage/site_map.hpp"

namespace vantage::planning {

class MapPrior {
 public:
  /// Keeps a reference to `map`, which must outlive this and not change.
  explicit MapPrior(const SiteMap& map) : map_(map) {}
  /// Exactly assume_open_air(volume, with_seen_heights(map, volume, scanners,
  /// max_elevation, max_range)). The rasters are rebuilt when the volume's x-y grid
  /// (origin, size, voxel size) differs from the last call's.
  void apply(mapping::DenseVolume& volume, const std::vector<Eigen::Vector3d>& scanners, double max_elevation,
             double max_range);

 private:
  struct Footprint {  ///< a feature without parts, or one part of a dissolved block
    std::size_t feature = 0;
    int part = -1;                     ///< -1: the feature's own polygon
    std::vector<std::int32_t> near;    ///< columns inside or within a voxel of the outline (seen_top)
    std::vector<double> scanner_distance;  ///< per scanner: to the outline, -1 inside (cached)
  };
  struct Solid {  ///< the columns a building or obstacle stands on (assume_open_air)
    std::size_t feature = 0;
    std::vector<std::int32_t> columns;
    std::vector<std::vector<std::uint16_t>> parts;  ///< per column: the parts holding it (blocks only)
  };
  void rasterize(const mapping::DenseVolume& v);
  const SiteMap& map_;
  Eigen::Vector2i origin_ = Eigen::Vector2i::Zero(), dims_ = Eigen::Vector2i::Zero();
  double voxel_size_ = 0;
  std::vector<Footprint> footprints_;
  std::vector<Solid> solids_;
  std::vector<Eigen::Vector3d> scanners_;  ///< those scanner_distance holds
};

}  // namespace vantage::planning
