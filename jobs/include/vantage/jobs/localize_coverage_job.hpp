#pragma once
// The WiFi coverage map of a site (seed section 4.2.4, Fig. 12): over a grid of the free
// space, the signal strength of the strongest access point (dBm) or the number of
// access points heard, from the simulator's WiFi model without its random shadowing
// (the mean signal). The seed proposes to favour paths and scan positions with good
// coverage; coverage_map() turns the grid into planning's CoverageMap (values in
// [0, 1]) for the next-best-view localization term (planning/nbv.hpp).
//
// wifi_coverage jobs: "load site" (io), "scene" (cpu), "coverage" (cpu, rows in
// parallel), "figure" (io). The grid does not depend on the thread count.
#include <memory>
#include <string>

#include "vantage/engine/engine.hpp"
#include "vantage/hw/scene.hpp"
#include "vantage/hw/sim_models.hpp"
#include "vantage/mapping/png_image.hpp"
#include "vantage/planning/nbv.hpp"

namespace vantage::jobs {

enum class CoverageMetric {
  strongest,  ///< RSSI of the strongest access point heard, dBm (the floor when none)
  count,      ///< access points heard
};
const char* to_string(CoverageMetric metric) noexcept;
/// "strongest" or "count"; BadInput otherwise.
CoverageMetric coverage_metric_from_string(const std::string& text);

struct WifiCoverageGrid {
  CoverageMetric metric = CoverageMetric::strongest;
  Point2 origin{0, 0};  ///< lower-left corner of cell (0, 0), metres, map frame
  double cell = 2;      ///< metres
  int nx = 0, ny = 0;
  /// Per cell (index iy * nx + ix, iy growing north): dBm or a count at the cell's
  /// centre; NaN outside the free space.
  std::vector<float> value;
  /// The range coverage_map() maps to [0, 1]: strongest, the detection floor to the
  /// strongest value seen (at least floor + 1 dB); count, 0 to the most heard.
  double lo = 0, hi = 1;
  std::size_t access_points = 0;

  /// Value of the cell holding p; NaN outside the grid or the free space.
  float at(const Point2& p) const;
};

/// BadInput when cell is not > 0 or the grid would exceed 25 million cells.
/// Runs tbb::parallel_for over rows in the calling arena.
WifiCoverageGrid wifi_coverage_map(const hw::Scene& scene, const SiteMap& map, const hw::WifiModel& model = {},
                                   double cell = 2.0, CoverageMetric metric = CoverageMetric::strongest);

/// (value - lo) / (hi - lo) clamped to [0, 1] at p; 0 outside the free space. The
/// function owns a copy of the grid; thread-safe.
planning::CoverageMap coverage_map(WifiCoverageGrid grid);

/// The figure: north up, `scale` pixels per cell, free cells coloured by value
/// (dark blue weak to yellow strong), buildings and obstacles dark grey, keep-outs
/// pale, outside the site white, access points as white squares, and a colour legend
/// with tick labels (dBm or access points) on the right.
mapping::RgbImage coverage_figure(const WifiCoverageGrid& grid, const SiteMap& map, const hw::Scene& scene,
                                  int scale = 3);

struct LocalizeCoverageRequest {
  std::string site_path;
  std::string out_path;  ///< PNG
  CoverageMetric metric = CoverageMetric::strongest;
  double cell = 2.0;     ///< metres
  int scale = 3;         ///< pixels per cell
  void validate() const;
};

struct LocalizeCoverageResult {
  bool ok = false;
  WifiCoverageGrid grid{};
  std::size_t free_cells = 0, access_points = 0;
  double min = 0, max = 0, mean = 0;  ///< over the free cells
  RunReport report{};
};

LocalizeCoverageResult wifi_coverage(Engine& engine, const LocalizeCoverageRequest& request,
                                     const RunOptions& options = {});

}  // namespace vantage::jobs
