#pragma once
// The next-best-view job (seed section 5): the voxel model (a saved .vdb, or the store's
// scans integrated now), the site map's free space, one decision, and optionally the
// seed's Fig. 14 as a PNG. Jobs: "read map" (io) and "voxel model" (cpu) in parallel,
// then "candidates", "tally" (cpu) and "figure" (io).
#include <optional>
#include <string>
#include <vector>

#include "vantage/engine/engine.hpp"
#include "vantage/planning/nbv.hpp"

namespace vantage::jobs {

struct NbvRequest {
  std::string store_path;
  std::string map_path;
  std::string grid_path;     ///< .vdb to use instead of integrating the store (optional)
  double voxel_size = 1.0;   ///< metres (ignored with grid_path: the file's)
  double robot_radius = 0.3; ///< metres kept from obstacles by candidates
  double height = 0;         ///< top of the volume in metres; 0 = the grid's top
  bool gps_preference = false;  ///< localization term: GPS sky view from building heights
  /// Localization term from the WiFi coverage (strongest access point, 2 m cells) of
  /// this simulated site: a folder with site.geojson and the scene.json that places its
  /// access points. Exclusive with gps_preference (BadInput when both are set).
  std::string wifi_site;
  planning::NbvConfig config;
  std::string png_path;      ///< Fig. 14 output (optional)
};

struct NbvJobResult {
  planning::NbvResult nbv;
  std::vector<Eigen::Vector3d> scan_positions;
  double voxel_size = 0;
  RunReport report;
};

NbvJobResult next_best_view(Engine& engine, const NbvRequest& request, const RunOptions& options = {});

}  // namespace vantage::jobs
