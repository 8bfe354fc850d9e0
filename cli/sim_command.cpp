// vantage sim scan|scene|image: look at what the simulated robot sees (hw/ simulator).
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "run_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/hw/simulator.hpp"
#include "vantage/hw/site_scene.hpp"
#include "vantage/storage/point_io.hpp"
#include "vantage/storage/pose.hpp"

namespace vantage::cli {

namespace {

constexpr double kDeg = M_PI / 180;

struct Where {
  double x = 0, y = 0, heading = 0;  // metres, metres, radians
};

// "X,Y[,HEADING]": metres in the map's local frame, heading in degrees.
Where parse_at(const std::string& text) {
  const auto v = parse_numbers(text, "--at", 2, 3, "X,Y[,HEADING] (metres, metres, degrees)");
  return {v[0], v[1], v.size() == 3 ? v[2] * kDeg : 0.0};
}

struct Loaded {
  hw::SiteInput site;
  std::shared_ptr<hw::Scene> scene;
};

// Embree builds its BVH with TBB, so the build runs inside the engine's arena.
Loaded load(JobRunner& runner, const std::string& path, std::uint64_t seed, bool seed_given) {
  Loaded l;
  l.site = hw::load_site(path);
  if (seed_given) l.site.scene.seed = seed;
  runner.engine().execute(
      [&] { l.scene = std::make_shared<hw::Scene>(hw::build_scene_mesh(l.site.map, l.site.scene)); });
  return l;
}

void check_free(const Loaded& l, const Where& w) {
  if (const MapFeature* f = hw::obstacle_at(l.site.map, {w.x, w.y})) {
    throw bad_input("--at " + std::to_string(w.x) + "," + std::to_string(w.y) + " is inside " +
                        to_string(f->kind) + " '" + f->id + "' (feature " + std::to_string(f->source_index) + ")",
                    {.file = l.site.map.source_path});
  }
}

nlohmann::json pose_json(const Pose& pose) {
  const auto m = pose_to_row_major(pose);
  return std::vector<double>(m.begin(), m.end());
}

struct Common {
  std::string site;
  std::uint64_t seed = 1;
  bool json = false;
};

void add_common(CLI::App* cmd, Common& c) {
  cmd->add_option("SITE", c.site, "Site: a folder with site.geojson [+ scene.json], or a GeoJSON file")
      ->required();
  cmd->add_option("--seed", c.seed, "Random seed of the generated scene and the sensor noise "
                                    "(default: scene.json's seed, else 1)");
  cmd->add_flag("--json", c.json, "Print one JSON summary object on stdout");
}

struct ScanArgs : Common {
  std::string at, out, inject, truth;
  double h_fov = 360, v_min = -45, v_max = 60, h_res = 0.2, v_res = 0.2;
  double min_range = 0.5, max_range = 100, noise = 0.005, grazing = 70;
};

int run_scan(const ScanArgs& a, CLI::App* cmd, const GlobalOptions& globals) {
  const Where w = parse_at(a.at);
  const bool seed_given = cmd->count("--seed") > 0;
  JobRunner runner(globals, "sim scan");
  const Loaded l = load(runner, a.site, a.seed, seed_given);
  check_free(l, w);
  hw::SimConfig cfg;
  cfg.seed = seed_given ? a.seed : l.site.scene.seed;
  if (!a.inject.empty()) cfg.faults = hw::parse_faults(a.inject);
  hw::ScanSettings s;
  s.h_fov = a.h_fov * kDeg;
  s.v_min = a.v_min * kDeg;
  s.v_max = a.v_max * kDeg;
  s.h_resolution = a.h_res * kDeg;
  s.v_resolution = a.v_res * kDeg;
  s.min_range = a.min_range;
  s.max_range = a.max_range;
  s.range_noise = a.noise;
  s.max_grazing = a.grazing * kDeg;
  s.validate();
  hw::Simulator sim(l.scene, cfg, w.x, w.y, w.heading);
  hw::ScanResult r;
  const auto t0 = std::chrono::steady_clock::now();
  runner.engine().execute([&] { r = sim.scanner().scan(s); });
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!a.out.empty()) {
    if (r.cloud.empty()) throw bad_input("the scan has no points (nothing within range)", {.file = a.out});
    write_points(a.out, r.cloud);
  }
  if (!a.truth.empty()) hw::write_ground_truth(a.truth, sim);
  const Pose T = sim.scan_truth().back().T_world_scan;
  if (a.json) {
    std::cout << nlohmann::json{{"site", a.site}, {"out", a.out.empty() ? nlohmann::json() : nlohmann::json(a.out)},
                                {"points", r.cloud.size()}, {"rays", r.rays}, {"no_return", r.no_return},
                                {"grazing_dropped", r.grazing_dropped}, {"frame", "scanner"},
                                {"T_world_scan_true", pose_json(T)}, {"triangles", l.scene->mesh().triangle_count()},
                                {"duration_s", s.duration}, {"time_s", secs},
                                {"rays_per_s", secs > 0 ? r.rays / secs : 0.0}}
                     .dump()
              << "\n";
  }
  std::cerr << "scan at (" << w.x << ", " << w.y << "): " << r.cloud.size() << " points of " << r.rays
            << " rays (" << l.scene->mesh().triangle_count() << " triangles)"
            << (a.out.empty() ? "" : ", written to " + a.out) << "\n";
  return 0;
}

}  // namespace

void register_sim_command(CLI::App& app, const GlobalOptions& globals) {
  CLI::App* sim = app.add_subcommand("sim", "The site simulator: scans, scene and camera images of "
                                            "the simulated robot");
  sim->require_subcommand(1);

  auto sa = std::make_shared<ScanArgs>();
  CLI::App* scan = sim->add_subcommand("scan", "One simulated laser scan at a position (points in the "
                                               "scanner frame)");
  add_common(scan, *sa);
  scan->add_option("--at", sa->at, "Robot position X,Y[,HEADING]: metres in the map frame, degrees "
                                   "counter-clockwise from east (default heading 0)")
      ->required();
  scan->add_option("-o,--output", sa->out, "Point file to write: .ply, .pcd or .xyz (scanner frame)");
  scan->add_option("--truth", sa->truth, "Also write the ground truth (true poses, JSON) to this file");
  scan->add_option("--h-fov", sa->h_fov, "Horizontal field of view (degrees)")->capture_default_str();
  scan->add_option("--v-min", sa->v_min, "Lowest elevation (degrees)")->capture_default_str();
  scan->add_option("--v-max", sa->v_max, "Highest elevation (degrees)")->capture_default_str();
  scan->add_option("--h-res", sa->h_res, "Horizontal angular step (degrees)")->capture_default_str();
  scan->add_option("--v-res", sa->v_res, "Vertical angular step (degrees)")->capture_default_str();
  scan->add_option("--min-range", sa->min_range, "Minimum range (metres)")->capture_default_str();
  scan->add_option("--max-range", sa->max_range, "Maximum range (metres)")->capture_default_str();
  scan->add_option("--noise", sa->noise, "Gaussian range noise sigma (metres)")->capture_default_str();
  scan->add_option("--grazing", sa->grazing, "Maximum grazing angle from the normal (degrees)")
      ->capture_default_str();
  scan->add_option("--inject", sa->inject, "Faults: scanner-fail=P, scanner-timeout=P (probabilities), "
                                           "gps-off=A:B[;C:D]|all (robot-time seconds); default none");
  add_command(scan, [sa, scan, &globals] { return run_scan(*sa, scan, globals); });

  auto sc = std::make_shared<std::pair<Common, std::string>>();
  CLI::App* scene = sim->add_subcommand("scene", "Write the simulated scene (ground truth) as a PLY mesh");
  add_common(scene, sc->first);
  scene->add_option("-o,--output", sc->second, "PLY file to write (world frame, metres; a face "
                                               "property `object` indexes the scene's objects)")
      ->required();
  add_command(scene, [sc, scene, &globals] {
    JobRunner runner(globals, "sim scene");
    const Loaded l = load(runner, sc->first.site, sc->first.seed, scene->count("--seed") > 0);
    hw::write_scene_ply(sc->second, l.scene->mesh());
    const auto& m = l.scene->mesh();
    if (sc->first.json) {
      nlohmann::json kinds = nlohmann::json::object();
      for (const auto& o : m.objects) kinds[o.kind] = kinds.value(o.kind, 0) + 1;
      std::cout << nlohmann::json{{"site", sc->first.site}, {"out", sc->second},
                                  {"triangles", m.triangle_count()}, {"vertices", m.vertices.size()},
                                  {"objects", kinds}, {"access_points", m.access_points.size()}}
                       .dump()
                << "\n";
    }
    std::cerr << "wrote " << m.triangle_count() << " triangles of " << m.objects.size() << " objects to "
              << sc->second << "\n";
    return 0;
  });

  struct ImageArgs : Common {
    std::string at, out;
    hw::CameraModel camera;
  };
  auto ia = std::make_shared<ImageArgs>();
  CLI::App* image = sim->add_subcommand("image", "Render the omnidirectional camera's panorama (PNG)");
  add_common(image, *ia);
  image->add_option("--at", ia->at, "Robot position X,Y[,HEADING] (metres, metres, degrees)")->required();
  image->add_option("-o,--output", ia->out, "PNG file to write")->required();
  image->add_option("--time-of-day", ia->camera.time_of_day, "Local solar time (hours, 0-24)")
      ->capture_default_str();
  image->add_option("--overcast", ia->camera.overcast, "Cloud cover (0 clear to 1 overcast)")
      ->capture_default_str();
  image->add_option("--width", ia->camera.width, "Panorama width (pixels)")->capture_default_str();
  image->add_option("--height", ia->camera.height, "Panorama height (pixels)")->capture_default_str();
  add_command(image, [ia, image, &globals] {
    ia->camera.validate();
    const Where w = parse_at(ia->at);
    JobRunner runner(globals, "sim image");
    const Loaded l = load(runner, ia->site, ia->seed, image->count("--seed") > 0);
    check_free(l, w);
    hw::SimConfig cfg;
    cfg.camera = ia->camera;
    hw::Simulator sim(l.scene, cfg, w.x, w.y, w.heading);
    hw::RgbImage img;
    runner.engine().execute([&] { img = sim.camera().capture(); });
    hw::write_png(ia->out, img);
    if (ia->json) {
      std::cout << nlohmann::json{{"site", ia->site}, {"out", ia->out}, {"width", img.width},
                                  {"height", img.height}, {"time_of_day", ia->camera.time_of_day},
                                  {"overcast", ia->camera.overcast}}
                       .dump()
                << "\n";
    }
    std::cerr << "wrote a " << img.width << " x " << img.height << " panorama to " << ia->out << "\n";
    return 0;
  });

  register_sim_survey_command(*sim, globals);
}

}  // namespace vantage::cli
