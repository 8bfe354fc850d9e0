// vantage sim survey: a scan store from many positions without driving (issue 16's large
// store to reconstruct; jobs/survey_job.hpp).
#include <nlohmann/json.hpp>

#include <cmath>
#include <iostream>

#include "commands.hpp"
#include "run_support.hpp"
#include "vantage/jobs/survey_job.hpp"

namespace vantage::cli {

namespace {

struct SurveyArgs {
  jobs::SurveyRequest req;
  std::uint64_t scene_seed = 0;
  double resolution_deg = 0.2;
  double heading_sigma_deg = 5;
  bool json = false;
};

int run_survey_command(SurveyArgs& a, CLI::App* cmd, const GlobalOptions& globals) {
  if (cmd->count("--scene-seed") > 0) a.req.scene_seed = a.scene_seed;
  a.req.scan.h_resolution = a.req.scan.v_resolution = a.resolution_deg * M_PI / 180;
  a.req.heading_sigma = a.heading_sigma_deg * M_PI / 180;
  JobRunner runner(globals, "sim survey");
  const auto r = jobs::run_survey(runner.engine(), a.req, runner.options());
  std::size_t fixes = 0;
  for (const auto& s : r.scans) fixes += s.gps_fix;
  if (a.json) {
    std::cout << nlohmann::json{{"store", a.req.store_path},     {"truth", r.truth_path},
                                {"scans", r.scans.size()},        {"positions_planned", r.positions_planned},
                                {"points", r.points},             {"gps_fixes", fixes},
                                {"time_s", r.report.wall_time_s}}
                     .dump()
              << "\n";
  } else {
    std::printf("%zu scans (%zu positions of %zu in free space; %zu with a GPS fix), %zu points, %.1f s\n",
                r.scans.size(), r.scans.size(), r.positions_planned, fixes, r.points, r.report.wall_time_s);
    std::printf("store %s, true poses in %s\n", a.req.store_path.c_str(), r.truth_path.c_str());
  }
  return 0;
}

}  // namespace

void register_sim_survey_command(CLI::App& sim, const GlobalOptions& globals) {
  auto a = std::make_shared<SurveyArgs>();
  auto& q = a->req;
  CLI::App* cmd = sim.add_subcommand(
      "survey", "Scan a site from a grid of positions (or given views) without driving, into a new scan store "
                "with the initial poses a field crew has; the true poses go to a JSON file beside it");
  cmd->add_option("SITE", q.site_path, "Site: as for `vantage mission`")->required();
  cmd->add_option("-o,--output", q.store_path, "Scan store to create (must not exist)")->required();
  cmd->add_option("--spacing", q.spacing, "Grid spacing (metres)")->check(CLI::Range(0.5, 1e6))->capture_default_str();
  cmd->add_option("--views", q.views_path,
                  "Scan at these positions instead of a grid: a Point FeatureCollection in the map's CRS (what "
                  "`vantage plan-views` writes)");
  cmd->add_option("--seed", q.seed, "Random seed of the scan, GPS and compass noise, the placement errors and "
                                    "the headings")
      ->capture_default_str();
  cmd->add_option("--scene-seed", a->scene_seed, "Seed of the generated scene (default: scene.json's)");
  cmd->add_option("--clearance", q.clearance, "Keep positions this far from buildings and obstacles (metres)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--placement-sigma", q.placement_sigma,
                  "The scanner stands this far from the planned position (Gaussian sigma per axis, metres); also "
                  "the stored sigma where GPS has no fix")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--heading-sigma", a->heading_sigma_deg,
                  "The stored heading sigma is at least this (degrees): the compass's own 1 deg leaves out its "
                  "bias near facades")
      ->check(CLI::Range(0.01, 180.0))
      ->capture_default_str();
  cmd->add_option("--max-scans", q.max_scans, "Refuse a survey of more positions than this (count)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--scan-resolution", a->resolution_deg,
                  "Angular step of the scanner in azimuth and elevation (degrees)")
      ->check(CLI::Range(0.01, 5.0))
      ->capture_default_str();
  cmd->add_option("--truth", q.truth_path, "Where to write the true poses (default: STORE.truth.json)");
  cmd->add_flag("--json", a->json,
                "Print one JSON object: store, truth, scans, positions_planned, points, gps_fixes, time_s");
  add_command(cmd, [a, cmd, &globals] { return run_survey_command(*a, cmd, globals); });
}

}  // namespace vantage::cli
