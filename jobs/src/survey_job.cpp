// vantage sim survey (survey_job.hpp): scans from a grid of positions, stored with the
// initial poses a field crew has.
#include "vantage/jobs/survey_job.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "vantage/engine/error.hpp"
#include "vantage/hw/simulator.hpp"
#include "vantage/hw/site_scene.hpp"
#include "vantage/localization/pose_types.hpp"
#include "vantage/planning/planning_scene.hpp"
#include "vantage/planning/tour.hpp"
#include "vantage/storage/atomic_file.hpp"
#include "vantage/storage/scan_store.hpp"
#include "vantage/storage/site_projection.hpp"
#include "vantage/storage/store_lock.hpp"

namespace vantage::jobs {

namespace fs = std::filesystem;

namespace {

void require(bool ok, const std::string& field, const std::string& rule) {
  if (!ok) throw bad_input("survey: " + field + " must be " + rule);
}

// The planned positions: the grid's free points, or the given views (each must be free).
std::vector<Point2> planned_positions(const SurveyRequest& req, const SiteMap& map, std::size_t& planned) {
  const planning::PlanningScene scene(map, req.clearance, req.spacing);
  std::vector<Point2> out;
  if (!req.views_path.empty()) {
    const MapProjection projection(map.frame);
    const auto raw = planning::read_view_points(req.views_path);
    planned = raw.size();
    for (std::size_t i = 0; i < raw.size(); ++i) {
      const Point2 p = projection.to_local(raw[i]);
      if (!p.allFinite() || !scene.is_free(p))
        throw bad_input("view is not in free space (inside a building or obstacle, outside the site, or nearer "
                        "than the clearance to one)",
                        {.file = req.views_path, .feature = static_cast<std::int64_t>(i)});
      out.push_back(p);
    }
    return out;
  }
  const Point2 lo = scene.site_min(), hi = scene.site_max();
  const double nx = std::floor((hi.x() - lo.x()) / req.spacing), ny = std::floor((hi.y() - lo.y()) / req.spacing);
  if ((nx + 1) * (ny + 1) > 100.0 * static_cast<double>(req.max_scans))
    throw bad_input("survey: --spacing " + std::to_string(req.spacing) + " m makes a grid of about " +
                    std::to_string(static_cast<long long>((nx + 1) * (ny + 1))) + " points over the site; give a "
                    "larger spacing");
  // Centred on the site's box, rows south to north, each west to east.
  const Point2 start = lo + 0.5 * Point2(hi.x() - lo.x() - nx * req.spacing, hi.y() - lo.y() - ny * req.spacing);
  for (int j = 0; j <= static_cast<int>(ny); ++j)
    for (int i = 0; i <= static_cast<int>(nx); ++i) {
      const Point2 p = start + req.spacing * Point2(i, j);
      ++planned;
      if (scene.is_free(p)) out.push_back(p);
    }
  return out;
}

// The scan at planned position i: the scanner put down with its placement error and a
// random heading, the crew's estimate of its pose, and the scan stored in its own
// transaction when it has points (id 0 when it has none).
SurveyScan scan_at(hw::Simulator& sim, const SurveyRequest& req, const Point2& planned, std::size_t i,
                   ScanStore& store) {
  // Placement and heading: a stream of their own per position, from the seed.
  std::mt19937_64 rng(req.seed * 0x9E3779B97F4A7C15ull + i);
  std::normal_distribution<double> placement(0, req.placement_sigma);
  std::uniform_real_distribution<double> turn(-M_PI, M_PI);
  const double dx = placement(rng), dy = placement(rng), heading = turn(rng);
  sim.teleport(planned.x() + dx, planned.y() + dy, heading);
  const auto fix = sim.gps().read();
  const auto compass = sim.compass().read();
  hw::ScanResult r = sim.scanner().scan(req.scan);
  SurveyScan s;
  s.planned = planned;
  s.T_world_scan_true = sim.scan_truth().back().T_world_scan;
  s.gps_fix = fix.has_value();
  localization::PoseEstimate est;
  const double sigma = fix ? fix->sigma : req.placement_sigma;
  est.x = fix ? fix->x : planned.x();
  est.y = fix ? fix->y : planned.y();
  est.heading = compass.heading;
  const double heading_sigma = std::max(compass.sigma, req.heading_sigma);
  est.covariance.diagonal() << sigma * sigma, sigma * sigma, heading_sigma * heading_sigma;
  const auto pose = localization::scan_pose(
      est, {.mount_height = sim.scanner().mount_height(),
            .ground_z = fix ? fix->z - sim.gps().antenna_height() : 0.0,
            .z_sigma = req.z_sigma, .roll_sigma = req.tilt_sigma, .pitch_sigma = req.tilt_sigma});
  s.T_world_scan_initial = pose.T_world_scan;
  s.points = r.cloud.size();
  if (r.cloud.empty()) return s;
  ScanMetadata meta;
  char name[32];
  std::snprintf(name, sizeof name, "survey-%05zu", i + 1);
  meta.name = name;
  meta.sensor = "simulated 360-degree laser scanner (survey)";
  meta.acquired_at = r.start_time;
  meta.T_world_scan = pose.T_world_scan;
  meta.covariance = pose.covariance;
  ScanStore::Transaction tx(store);
  s.id = store.add_scan(meta, r.cloud);
  tx.commit();
  return s;
}

nlohmann::json pose_json(const Pose& T) {
  const auto m = pose_to_row_major(T);
  return std::vector<double>(m.begin(), m.end());
}

}  // namespace

void SurveyRequest::validate() const {
  require(std::isfinite(spacing) && spacing >= 0.5, "spacing", ">= 0.5 metres");
  require(std::isfinite(clearance) && clearance >= 0, "clearance", ">= 0 metres");
  require(std::isfinite(placement_sigma) && placement_sigma >= 0, "placement_sigma", ">= 0 metres");
  require(std::isfinite(z_sigma) && z_sigma > 0, "z_sigma", "> 0 metres");
  require(std::isfinite(tilt_sigma) && tilt_sigma > 0, "tilt_sigma", "> 0 radians");
  require(std::isfinite(heading_sigma) && heading_sigma > 0, "heading_sigma", "> 0 radians");
  require(max_scans >= 1, "max_scans", ">= 1");
  scan.validate();
  if (store_path.empty()) throw bad_input("survey: no store to write (-o)");
}

SurveyResult run_survey(Engine& engine, const SurveyRequest& req, const RunOptions& options) {
  req.validate();
  const StoreWriterLock lock(req.store_path);  // a second survey to the same store fails at once
  if (fs::exists(req.store_path))
    throw bad_input("already exists; a survey writes a new store (remove it or choose another name)",
                    {.file = req.store_path});
  SurveyResult result;
  result.truth_path = req.truth_path.empty() ? req.store_path + ".truth.json" : req.truth_path;
  const std::string partial = req.store_path + ".partial";
  hw::SiteInput site;
  std::shared_ptr<hw::Scene> scene;
  std::vector<Point2> positions;
  JobGraph g;
  const JobId load = g.add("load site", ResourceClass::io, {}, [&](JobContext&) {
    site = hw::load_site(req.site_path);
    if (req.scene_seed) site.scene.seed = *req.scene_seed;
    dissolve_footprints(site.map, hw::SimConfig{}.width());  // the mission's one geometry
    positions = planned_positions(req, site.map, result.positions_planned);
    if (positions.empty())
      throw bad_input("no survey position in free space (spacing " + std::to_string(req.spacing) + " m)",
                      {.file = req.site_path});
    if (positions.size() > req.max_scans)
      throw bad_input("survey: " + std::to_string(positions.size()) + " positions, more than --max-scans " +
                          std::to_string(req.max_scans) + "; give a larger spacing or raise it",
                      {.file = req.site_path});
  });
  const JobId build = g.add("build scene", ResourceClass::cpu, {load}, [&](JobContext& ctx) {
    ctx.throw_if_cancelled();
    scene = std::make_shared<hw::Scene>(hw::build_scene_mesh(site.map, site.scene));
  });
  const JobId scan = g.add("scan", ResourceClass::cpu, {build}, [&](JobContext& ctx) {
    ctx.set_total(positions.size());
    fs::remove(partial);  // a survey killed before
    ScanStore store(partial, {.create_if_missing = true});
    hw::SimConfig cfg;
    cfg.seed = req.seed;
    hw::Simulator sim(scene, cfg, positions.front().x(), positions.front().y(), 0);
    for (std::size_t i = 0; i < positions.size(); ++i) {
      ctx.throw_if_cancelled();
      SurveyScan scan = scan_at(sim, req, positions[i], i, store);
      if (scan.id != 0) {  // nothing in range: no scan to store
        result.points += scan.points;
        result.scans.push_back(scan);
      }
      ctx.add_done(1);
    }
  });
  g.add("finish", ResourceClass::io, {scan}, [&](JobContext&) {
    nlohmann::json scans = nlohmann::json::array();
    for (const auto& s : result.scans)
      scans.push_back({{"id", s.id},
                       {"planned", {s.planned.x(), s.planned.y()}},
                       {"gps_fix", s.gps_fix},
                       {"points", s.points},
                       {"T_world_scan_true", pose_json(s.T_world_scan_true)},
                       {"T_world_scan_initial", pose_json(s.T_world_scan_initial)}});
    write_file_atomically(result.truth_path, nlohmann::json{{"site", req.site_path},
                                                            {"store", req.store_path},
                                                            {"seed", req.seed},
                                                            {"spacing_m", req.spacing},
                                                            {"placement_sigma_m", req.placement_sigma},
                                                            {"frame", "T_world_scan, row-major 4x4, the map's local frame"},
                                                            {"scans", scans}}
                                                     .dump(1));
    std::error_code ec;
    fs::rename(partial, req.store_path, ec);
    if (ec) throw runtime_failure("cannot move the survey into place: " + ec.message(), {.file = req.store_path});
    fs::remove(StoreWriterLock::lock_file(partial), ec);  // ours alone: the store's lock is held
  });
  result.report = engine.run(g, options);
  if (!result.report.ok()) {
    std::error_code ec;
    fs::remove(partial, ec);
    for (const char* side : {"-wal", "-shm"}) fs::remove(partial + side, ec);
    fs::remove(StoreWriterLock::lock_file(partial), ec);
  }
  result.report.rethrow_if_failed();
  return result;
}

}  // namespace vantage::jobs
