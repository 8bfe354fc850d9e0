// vantage localize: topological localization (seed section 4.2.4; issue 6): build-db
// collects reference panoramas and WiFi fingerprints over the site's regions, eval
// scores the image, WiFi and combined methods, coverage draws the seed's Fig. 12.
// wifi-eval (cli/localize_wifi_eval.cpp) scores WiFi matching on real data.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "run_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/localize_coverage_job.hpp"
#include "vantage/jobs/localize_job.hpp"
#include "vantage/storage/pose.hpp"

namespace vantage::cli {

namespace {

namespace loc = vantage::localization;

struct EvalArgs {
  jobs::LocalizeEvalRequest req;
  std::string illumination = "chromaticity-sky", distance = "chi-square";
  double image_weight = -1, wifi_weight = -1;
  bool json = false;
};

nlohmann::json method_json(const jobs::MethodAccuracy& m) {
  return {{"accuracy", m.accuracy}, {"correct", m.correct}, {"mean_confidence", m.mean_confidence}};
}

void print_confusion(const std::vector<std::string>& names, const std::vector<std::vector<int>>& c) {
  std::printf("confusion of the combined method (rows: true region, columns: chosen):\n%14s", "");
  for (std::size_t j = 0; j < names.size(); ++j) std::printf(" %4zu", j + 1);
  std::printf("\n");
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::printf("%2zu %-11.11s", i + 1, names[i].c_str());
    for (int v : c[i]) std::printf(" %4d", v);
    std::printf("\n");
  }
}

int run_eval(EvalArgs& a, const GlobalOptions& globals) {
  auto& h = a.req.image.histogram;
  h.illumination = loc::illumination_from_string(a.illumination);
  h.distance = loc::histogram_distance_from_string(a.distance);
  if (a.image_weight >= 0 || a.wifi_weight >= 0) {
    a.req.learn_fusion = false;
    a.req.fusion.image_weight = a.image_weight >= 0 ? a.image_weight : 1.0;
    a.req.fusion.wifi_weight = a.wifi_weight >= 0 ? a.wifi_weight : 1.0;
  }
  JobRunner runner(globals, "localize eval");
  const jobs::LocalizeEvalResult r = jobs::evaluate_localization(runner.engine(), a.req, runner.options());
  if (a.json) {
    nlohmann::json j{{"image", method_json(r.image)},
                     {"wifi", method_json(r.wifi)},
                     {"combined", method_json(r.combined)},
                     {"confusion", r.combined.confusion},
                     {"image_confusion", r.image.confusion},
                     {"wifi_confusion", r.wifi.confusion},
                     {"regions", r.regions},
                     {"queries", r.queries},
                     {"references", r.references},
                     {"lighting", {{"name", r.lighting.name}, {"time_of_day", r.lighting.time_of_day},
                                   {"overcast", r.lighting.overcast}}},
                     {"reference_lighting", {{"time_of_day", r.reference_lighting.time_of_day},
                                             {"overcast", r.reference_lighting.overcast}}},
                     {"fusion", {{"image_weight", r.fusion.config.image_weight},
                                 {"wifi_weight", r.fusion.config.wifi_weight},
                                 {"learned", a.req.learn_fusion},
                                 {"cv_accuracy", r.fusion.accuracy}}},
                     {"illumination", a.illumination},
                     {"distance", a.distance},
                     {"time_s", r.report.wall_time_s}};
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::printf("%zu queries in %zu regions under lighting '%s' (%.2f h, overcast %.2f); reference %.2f h, overcast %.2f\n",
              r.queries, r.regions.size(), r.lighting.name.c_str(), r.lighting.time_of_day, r.lighting.overcast,
              r.reference_lighting.time_of_day, r.reference_lighting.overcast);
  std::printf("image     %6.2f %%  (mean confidence %.2f)\n", 100 * r.image.accuracy, r.image.mean_confidence);
  std::printf("wifi      %6.2f %%  (mean confidence %.2f)\n", 100 * r.wifi.accuracy, r.wifi.mean_confidence);
  std::printf("combined  %6.2f %%  (mean confidence %.2f; weights image %.2f, wifi %.2f)\n", 100 * r.combined.accuracy,
              r.combined.mean_confidence, r.fusion.config.image_weight, r.fusion.config.wifi_weight);
  print_confusion(r.regions, r.combined.confusion);
  return 0;
}

void add_build_db(CLI::App& localize, const GlobalOptions& globals) {
  auto req = std::make_shared<jobs::LocalizeDbRequest>();
  auto json = std::make_shared<bool>(false);
  CLI::App* cmd = localize.add_subcommand(
      "build-db", "Collect reference panoramas and WiFi fingerprints over the site's regions (simulated robot)");
  cmd->add_option("SITE", req->site_path, "Site: a folder with site.geojson [+ scene.json], or a GeoJSON file")
      ->required();
  cmd->add_option("-o,--output", req->out_path, "Database file to write (format in localization_db.hpp)")->required();
  cmd->add_option("--seed", req->seed, "Seed of the reference poses and the WiFi noise")->capture_default_str();
  cmd->add_option("--spacing", req->spacing, "Reference grid spacing (metres)")->capture_default_str();
  cmd->add_option("--clearance", req->clearance, "Least distance of a reference from mapped obstacles (metres)")
      ->capture_default_str();
  cmd->add_option("--width", req->image_width, "Panorama width (pixels)")->capture_default_str();
  cmd->add_option("--height", req->image_height, "Panorama height (pixels)")->capture_default_str();
  cmd->add_option("--lighting", req->lighting,
                  "Reference lighting: noon, morning, afternoon, dawn, dusk, overcast, or HOUR[,OVERCAST]")
      ->capture_default_str();
  cmd->add_flag("--json", *json, "Print one JSON summary object on stdout");
  add_command(cmd, [req, json, &globals] {
    JobRunner runner(globals, "localize build-db");
    const jobs::LocalizeDbResult r = jobs::build_localization_db(runner.engine(), *req, runner.options());
    if (*json) {
      nlohmann::json per = nlohmann::json::object();
      for (std::size_t i = 0; i < r.regions.size(); ++i) per[r.regions[i]] = r.per_region[i];
      std::cout << nlohmann::json{{"out", req->out_path}, {"samples", r.samples}, {"regions", r.regions.size()},
                                  {"per_region", per}, {"access_points", r.access_points},
                                  {"time_s", r.report.wall_time_s}}
                       .dump()
                << "\n";
    }
    std::cerr << "wrote " << r.samples << " references in " << r.regions.size() << " regions (" << r.access_points
              << " access points) to " << req->out_path << "\n";
    return 0;
  });
}

void add_eval(CLI::App& localize, const GlobalOptions& globals) {
  auto a = std::make_shared<EvalArgs>();
  auto& h = a->req.image.histogram;
  CLI::App* cmd = localize.add_subcommand(
      "eval", "Region accuracy of the image, WiFi and combined methods at random poses under another lighting");
  cmd->add_option("SITE", a->req.site_path, "Site the database was built on")->required();
  cmd->add_option("--db", a->req.db_path, "Localization database from 'vantage localize build-db'")->required();
  cmd->add_option("--lighting", a->req.lighting,
                  "Query lighting: noon, morning, afternoon, dawn, dusk, overcast, or HOUR[,OVERCAST]")
      ->capture_default_str();
  cmd->add_option("--samples", a->req.samples, "Queries per region (count)")->capture_default_str();
  cmd->add_option("--seed", a->req.seed, "Seed of the query poses and sensor noise")->capture_default_str();
  cmd->add_option("--illumination", a->illumination, "Image normalisation: none, grey-world, chromaticity, equalise, chromaticity-sky")
      ->capture_default_str();
  cmd->add_option("--distance", a->distance, "Histogram distance: chi-square, hellinger, intersection")
      ->capture_default_str();
  cmd->add_option("--sectors", h.sectors, "Base azimuth sectors (rotation search step 360/N degrees)")
      ->capture_default_str();
  cmd->add_option("--levels", h.levels, "Pyramid levels (1, 2, 4, ... sectors)")->capture_default_str();
  cmd->add_option("--bands", h.bands, "Elevation bands")->capture_default_str();
  cmd->add_option("--bins", h.bins, "Histogram bins per channel")->capture_default_str();
  cmd->add_option("--k", a->req.image.k, "Image neighbours that vote (count)")->capture_default_str();
  cmd->add_option("--wifi-k", a->req.wifi.k, "WiFi neighbours that vote (count)")->capture_default_str();
  cmd->add_option("--image-weight", a->image_weight,
                  "Fusion exponent of the image probabilities (>= 0; default: learned by cross-validation)");
  cmd->add_option("--wifi-weight", a->wifi_weight,
                  "Fusion exponent of the WiFi probabilities (>= 0; default: learned by cross-validation)");
  cmd->add_flag("--json", a->json, "Print one JSON summary object on stdout");
  add_command(cmd, [a, &globals] { return run_eval(*a, globals); });
}

void add_coverage(CLI::App& localize, const GlobalOptions& globals) {
  auto req = std::make_shared<jobs::LocalizeCoverageRequest>();
  auto metric = std::make_shared<std::string>("strongest");
  auto json = std::make_shared<bool>(false);
  CLI::App* cmd = localize.add_subcommand(
      "coverage", "Draw the WiFi coverage of the site's free space (seed Fig. 12) as a PNG");
  cmd->add_option("SITE", req->site_path, "Site: a folder with site.geojson [+ scene.json], or a GeoJSON file")
      ->required();
  cmd->add_option("-o,--output", req->out_path, "PNG file to write")->required();
  cmd->add_option("--metric", *metric, "strongest (RSSI of the strongest access point, dBm) or count (access "
                                       "points heard)")
      ->capture_default_str();
  cmd->add_option("--cell", req->cell, "Grid cell size (metres)")->capture_default_str();
  cmd->add_option("--scale", req->scale, "Pixels per cell in the figure")->capture_default_str();
  cmd->add_flag("--json", *json, "Print one JSON summary object on stdout");
  add_command(cmd, [req, metric, json, &globals] {
    req->metric = jobs::coverage_metric_from_string(*metric);
    JobRunner runner(globals, "localize coverage");
    const jobs::LocalizeCoverageResult r = jobs::wifi_coverage(runner.engine(), *req, runner.options());
    if (*json) {
      std::cout << nlohmann::json{{"out", req->out_path}, {"metric", *metric}, {"cells", r.free_cells},
                                  {"min", r.min}, {"max", r.max}, {"mean", r.mean},
                                  {"access_points", r.access_points}, {"time_s", r.report.wall_time_s}}
                       .dump()
                << "\n";
    }
    std::cerr << "wrote the WiFi coverage (" << *metric << ", " << r.free_cells << " free cells) to " << req->out_path
              << "\n";
    return 0;
  });
}


// "X,Y[,HEADING]": metres in the map frame, heading in degrees.
void parse_at(const std::string& text, jobs::LocalizeQueryRequest& req) {
  // sscanf("%lf,%lf,%lf%c") took "1,2abc" and "1,2," as the point (1, 2).
  auto v = parse_numbers(text, "--at", 2, 3, "X,Y[,HEADING] (metres, metres, degrees)");
  v.resize(3, 0.0);
  req.x = v[0];
  req.y = v[1];
  req.heading = v[2] * M_PI / 180;
}

void add_query(CLI::App& localize, const GlobalOptions& globals) {
  auto req = std::make_shared<jobs::LocalizeQueryRequest>();
  auto at = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* cmd = localize.add_subcommand(
      "query", "Which region the robot is in at a pose, and how sure: image, WiFi and combined probabilities");
  cmd->add_option("SITE", req->site_path, "Site the database was built on")->required();
  cmd->add_option("--db", req->db_path, "Localization database from 'vantage localize build-db'")->required();
  cmd->add_option("--at", *at, "Robot pose X,Y[,HEADING] (metres, metres, degrees ccw from east; default heading 0)")
      ->required();
  cmd->add_option("--lighting", req->lighting,
                  "Lighting: noon, morning, afternoon, dawn, dusk, overcast, or HOUR[,OVERCAST]")
      ->capture_default_str();
  cmd->add_option("--seed", req->seed, "Seed of the WiFi noise")->capture_default_str();
  auto weights = std::make_shared<std::pair<double, double>>(-1, -1);
  cmd->add_option("--image-weight", weights->first,
                  "Fusion exponent of the image probabilities (>= 0; default: learned by cross-validation)");
  cmd->add_option("--wifi-weight", weights->second,
                  "Fusion exponent of the WiFi probabilities (>= 0; default: learned by cross-validation)");
  cmd->add_flag("--json", *json, "Print one JSON summary object on stdout");
  add_command(cmd, [req, at, json, weights, &globals] {
    parse_at(*at, *req);
    if (weights->first >= 0 || weights->second >= 0) {
      req->settings.learn_fusion = false;
      req->settings.fusion.image_weight = weights->first >= 0 ? weights->first : 1.0;
      req->settings.fusion.wifi_weight = weights->second >= 0 ? weights->second : 1.0;
    }
    JobRunner runner(globals, "localize query");
    const jobs::LocalizeQueryResult r = jobs::localize_at(runner.engine(), *req, runner.options());
    const auto& a = r.answer;
    const std::string truth = r.true_region >= 0 ? r.regions[static_cast<std::size_t>(r.true_region)] : "";
    if (*json) {
      nlohmann::json per = nlohmann::json::array();
      for (std::size_t i = 0; i < r.regions.size(); ++i)
        per.push_back({{"region", r.regions[i]}, {"image", a.image.probability[i]}, {"wifi", a.wifi.probability[i]},
                       {"combined", a.combined.probability[i]}});
      std::cout << nlohmann::json{{"region", a.name}, {"probability", a.probability},
                                  {"image", r.regions[static_cast<std::size_t>(a.image.best)]},
                                  {"wifi", r.regions[static_cast<std::size_t>(a.wifi.best)]},
                                  {"true", truth.empty() ? nlohmann::json() : nlohmann::json(truth)},
                                  {"probabilities", per}}
                       .dump()
                << "\n";
      return 0;
    }
    std::printf("region %s (probability %.3f; image says %s %.2f, wifi %s %.2f)%s%s\n", a.name.c_str(), a.probability,
                r.regions[static_cast<std::size_t>(a.image.best)].c_str(), a.image.confidence,
                r.regions[static_cast<std::size_t>(a.wifi.best)].c_str(), a.wifi.confidence,
                truth.empty() ? "" : "; truly in ", truth.c_str());
    return 0;
  });
}

}  // namespace

void register_localize_command(CLI::App& app, const GlobalOptions& globals) {
  CLI::App* localize = app.add_subcommand("localize", "Topological localization (WiFi fingerprints, images)");
  localize->require_subcommand(1);
  add_build_db(*localize, globals);
  add_eval(*localize, globals);
  add_coverage(*localize, globals);
  add_query(*localize, globals);
  add_localize_wifi_eval_command(*localize, globals);
}

}  // namespace vantage::cli
