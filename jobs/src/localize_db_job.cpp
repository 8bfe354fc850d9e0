// vantage localize build-db: the simulated robot collects reference panoramas and WiFi
// fingerprints over every region of the site (seed section 4.2.4).
#include <tbb/parallel_for.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "localize_job_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/localize_job.hpp"
#include "vantage/localization/localization_db.hpp"

namespace vantage::jobs {

using namespace localize_detail;

Lighting parse_lighting(const std::string& text) {
  struct Named {
    const char* name;
    double hour, overcast;
  };
  static const Named named[] = {{"noon", 12, 0},  {"morning", 9, 0}, {"afternoon", 15, 0},
                                {"dawn", 6.25, 0}, {"dusk", 17.75, 0}, {"overcast", 12, 1}};
  for (const Named& n : named)
    if (text == n.name) return {text, n.hour, n.overcast};
  // HOUR or HOUR,OVERCAST: both must parse whole.
  const auto number = [](const std::string& t, double& out) {
    std::size_t used = 0;
    try {
      out = std::stod(t, &used);
    } catch (const std::exception&) {
      return false;
    }
    return used == t.size() && std::isfinite(out);
  };
  double hour = -1, overcast = 0;
  const std::size_t comma = text.find(',');
  const bool ok = number(text.substr(0, comma), hour) &&
                  (comma == std::string::npos || number(text.substr(comma + 1), overcast));
  if (!ok || !(hour >= 0 && hour <= 24) || !(overcast >= 0 && overcast <= 1))
    throw bad_input("lighting '" + text +
                    "' is not one of noon, morning, afternoon, dawn, dusk, overcast, or HOUR[,OVERCAST] "
                    "(hours 0-24, overcast 0-1)");
  return {text, hour, overcast};
}

void LocalizeDbRequest::validate() const {
  if (site_path.empty()) throw bad_input("build-db needs a site");
  if (out_path.empty()) throw bad_input("build-db needs an output database path (-o)");
  const std::filesystem::path parent = std::filesystem::path(out_path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent))
    throw bad_input("the output folder does not exist", {.file = out_path});
  if (!(spacing >= 0.5 && spacing <= 1000)) throw bad_input("spacing must be in [0.5, 1000] metres");
  if (!(clearance >= 0 && clearance <= 50)) throw bad_input("clearance must be in [0, 50] metres");
  if (image_width < 16 || image_width > 4096 || image_height < 4 || image_height > 2048)
    throw bad_input("image size must be 16-4096 x 4-2048 pixels");
  parse_lighting(lighting);
}

LocalizeDbResult build_localization_db(Engine& engine, const LocalizeDbRequest& req, const RunOptions& options) {
  req.validate();
  const Lighting light = parse_lighting(req.lighting);
  hw::CameraModel camera;
  camera.width = req.image_width;
  camera.height = req.image_height;
  camera.time_of_day = light.time_of_day;
  camera.overcast = light.overcast;
  camera.validate();

  LocalizeDbResult result;
  hw::SiteInput site;
  std::unique_ptr<SiteRegions> regions;
  std::unique_ptr<hw::Scene> scene;
  std::vector<SitePose> poses;
  localization::LocalizationDb db;
  JobGraph g;
  const JobId load = g.add("load site", ResourceClass::io, {}, [&](JobContext&) {
    site = hw::load_site(req.site_path);
    regions = std::make_unique<SiteRegions>(site.map);
  });
  const JobId build = g.add("scene", ResourceClass::cpu, {load}, [&](JobContext&) {
    scene = std::make_unique<hw::Scene>(hw::build_scene_mesh(site.map, site.scene));
  });
  const JobId sample = g.add("sample poses", ResourceClass::cpu, {build}, [&](JobContext&) {
    poses = grid_poses(*regions, *scene, req.spacing, req.clearance, req.seed);
    if (poses.empty()) throw bad_input("no free position in any region of the site", {.file = req.site_path});
  });
  const JobId collect = g.add("capture", ResourceClass::cpu, {sample}, [&](JobContext& ctx) {
    db.site = req.site_path;
    db.image_width = camera.width;
    db.image_height = camera.height;
    db.time_of_day = camera.time_of_day;
    db.overcast = camera.overcast;
    db.seed = req.seed;
    db.spacing = req.spacing;
    db.regions = regions->names;
    db.access_points = access_point_ids(*scene);
    db.samples.resize(poses.size());
    tbb::parallel_for(std::size_t{0}, poses.size(), [&](std::size_t i) {
      if (ctx.cancelled()) return;
      Capture c = capture(*scene, poses[i], camera, hw::WifiModel{}, stream(req.seed, 21, i));
      localization::DbSample& s = db.samples[i];
      s.region = poses[i].region;
      s.x = poses[i].at.x();
      s.y = poses[i].at.y();
      s.heading = poses[i].heading;
      s.rssi = std::move(c.rssi);
      s.image = std::move(c.image);
    });
    ctx.throw_if_cancelled();
  });
  g.add("write db", ResourceClass::io, {collect}, [&](JobContext&) {
    localization::write_localization_db(req.out_path, db);
  });
  result.report = engine.run(g, options);
  result.report.rethrow_if_failed();
  result.regions = db.regions;
  result.per_region.assign(db.regions.size(), 0);
  for (const auto& s : db.samples) ++result.per_region[static_cast<std::size_t>(s.region)];
  result.samples = db.samples.size();
  result.access_points = db.access_points.size();
  result.ok = true;
  return result;
}

}  // namespace vantage::jobs
