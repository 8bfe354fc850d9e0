// vantage nbv: one next-best-view decision from the voxel model (seed section 5).
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <numbers>

#include "commands.hpp"
#include "run_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/nbv_job.hpp"
#include "vantage/storage/pose.hpp"

namespace vantage::cli {

namespace {

struct NbvArgs {
  jobs::NbvRequest req;
  double max_grazing_deg = 90;
  double min_range = planning::NbvConfig{}.min_range, max_range = planning::NbvConfig{}.max_range;
  std::string from;
  double wifi_weight = 0;
  std::string site;
  bool json = false;
};

Point2 parse_xy(const std::string& text) {
  const auto v = parse_numbers(text, "--from", 2, 2, "X,Y in metres");
  return {v[0], v[1]};
}

int run_nbv(NbvArgs& a, const GlobalOptions& globals) {
  planning::NbvConfig& c = a.req.config;
  c.max_grazing = a.max_grazing_deg * std::numbers::pi / 180;
  c.min_range = a.min_range;
  c.max_range = a.max_range;
  if (!a.from.empty()) c.from = parse_xy(a.from);
  JobRunner runner(globals, "nbv");
  const auto r = jobs::next_best_view(runner.engine(), a.req, runner.options());
  const auto& n = r.nbv;
  if (!n.found) warn("no candidate position in the free space");
  if (a.json) {
    std::cout << nlohmann::json{{"best", {n.best_position.x(), n.best_position.y(), n.best_position.z()}},
                                {"gain", n.gain},
                                {"max_gain", n.max_gain},
                                {"score", n.score},
                                {"frontier", n.frontier},
                                {"candidates", n.candidates},
                                {"done", n.done},
                                {"voxel", r.voxel_size},
                                {"time_s", r.report.wall_time_s}}
                     .dump()
              << "\n";
  } else {
    std::printf("best view (%.2f, %.2f, %.2f) m: gain %lld, score %.3f; %zu frontier voxels, %zu candidates%s\n",
                n.best_position.x(), n.best_position.y(), n.best_position.z(), static_cast<long long>(n.gain), n.score,
                n.frontier, n.candidates, n.done ? "; done (best gain below --min-gain)" : "");
  }
  return 0;
}

}  // namespace

void register_nbv_command(CLI::App& app, const GlobalOptions& globals) {
  auto a = std::make_shared<NbvArgs>();
  CLI::App* cmd = app.add_subcommand("nbv", "Choose the next-best view from the voxel model and the site map");
  cmd->add_option("STORE", a->req.store_path, "Scan store file")->required();
  cmd->add_option("MAP", a->req.map_path, "Site map (GeoJSON or OSM XML)")->required();
  cmd->add_option("--grid", a->req.grid_path, "Voxel grid (.vdb from 'vantage integrate'); default: integrate STORE now");
  cmd->add_option("--voxel", a->req.voxel_size, "Voxel size when integrating STORE now (metres)")
      ->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--min-range", a->min_range, "Scanner minimum range (metres)")->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--max-range", a->max_range, "Scanner maximum range (metres)")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--scanner-height", a->req.config.scanner_height, "Scanner height above z = 0 (metres)")->capture_default_str();
  cmd->add_option("--robot-radius", a->req.robot_radius, "Clearance of candidates from obstacles (metres)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--height", a->req.height, "Top of the planning volume (metres); 0 = the grid's top")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--max-grazing", a->max_grazing_deg, "Maximum grazing angle (degrees, (0, 90]; 90 = off)")
      ->check(CLI::Range(1e-6, 90.0))->capture_default_str();
  cmd->add_flag("--grazing-weight", a->req.config.grazing_weight, "Weight each ray by cos(grazing angle) instead of counting 1");
  cmd->add_option("--overlap", a->req.config.overlap_weight, "Weight of the visible share of the seen model (>= 0; default 0)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--travel", a->req.config.travel_weight, "Weight against distance from --from (>= 0; default 0)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--from", a->from, "Current position X,Y (metres, map frame) for --travel; default none");
  cmd->add_option("--gps", a->req.config.localization_weight,
                  "Weight of the GPS sky view from building heights (localization preference, >= 0; default 0)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--wifi", a->wifi_weight,
                  "Weight of the WiFi coverage of --site (strongest access point; localization preference, >= 0; default 0)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--site", a->site, "Simulated site folder (site.geojson + scene.json with access points) for --wifi");
  cmd->add_option("--min-gain", a->req.config.min_gain, "Done when no candidate resolves this many frontier voxels (count)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--candidate-step", a->req.config.candidate_step,
                  "Distance between candidate positions in x and y (metres, rounded to whole voxels, at least one)")
      ->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--png", a->req.png_path, "Write the seed's Fig. 14 (ground-plane projection) as a PNG file");
  cmd->add_flag("--json", a->json, "Print one JSON summary object on stdout");
  add_command(cmd, [a, &globals] {
    a->req.gps_preference = a->req.config.localization_weight > 0;
    if (a->wifi_weight > 0) {
      if (a->req.gps_preference) throw bad_input("--gps and --wifi are exclusive: the localization term has one source");
      if (a->site.empty()) throw bad_input("--wifi needs --site SITE: the site whose scene places the access points");
      a->req.config.localization_weight = a->wifi_weight;
      a->req.wifi_site = a->site;
    }
    return run_nbv(*a, globals);
  });
}

}  // namespace vantage::cli
