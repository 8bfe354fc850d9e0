#include "vantage/jobs/nbv_job.hpp"

#include <cmath>
#include <filesystem>

#include "vantage/engine/error.hpp"
#include "vantage/hw/site_scene.hpp"
#include "vantage/jobs/integrate_job.hpp"
#include "vantage/jobs/localize_coverage_job.hpp"
#include "vantage/planning/planning_scene.hpp"
#include "vantage/storage/site_map_io.hpp"

namespace vantage::jobs {

using mapping::DenseVolume;
using mapping::Index3;

NbvJobResult next_best_view(Engine& engine, const NbvRequest& req, const RunOptions& options) {
  req.config.validate();
  if (!std::filesystem::exists(req.store_path)) throw bad_input("no such scan store", {.file = req.store_path});
  if (!std::filesystem::exists(req.map_path)) throw bad_input("no such site map", {.file = req.map_path});
  if (!req.grid_path.empty() && !std::filesystem::exists(req.grid_path))
    throw bad_input("no such voxel grid", {.file = req.grid_path});
  if (!(req.robot_radius >= 0) || !(req.height >= 0)) throw bad_input("robot radius and height must be >= 0 metres");
  NbvJobResult result;
  SiteMap map;
  std::unique_ptr<planning::PlanningScene> scene;
  mapping::VoxelGrid grid(req.voxel_size);
  DenseVolume volume;
  std::vector<Index3> candidates;
  int layer = 0;
  if (req.gps_preference && !req.wifi_site.empty())
    throw bad_input("nbv: the localization term comes from GPS or from WiFi, not both");
  JobGraph g;
  const JobId read_map = g.add("read map", ResourceClass::io, {}, [&](JobContext&) {
    map = read_site_map(req.map_path, {.site_margin = req.config.max_range});
    scene = std::make_unique<planning::PlanningScene>(map, req.robot_radius, req.config.max_range);
  });
  const JobId model = g.add("voxel model", ResourceClass::cpu, {}, [&](JobContext& ctx) {
    if (!req.grid_path.empty())
      grid = mapping::VoxelGrid::load(req.grid_path);
    else
      integrate_store(grid, req.store_path, {.max_range = req.config.max_range}, &ctx);
    result.scan_positions = scan_positions(req.store_path);
  });
  const JobId cands = g.add("candidates", ResourceClass::cpu, {read_map, model}, [&](JobContext&) {
    const double vs = grid.voxel_size();
    Index3 lo(static_cast<int>(std::floor(scene->site_min().x() / vs)), static_cast<int>(std::floor(scene->site_min().y() / vs)), 0);
    Index3 hi(static_cast<int>(std::floor(scene->site_max().x() / vs)), static_cast<int>(std::floor(scene->site_max().y() / vs)), 0);
    Index3 bmin, bmax;
    const bool seen = grid.bounds(bmin, bmax);
    layer = static_cast<int>(std::floor(req.config.scanner_height / vs));
    lo.z() = std::min(seen ? bmin.z() : 0, std::min(0, layer));
    hi.z() = req.height > 0 ? static_cast<int>(std::ceil(req.height / vs)) : std::max(seen ? bmax.z() : 0, layer + 1);
    volume = grid.to_dense(lo, hi);
    candidates = planning::nbv_candidates(*scene, volume, layer, req.config.candidate_cells(vs));
  });
  // The WiFi coverage (a simulated site's scene and a grid of WiFi readings) does not
  // depend on the voxel model: it is made beside it.
  std::optional<planning::CoverageMap> wifi;
  std::vector<JobId> tally_after{cands};
  if (!req.wifi_site.empty())
    tally_after.push_back(g.add("wifi coverage", ResourceClass::cpu, {}, [&](JobContext&) {
      const hw::SiteInput site = hw::load_site(req.wifi_site);
      const hw::Scene wifi_scene(hw::build_scene_mesh(site.map, site.scene));
      wifi = coverage_map(wifi_coverage_map(wifi_scene, site.map));
    }));
  const JobId tally = g.add("tally", ResourceClass::cpu, tally_after, [&](JobContext& ctx) {
    planning::CoverageMap loc;
    if (req.gps_preference) loc = planning::gps_sky_view(map, req.config.scanner_height);
    if (wifi) loc = *wifi;
    result.nbv = planning::next_best_view(volume, candidates, req.config, loc, false, [&ctx] { return ctx.cancelled(); });
  });
  if (!req.png_path.empty())
    g.add("figure", ResourceClass::io, {tally}, [&](JobContext&) {
      std::optional<Eigen::Vector3d> chosen;
      if (result.nbv.found) chosen = result.nbv.best_position;
      mapping::write_png(req.png_path, planning::nbv_figure(volume, layer, &map, result.scan_positions, chosen));
    });
  result.report = engine.run(g, options);
  result.report.rethrow_if_failed();
  result.voxel_size = grid.voxel_size();
  return result;
}

}  // namespace vantage::jobs
