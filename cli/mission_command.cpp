// vantage mission: autonomous modeling of a site end to end (issue 9; the main job).
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <tuple>

#include "commands.hpp"
#ifdef VANTAGE_WITH_ROS
#include "vantage/ros/mission_publisher.hpp"
#include "vantage/ros/ros_robot.hpp"
#endif
#include "run_support.hpp"
#include "vantage/jobs/mission.hpp"

namespace vantage::cli {

namespace {

/// A fraction as a percentage, as short as it is exact (0.0005: "0.05").
std::string percent_text(double fraction) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", 100 * fraction);
  return b;
}

struct MissionArgs {
  jobs::MissionRequest req;
  std::string robot = "sim";
  bool publish = false;
  bool json = false;
  std::function<void()> apply_settings;
};

/// A small text file read whole; BadInput naming it when it cannot be read.
std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw bad_input("cannot read the file: " + std::string(std::strerror(errno)), {.file = path});
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw bad_input("cannot read the file", {.file = path});
  return s.str();
}

/// The progress display on stderr: one line redrawn on a terminal, otherwise a line per
/// view and per step of the delivery (pose graph, mesh, baseline, ceiling, report), so
/// that logs stay short and still say which phase a run reached.
std::function<void(const jobs::MissionProgress&)> progress_display() {
  const bool tty = ::isatty(STDERR_FILENO);
  auto last = std::make_shared<std::tuple<int, int, std::string>>(-1, -1, "");
  return [tty, last](const jobs::MissionProgress& p) {
    std::string where = p.stage == 0 ? "model" : "stage " + std::to_string(p.stage);
    if (p.view > 0) {
      where += ", view " + std::to_string(p.view);
      if (p.of > 0) where += " of " + std::to_string(p.of);
    }
    if (tty) {
      std::cerr << "\r" << where << ": " << p.doing << "\033[K" << std::flush;
    } else if (const auto now = std::make_tuple(p.stage, p.view, p.stage == 0 ? p.doing : std::string());
               *last != now) {
      *last = now;
      std::cerr << where << ": " << p.doing << "\n";
    }
  };
}

/// --robot: "sim" (the in-process simulator), "ros" or "ros:FILE" (ros/ros_robot.hpp).
void choose_robot(MissionArgs& a) {
  if (a.robot == "sim") return;
  if (a.robot != "ros" && a.robot.rfind("ros:", 0) != 0)
    throw bad_input("--robot '" + a.robot + "': expected sim, ros or ros:CONFIG.json");
  // The faults and the unmapped obstacles are the in-process simulator's; over ROS they
  // would silently not happen.
  if (!a.req.inject.empty())
    throw bad_input("--inject works on the in-process simulator (--robot sim); a robot behind ROS has faults of its own");
#ifdef VANTAGE_WITH_ROS
  const ros::RosConfig config = a.robot == "ros" ? ros::RosConfig{} : ros::load_ros_config(a.robot.substr(4));
  a.req.robot = [config](const SiteMap& map, const Point2& start) -> std::unique_ptr<hw::Robot> {
    char at[80];
    std::snprintf(at, sizeof at, "%.17g,%.17g", start.x(), start.y());
    const char* master = ::getenv("ROS_MASTER_URI");
    std::cerr << "robot: over ROS at " << (master ? master : "http://localhost:11311") << "; the mission starts from "
              << at << " (put the robot down there)" << std::endl;
    return std::make_unique<ros::RosRobot>(config, map.frame);
  };
#else
  throw bad_input("--robot " + a.robot + ": this vantage was built without ROS (VANTAGE_WITH_ROS)");
#endif
}

#ifdef VANTAGE_WITH_ROS
/// --publish: the mission's steps on ROS topics for RViz (ros/mission_publisher.hpp).
class RosObserver final : public jobs::MissionObserver {
 public:
  void planned(const std::vector<Point2>& tour) override { pub_.tour(tour); }
  void driving(const std::vector<Point2>& path) override { pub_.path(path); }
  void scanned(std::int64_t id, const Pose& T, const PointCloud& points) override { pub_.scan(id, T, points); }
  void model(const PointCloud& occupied, const PointCloud& frontier, double voxel) override {
    pub_.voxels(occupied, frontier, voxel);
  }
  void next_best_view(const std::vector<Eigen::Vector3d>& where, const std::vector<std::int64_t>& gains,
                      const std::vector<double>& scores, const std::optional<Eigen::Vector3d>& chosen) override {
    pub_.candidates(where, gains, scores, chosen);
  }

 private:
  ros::MissionPublisher pub_;
};
#endif

int run_mission_command(MissionArgs& a, const GlobalOptions& globals) {
  a.apply_settings();
  choose_robot(a);
  // The observer goes when the command ends: its ROS publishers unadvertise through
  // roscpp, and kept in `a` until the exit they outlived roscpp's own statics (a use
  // after free that ASan found in RosMission.PublishShows...).
  struct ReleaseObserver {
    jobs::MissionRequest& req;
    ~ReleaseObserver() { req.observer.reset(); }
  } release_observer{a.req};
  if (a.publish) {
#ifdef VANTAGE_WITH_ROS
    a.req.observer = std::make_shared<RosObserver>();
#else
    throw bad_input("--publish: this vantage was built without ROS (VANTAGE_WITH_ROS)");
#endif
  }
  JobRunner runner(globals, "mission");
  a.req.on_progress = progress_display();
  const jobs::MissionResult r = jobs::run_mission(runner.engine(), a.req, runner.options());
  if (::isatty(STDERR_FILENO)) std::cerr << "\r\033[K";
  if (a.json) std::cout << r.summary_json << "\n";
  if (!r.finished) {
    std::cerr << "vantage: mission stopped after its current step; continue it with "
                 "'vantage mission --resume "
              << a.req.site << " -o " << a.req.out_dir << "'\n";
    // 128 + the signal, as a shell reports a process the signal ended: 130 for SIGINT,
    // 143 for SIGTERM.
    return 128 + (runner.stop_signal() ? runner.stop_signal() : SIGINT);
  }
  std::fprintf(stderr,
               "mission: %d + %d views, %.0f m driven, surface coverage %.1f %% (%s); wrote %s\n",
               r.stage1_views, r.stage2_views, r.distance_m, 100 * r.surface_coverage,
               r.stop_reason.c_str(), a.req.out_dir.c_str());
  return 0;
}

}  // namespace

std::function<void()> add_mission_settings(CLI::App* cmd, jobs::MissionRequest& q) {
  // The flags that set MissionConfig keys win over --config, in whatever order given.
  struct Overrides {
    std::string file;
    std::optional<double> min_gain_m2, stall_gain;
    std::optional<int> stop_unscanned, stall_views;
  };
  auto o = std::make_shared<Overrides>();
  cmd->add_option("--config", o->file,
                  "MissionConfig overrides: a JSON file of groups and keys (--print-config lists them)");
  cmd->add_flag_callback(
      "--print-config",
      [] {
        std::cout << jobs::MissionConfig::describe();
        throw CLI::Success();
      },
      "Print every MissionConfig key with its default, unit and meaning, and exit");
  cmd->add_option("--max-views", q.max_views, "Budget: views in both stages together (count; 0 = no limit)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--max-distance", q.max_distance, "Budget: distance driven (metres; 0 = no limit)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--time-limit", q.time_limit, "Budget: wall-clock time (seconds; 0 = no limit)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--voxel", q.voxel_size, "Voxel size of the stage-2 model (metres)")->capture_default_str();
  const jobs::MissionConfig::Stage2 d2;
  cmd->add_option_function<double>(
         "--min-gain", [o](double v) { o->min_gain_m2 = v; },
         "Stage 2 stops when the best view resolves less frontier (m^2; default " + std::to_string(d2.min_gain_m2) + ")")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option_function<int>(
         "--stop-unscanned", [o](int v) { o->stop_unscanned = v; },
         "Stage 2 stops after this many views in a row that could not be scanned (count; default " +
             std::to_string(d2.max_unscanned_in_row) + ")")
      ->check(CLI::PositiveNumber);
  cmd->add_option_function<int>(
         "--stall-views", [o](int v) { o->stall_views = v; },
         "Stage 2 stops when its last N scans together grow the seen facade by less than --stall-gain (count; 0 = "
         "off; default " + std::to_string(d2.stall_views) + ")")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option_function<double>(
         "--stall-gain", [o](double percent) { o->stall_gain = percent / 100; },
         "Growth of the seen facade (occupied voxels within stage2.facade_margin_m of a mapped wall) the last "
         "--stall-views scans must make (percent; default " + percent_text(d2.stall_gain) + ")")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--samples", q.samples, "Stage-1 candidate samples (count; the seed's method, also as --compare-baseline's baseline, draws stage1.seed_samples)")->capture_default_str();
  cmd->add_option_function<double>(
         "--scan-resolution",
         [&q](double deg) {
           q.scan.h_resolution = q.scan.v_resolution = deg * M_PI / 180;
         },
         "Angular step of the scanner in azimuth and elevation (degrees; default 0.2)")
      ->check(CLI::Range(0.01, 5.0));
  cmd->add_option("--inject", q.inject,
                  "Faults: scanner-fail=P, scanner-timeout=P (probabilities), gps-off=A:B[;C:D]|all (robot seconds), "
                  "block=N (unmapped obstacles on the first N legs of the tour); comma-separated");
  cmd->add_option("--cache-dir", q.cache_dir,
                  "Folder of the per-site cache of the facade coverage ceiling (default: $VANTAGE_CACHE_DIR, "
                  "$XDG_CACHE_HOME/vantage or ~/.cache/vantage)");
  return [o, &q] {
    if (!o->file.empty()) q.config.merge_json_text(read_text(o->file), o->file);
    auto& s2 = q.config.stage2;
    if (o->min_gain_m2) s2.min_gain_m2 = *o->min_gain_m2;
    if (o->stop_unscanned) s2.max_unscanned_in_row = *o->stop_unscanned;
    if (o->stall_views) s2.stall_views = *o->stall_views;
    if (o->stall_gain) s2.stall_gain = *o->stall_gain;
  };
}

void register_mission_command(CLI::App& app, const GlobalOptions& globals) {
  auto a = std::make_shared<MissionArgs>();
  auto& q = a->req;
  CLI::App* cmd = app.add_subcommand(
      "mission", "Model a site autonomously: plan, drive, scan, register, integrate, next-best views");
  cmd->add_option("SITE", q.site, "Site: a folder with site.geojson [+ scene.json], or a map file (.geojson, .osm; scene.json beside it is used)")->required();
  cmd->add_option("-o,--output", q.out_dir, "Output folder (site.vantage, voxels.vdb, model.ply, cloud.ply, summary.json, report.html)")
      ->required();
  cmd->add_option("--seed", q.seed, "Random seed of the plan, the scene's noise and every choice")->capture_default_str();
  a->apply_settings = add_mission_settings(cmd, q);
  cmd->add_flag("--resume", q.resume, "Continue the mission in the output folder from its last completed step");
  cmd->add_flag("--compare-baseline", q.compare_baseline,
                "Also measure stage 1 alone and the seed's method (random samples, greedy tour)");
  cmd->add_option("--method", q.method,
                  "vantage (both stages), stage1 (stage 1 alone) or seed (the seed's method as written: uniform "
                  "samples' greedy cover, no stage 2); the same robot, noise and registration")
      ->check(CLI::IsMember({"vantage", "stage1", "seed"}))
      ->capture_default_str();
  cmd->add_option("--robot", a->robot,
                  "The robot: sim (the simulator, in process), ros or ros:CONFIG.json (a robot behind ROS 1 on "
                  "ROS_MASTER_URI, e.g. `vantage sim ros`; docs/ros.md)")
      ->capture_default_str();
  cmd->add_flag("--publish", a->publish,
                "Publish the tour, the paths, each scan, the voxel model and the next-best-view candidates on ROS "
                "topics for RViz (examples/rviz/vantage.rviz; docs/ros.md)");
  cmd->add_flag("--json", a->json, "Print summary.json on stdout");
  add_command(cmd, [a, &globals] { return run_mission_command(*a, globals); });
}

}  // namespace vantage::cli
