// The WiFi coverage grid of a site's free space (seed section 4.2.4, Fig. 12) and its
// CoverageMap adapter for the next-best-view localization term.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "localize_job_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/hw/site_scene.hpp"
#include "vantage/jobs/localize_coverage_job.hpp"

namespace vantage::jobs {

const char* to_string(CoverageMetric m) noexcept { return m == CoverageMetric::strongest ? "strongest" : "count"; }

CoverageMetric coverage_metric_from_string(const std::string& text) {
  if (text == "strongest") return CoverageMetric::strongest;
  if (text == "count") return CoverageMetric::count;
  throw bad_input("--metric must be strongest or count, got '" + text + "'");
}

float WifiCoverageGrid::at(const Point2& p) const {
  const double fx = (p.x() - origin.x()) / cell, fy = (p.y() - origin.y()) / cell;
  if (!(fx >= 0 && fy >= 0 && fx < nx && fy < ny)) return std::numeric_limits<float>::quiet_NaN();
  return value[static_cast<std::size_t>(fy) * nx + static_cast<std::size_t>(fx)];
}

WifiCoverageGrid wifi_coverage_map(const hw::Scene& scene, const SiteMap& map, const hw::WifiModel& model,
                                   double cell, CoverageMetric metric) {
  model.validate();
  if (!(cell > 0) || !std::isfinite(cell)) throw bad_input("coverage cell must be > 0 metres");
  const std::vector<Polygon2> free = free_space(map);
  if (free.empty()) throw bad_input("the site map has no free space", {.file = map.source_path});
  Point2 lo(1e300, 1e300), hi = -lo;
  for (const Polygon2& p : free)
    for (const Point2& v : p.outer) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
  WifiCoverageGrid g;
  g.metric = metric;
  g.origin = lo;
  g.cell = cell;
  const double cells = std::ceil((hi.x() - lo.x()) / cell) * std::ceil((hi.y() - lo.y()) / cell);
  if (!(cells <= 25e6)) throw bad_input("coverage cell is too small for the site (over 25 million cells)");
  g.nx = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / cell)));
  g.ny = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / cell)));
  g.value.assign(static_cast<std::size_t>(g.nx) * g.ny, std::numeric_limits<float>::quiet_NaN());
  g.access_points = scene.mesh().access_points.size();
  hw::WifiModel mean = model;
  mean.shadowing = 0;  // the mean signal: the map shows coverage, not one noisy reading
  tbb::parallel_for(0, g.ny, [&](int iy) {
    for (int ix = 0; ix < g.nx; ++ix) {
      const Point2 p = lo + Point2((ix + 0.5) * cell, (iy + 0.5) * cell);
      bool inside = false;
      for (const Polygon2& f : free) inside = inside || in_polygon(f, p);
      if (!inside) continue;
      const double z = scene.ground_height(p.x(), p.y()) + model.antenna_height;
      const auto heard = hw::simulate_wifi(scene, {p.x(), p.y(), z}, mean, 0);
      const double v = metric == CoverageMetric::count ? static_cast<double>(heard.size())
                       : heard.empty()                 ? model.floor_dbm
                                                       : heard.front().rssi_dbm;
      g.value[static_cast<std::size_t>(iy) * g.nx + ix] = static_cast<float>(v);
    }
  });
  double top = metric == CoverageMetric::count ? 0 : model.floor_dbm;
  for (float v : g.value)
    if (!std::isnan(v)) top = std::max(top, static_cast<double>(v));
  g.lo = metric == CoverageMetric::count ? 0.0 : model.floor_dbm;
  g.hi = std::max(top, g.lo + 1);
  return g;
}

planning::CoverageMap coverage_map(WifiCoverageGrid grid) {
  auto shared = std::make_shared<const WifiCoverageGrid>(std::move(grid));
  return [shared](const Point2& p) {
    const float v = shared->at(p);
    if (std::isnan(v)) return 0.0;
    return std::clamp((v - shared->lo) / (shared->hi - shared->lo), 0.0, 1.0);
  };
}

void LocalizeCoverageRequest::validate() const {
  if (site_path.empty()) throw bad_input("coverage needs a site");
  if (out_path.empty()) throw bad_input("coverage needs an output PNG (-o)");
  const std::filesystem::path parent = std::filesystem::path(out_path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent))
    throw bad_input("the output folder does not exist", {.file = out_path});
  if (!(cell > 0) || !std::isfinite(cell)) throw bad_input("--cell must be > 0 metres");
  if (scale < 1 || scale > 64) throw bad_input("--scale must be in [1, 64] pixels per cell");
}

LocalizeCoverageResult wifi_coverage(Engine& engine, const LocalizeCoverageRequest& req, const RunOptions& options) {
  req.validate();
  LocalizeCoverageResult r;
  hw::SiteInput site;
  std::unique_ptr<hw::Scene> scene;
  JobGraph g;
  const JobId load = g.add("load site", ResourceClass::io, {}, [&](JobContext&) { site = hw::load_site(req.site_path); });
  const JobId build = g.add("scene", ResourceClass::cpu, {load}, [&](JobContext&) {
    scene = std::make_unique<hw::Scene>(hw::build_scene_mesh(site.map, site.scene));
  });
  const JobId grid = g.add("coverage", ResourceClass::cpu, {build}, [&](JobContext&) {
    r.grid = wifi_coverage_map(*scene, site.map, {}, req.cell, req.metric);
  });
  g.add("figure", ResourceClass::io, {grid},
        [&](JobContext&) { mapping::write_png(req.out_path, coverage_figure(r.grid, site.map, *scene, req.scale)); });
  r.report = engine.run(g, options);
  r.report.rethrow_if_failed();
  r.access_points = r.grid.access_points;
  r.min = 1e300;
  r.max = -1e300;
  double sum = 0;
  for (float v : r.grid.value) {
    if (std::isnan(v)) continue;
    ++r.free_cells;
    r.min = std::min(r.min, static_cast<double>(v));
    r.max = std::max(r.max, static_cast<double>(v));
    sum += v;
  }
  if (r.free_cells == 0) r.min = r.max = 0;
  r.mean = r.free_cells ? sum / r.free_cells : 0;
  r.ok = true;
  return r;
}

}  // namespace vantage::jobs
