// Setting a mission up: the output folder, the site and its simulated scene, the plan
// of stage 1 (views and tour), the robot, the store; or all of it from the checkpoint.
#include <cmath>
#include <filesystem>
#include <sstream>

#include "mission_context.hpp"
#include "mission_localize.hpp"
#include "mission_model.hpp"
#include "mission_regions.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/localize_job.hpp"
#include "vantage/planning/tour.hpp"
#include "vantage/planning/view_planner.hpp"

namespace vantage::jobs::mission {

namespace fs = std::filesystem;

Paths::Paths(const std::string& out_dir)
    : out(out_dir),
      store((fs::path(out_dir) / kDefaultStoreName).string()),
      voxels((fs::path(out_dir) / "voxels.vdb").string()),
      mesh((fs::path(out_dir) / "model.ply").string()),
      cloud((fs::path(out_dir) / "cloud.ply").string()),
      summary((fs::path(out_dir) / "summary.json").string()),
      report((fs::path(out_dir) / "report.html").string()),
      nbv_dir((fs::path(out_dir) / "nbv").string()) {}

MissionFaults parse_mission_faults(const std::string& spec) {
  MissionFaults out;
  std::string sim_spec;
  std::stringstream items(spec);
  std::string item;
  while (std::getline(items, item, ',')) {
    if (item.rfind("block=", 0) == 0) {
      const std::string v = item.substr(6);
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || n < 0 || n > 1000)
        throw bad_input("--inject: block=N needs a whole number of obstacles 0..1000, got '" + v + "'");
      out.block = static_cast<int>(n);
    } else if (!item.empty()) {
      if (!sim_spec.empty()) sim_spec += ',';
      sim_spec += item;
    }
  }
  out.sim = hw::parse_faults(sim_spec);
  return out;
}

Context::Context(const MissionRequest& r, Engine& e, const RunOptions& o)
    : request(r), engine(e), options(o), paths(r.out_dir) {}
Context::~Context() = default;

}  // namespace vantage::jobs::mission

namespace vantage::jobs {

hw::SimConfig mission_sim_config(std::uint64_t seed) {
  hw::SimConfig sim;
  sim.seed = seed;
  const LocalizeDbRequest references;  // the region check's panoramas match the references'
  sim.camera.width = references.image_width;
  sim.camera.height = references.image_height;
  sim.camera.time_of_day = mission::kMissionTimeOfDay;
  return sim;
}

}  // namespace vantage::jobs

namespace vantage::jobs::mission {

std::optional<Point2> Context::true_position() const {
  const auto T = robot->ground_truth();
  return T ? std::optional<Point2>(T->translation().head<2>()) : std::nullopt;
}

std::optional<Pose> Context::true_scan_pose() const {
  if (sim) return sim->scan_truth().back().T_world_scan;
  auto T = robot->ground_truth();  // at rest: where it stood during the scan
  if (T) T->translation().z() += robot->scanner().mount_height();
  return T;
}

double Context::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
}

void Context::progress(int stage, int view, int of, const std::string& doing) const {
  if (request.on_progress) request.on_progress({stage, view, of, doing});
}

void Context::rebuild_navigation() {
  const double radius = (sim ? sim->config() : hw::SimConfig{}).drive_clearance();
  roadmap = std::make_unique<planning::Roadmap>(planning::Roadmap::build(map, {.robot_radius = radius}));
  std::uint32_t component = roadmap->main_component();
  if (localizer) {
    const auto est = localizer->estimate();
    try {
      const auto at = roadmap->attach("from", Point2(est.x, est.y));
      if (at.vertex != planning::Roadmap::kNoVertex) component = roadmap->components()[at.vertex];
    } catch (const Error&) {
      // too near an obstacle just put down: the main component it is
    }
  }
  const planning::Roadmap* rm = roadmap.get();
  planning_scene = std::make_unique<planning::PlanningScene>(
      map, radius, request.scan.max_range, [rm, component](const Point2& p) { return rm->reaches(p, component); });
}

int Context::views_attempted() const {
  int n = 0;
  for (const auto& v : state.views) n += v.index >= 0;  // unreachable ones were never tried
  return n;
}

std::string Context::budget_spent() const {
  if (request.max_views > 0 && views_attempted() >= request.max_views)
    return "view budget spent (" + std::to_string(request.max_views) + " views)";
  if (request.max_distance > 0 && state.distance_m >= request.max_distance)
    return "distance budget spent (" + std::to_string(static_cast<int>(request.max_distance)) + " m)";
  if (request.time_limit > 0 && elapsed_s() >= request.time_limit)
    return "time limit reached (" + std::to_string(static_cast<int>(request.time_limit)) + " s)";
  return {};
}

namespace {

/// What a resume must agree on with the mission it continues.
std::string request_key(const MissionRequest& r) {
  std::ostringstream k;
  k << "seed=" << r.seed << ";voxel=" << r.voxel_size << ";inject=" << r.inject
    << ";samples=" << r.samples << ";h_res=" << r.scan.h_resolution
    << ";v_res=" << r.scan.v_resolution << ";range=" << r.scan.max_range;
  if (r.method != "vantage") k << ";method=" << r.method;  // older checkpoints name none
  return k.str();
}

}  // namespace

planning::InitialViewConfig stage1_view_config(const MissionRequest& request) {
  planning::InitialViewConfig cfg;
  cfg.samples = static_cast<std::size_t>(request.samples);
  cfg.seed = request.seed;
  cfg.scanner.max_range = std::min(request.scan.max_range, request.config.stage1.planner_range_m);
  cfg.scanner.min_range = request.scan.min_range;
  cfg.robot_radius = hw::SimConfig{}.drive_clearance();
  cfg.smallest_cover = request.config.stage1.smallest_cover;
  if (request.method == "seed") seed_method_views(cfg, request);
  return cfg;
}

void seed_method_views(planning::InitialViewConfig& cfg, const MissionRequest& request) {
  // As written: the uniform samples' greedy cover, with the baseline's own range.
  cfg.targeted_rounds = 0;
  cfg.improve = false;
  cfg.smallest_cover = false;
  cfg.samples = static_cast<std::size_t>(request.config.stage1.seed_samples);
  cfg.scanner.max_range = std::min(request.scan.max_range, request.config.stage1.seed_planner_range_m);
}

namespace {

/// Stage 1's plan: the initial views (seed 4.1) ordered as a tour (seed 4.2.3).
void plan_stage1(Context& ctx) {
  const auto t0 = std::chrono::steady_clock::now();
  const planning::InitialViewConfig cfg = stage1_view_config(ctx.request);
  planning::InitialViewResult plan;
  // On the planning scene: only where the robot can drive (Context::rebuild_navigation).
  ctx.engine.execute([&] { plan = planning::plan_initial_views(*ctx.planning_scene, cfg); });
  std::vector<Point2> views;
  for (const auto& v : plan.views) views.push_back(v.position);
  if (views.empty()) throw bad_input("the site has nothing to scan: no initial view", {.file = ctx.site.map.source_path});
  ctx.state.views_planned = views.size();
  planning::TourResult tour;
  ctx.engine.execute([&] { tour = planning::plan_tour(*ctx.roadmap, views.front(), views, {}); });
  for (std::size_t i : tour.order) ctx.state.tour.push_back(views[i]);
  if (ctx.request.observer) ctx.request.observer->planned(ctx.state.tour);
  for (const auto& [i, why] : tour.skipped) {
    ViewRecord v;
    v.index = -1;
    v.target = views[i];
    v.status = "skipped";
    v.skip_reason = "unreachable: " + why;
    ctx.state.views.push_back(v);  // reported, not counted against the budget's views
    ctx.state.count_fault("views_unreachable");
  }
  // block=N: a vehicle the map does not show, across the middle of each of the first
  // N legs of the tour (leg 0 starts at the first view itself, so legs 1..N).
  for (int k = 1; k <= ctx.faults.block && k < static_cast<int>(tour.legs.size()); ++k) {
    const auto& pts = tour.legs[k].points;
    if (pts.size() < 2) continue;
    double half = tour.legs[k].length_m / 2, run = 0;
    for (std::size_t i = 1; i < pts.size(); ++i) {
      const double seg = (pts[i] - pts[i - 1]).norm();
      if (run + seg >= half && seg > 0) {
        const Point2 at = pts[i - 1] + (pts[i] - pts[i - 1]) * ((half - run) / seg);
        const Point2 d = pts[i] - pts[i - 1];
        ctx.state.injected.push_back({{"at", point_json(at)}, {"heading", std::atan2(d.y(), d.x())}});
        break;
      }
      run += seg;
    }
  }
  ctx.state.add_time("plan", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

/// Where a person puts the robot down for a tour that starts at `first`: there, or the
/// nearest spot (rings of 0.25 m out to 5 m) with nothing of the scene within its radius
/// and stopping distance at body height. The map does not show the parked vehicles: a
/// robot put down against one (the quad, seed 3, planner range 60 m) could not turn
/// without being stopped, and every view was skipped. Scene truth, as the person sees it.
Point2 put_down_at(const hw::Scene& scene, const hw::SimConfig& sim, const Point2& first) {
  const double reach = sim.robot_radius + sim.safety;
  auto clear = [&](const Point2& p) {
    const double g = scene.ground_height(p.x(), p.y());
    for (double h : {sim.clearance + 0.05, 0.5 * sim.body_height, sim.body_height})
      for (int k = 0; k < 36; ++k) {
        hw::Ray r;
        r.origin = Eigen::Vector3f(p.x(), p.y(), g + h);
        r.direction = Eigen::Vector3f(std::cos(k * M_PI / 18), std::sin(k * M_PI / 18), 0);
        r.tfar = static_cast<float>(reach);
        const hw::Hit hit = scene.intersect(r);
        if (hit.hit() && scene.mesh().objects[hit.object].kind != "ground") return false;
      }
    return true;
  };
  if (clear(first)) return first;
  for (double r = 0.25; r <= 5.0; r += 0.25)
    for (int k = 0; k < 24; ++k) {
      const Point2 q = first + r * Point2(std::cos(k * M_PI / 12), std::sin(k * M_PI / 12));
      if (clear(q)) return q;
    }
  return first;
}

void build_world(Context& ctx) {
  hw::SceneDescription scene = ctx.site.scene;
  int n = 0;
  for (const auto& b : ctx.state.injected) {
    hw::VehicleSpec v;
    v.id = "injected-" + std::to_string(++n);
    v.at = {b.at("at").at(0).get<double>(), b.at("at").at(1).get<double>()};
    // Across the path: turned by 90 degrees, 4 m long so that it blocks the lane.
    v.heading = b.at("heading").get<double>() + M_PI / 2;
    v.size = Eigen::Vector3d(4.0, 1.8, 1.6);
    scene.vehicles.push_back(v);
  }
  ctx.scene = std::make_shared<hw::Scene>(hw::build_scene_mesh(ctx.site.map, scene));
  hw::SimConfig sim = mission_sim_config(ctx.request.seed);
  sim.faults = ctx.faults.sim;
  const Point2 start = put_down_at(*ctx.scene, sim, ctx.state.tour.front());
  ctx.robot_cfg = sim;
  if (ctx.request.robot) {
    // Another robot (ROS): put down where the simulated one would be, which is where the
    // mission's estimate starts.
    ctx.external = ctx.request.robot(ctx.site.map, start);
    ctx.robot = ctx.external.get();
  } else {
    ctx.sim = std::make_unique<hw::Simulator>(ctx.scene, sim, start.x(), start.y(), 0.0);
    ctx.robot = ctx.sim.get();
  }
  ctx.localizer = std::make_unique<Localizer>(*ctx.robot, localization::PlanarPose{start.x(), start.y(), 0},
                                              0.5, 3 * M_PI / 180);
}

/// The temporaries a killed run left (write_file_atomically's and the point writer's
/// `NAME.tmp.PID.N`) in the output folder and nbv/: the store's writer lock is this
/// process's now, so no other mission writes here.
void remove_leftover_temporaries(const Paths& paths) {
  auto digits = [](const std::string& s) { return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos; };
  for (const std::string& dir : {paths.out, paths.nbv_dir}) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      const std::size_t at = name.rfind(".tmp.");
      if (at == std::string::npos || at == 0 || !e.is_regular_file(ec)) continue;
      const std::string tail = name.substr(at + 5);
      const std::size_t dot = tail.find('.');
      if (dot != std::string::npos && digits(tail.substr(0, dot)) && digits(tail.substr(dot + 1)))
        fs::remove(e.path(), ec);
    }
  }
}

}  // namespace

void set_up(Context& ctx) {
  const MissionRequest& req = ctx.request;
  ctx.faults = parse_mission_faults(req.inject);
  const bool have_store = fs::exists(ctx.paths.store);
  if (req.resume && !have_store) {
    throw bad_input("no mission to resume here (no " + std::string(kDefaultStoreName) + ")",
                    {.file = req.out_dir});
  }
  if (!req.resume && have_store) {
    throw bad_input("already holds a mission (" + std::string(kDefaultStoreName) +
                        "); continue it with --resume or choose another folder",
                    {.file = req.out_dir});
  }
  ctx.site = hw::load_site(req.site);
  // One geometry for the planner and the simulated scene, cleaned once (issue 14).
  dissolve_footprints(ctx.site.map, hw::SimConfig{}.width());
  ctx.map = ctx.site.map;
  std::error_code ec;
  fs::create_directories(ctx.paths.nbv_dir, ec);
  if (ec) throw bad_input("cannot create the output folder: " + ec.message(), {.file = req.out_dir});

  if (req.resume) {
    ctx.store = std::make_unique<ScanStore>(ctx.paths.store);
    remove_leftover_temporaries(ctx.paths);
    const auto saved = ctx.store->checkpoint(kCheckpointKey);
    if (!saved) throw bad_input("the store holds no mission checkpoint", {.file = ctx.paths.store});
    ctx.state = state_from_text(*saved, ctx.paths.store);
    if (ctx.state.request_key != request_key(req)) {
      throw bad_input("the mission here was started with other settings (" + ctx.state.request_key +
                          "); resume it with the same --seed, --voxel and --inject",
                      {.file = ctx.paths.store});
    }
    if (!ctx.state.config.empty()) {  // checkpoints before MissionConfig hold none
      MissionConfig saved;
      saved.merge_json_text(ctx.state.config, ctx.paths.store);
      const std::vector<std::string> diff = saved.differences(req.config);
      if (!diff.empty()) {
        std::string what;
        for (const std::string& d : diff) what += (what.empty() ? "" : "; ") + d;
        throw bad_input("the mission here was started with another configuration (" + what +
                            "); resume it with the same --config",
                        {.file = ctx.paths.store});
      }
    }
    for (const auto& o : ctx.state.obstacles) {
      MapFeature f;
      f.kind = FeatureKind::obstacle;
      f.id = "found";
      f.polygon.outer = o.outline;
      add_obstacle(ctx.map, std::move(f));
    }
    ctx.rebuild_navigation();
    build_world(ctx);
    if (ctx.sim) ctx.sim->restore(ctx.state.sim);  // another robot is where it is
    ctx.localizer->load(ctx.state.filter);
  } else {
    ctx.rebuild_navigation();
    ctx.state.request_key = request_key(req);
    ctx.state.config = req.config.to_json_text();
    plan_stage1(ctx);
    build_world(ctx);
    ctx.store = std::make_unique<ScanStore>(ctx.paths.store, StoreOptions{.create_if_missing = true});
    remove_leftover_temporaries(ctx.paths);  // of a run killed before it made the store
    // Another mission started here at the same time and got the store first.
    if (ctx.store->checkpoint(kCheckpointKey))
      throw bad_input("already holds a mission (" + std::string(kDefaultStoreName) +
                          "); continue it with --resume or choose another folder",
                      {.file = req.out_dir});
    save_checkpoint(ctx);
  }
  ctx.model = std::make_unique<ModelBuilder>(ctx);
  ctx.regions = RegionCheck::open(ctx);
}

}  // namespace vantage::jobs::mission
