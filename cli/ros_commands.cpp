// vantage store import-bag | export-bag: rosbag in and out (issue 18; ros/bag.hpp). Built
// only with the ROS bridge (VANTAGE_WITH_ROS).
#include <nlohmann/json.hpp>

#include <iostream>

#include "commands.hpp"
#include "run_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/hw/simulator.hpp"
#include "vantage/hw/site_scene.hpp"
#include "vantage/jobs/mission.hpp"
#include "vantage/ros/bag.hpp"
#include "vantage/ros/sim_node.hpp"

namespace vantage::cli {

namespace {

struct ImportBagArgs {
  std::string bag, store;
  ros::BagImportOptions options;
  bool json = false;
};

int run_import_bag(const ImportBagArgs& a) {
  const ros::BagImportResult r = ros::import_bag(a.bag, a.store, a.options);
  for (const std::string& note : r.notes) std::cerr << "note: " << note << "\n";
  std::uint64_t points = 0;
  nlohmann::json scans = nlohmann::json::array();
  for (const auto& s : r.scans) {
    points += s.points;
    scans.push_back({{"id", s.id}, {"stamp", s.stamp}, {"messages", s.messages}, {"points", s.points}});
  }
  std::cerr << "imported " << r.scans.size() << " scans (" << points << " points) from " << r.messages
            << " clouds on " << a.options.cloud_topic << "; " << r.skipped_moving << " taken while moving and "
            << r.skipped_no_pose << " without a pose skipped";
  if (r.dropped_invalid) std::cerr << ", " << r.dropped_invalid << " invalid points dropped";
  std::cerr << "\n";
  if (a.json)
    std::cout << nlohmann::json{{"store", a.store},
                                {"bag", a.bag},
                                {"scans", scans},
                                {"messages", r.messages},
                                {"skipped_moving", r.skipped_moving},
                                {"skipped_no_pose", r.skipped_no_pose},
                                {"dropped_invalid", r.dropped_invalid},
                                {"notes", r.notes}}
                     .dump()
              << "\n";
  return 0;
}

struct ExportBagArgs {
  std::string store, bag;
  ros::BagExportOptions options;
  bool initial = false, json = false;
};

int run_export_bag(ExportBagArgs a) {
  a.options.registered = !a.initial;
  const ros::BagExportResult r = ros::export_bag(a.store, a.bag, a.options);
  std::cerr << "wrote " << r.scans << " scans (" << r.points << " points, " << r.registered_poses
            << " at their registered pose) to " << a.bag << " on " << a.options.cloud_topic << " and /tf";
  if (r.restamped) std::cerr << "; " << r.restamped << " without a usable acquisition time stamped 1 s after the scan before";
  std::cerr << "\n";
  if (a.json)
    std::cout << nlohmann::json{{"bag", a.bag},         {"scans", r.scans},      {"points", r.points},
                                {"registered_poses", r.registered_poses}, {"restamped", r.restamped}}
                     .dump()
              << "\n";
  return 0;
}

struct SimRosArgs {
  std::string site, at, config, scanner_mount;
  std::uint64_t seed = 1;
  double speed = 1.0, scan_step = 0.2, real_time = 0;
};

int run_sim_ros(const SimRosArgs& a, CLI::App* cmd, const GlobalOptions& globals) {
  ros::SimNodeOptions o;
  if (!a.config.empty()) o.names = ros::load_ros_config(a.config);
  o.speed = a.speed;
  o.real_time_factor = a.real_time;
  // The scanner a mission drives (jobs/mission.hpp), so that a mission over ROS scans as one
  // in process does; --scan-step as the mission's --scan-resolution.
  o.scan = jobs::MissionRequest::mission_scan_settings();
  if (cmd->count("--scan-step")) o.scan.h_resolution = o.scan.v_resolution = a.scan_step * M_PI / 180;
  o.scan.validate();
  const auto at = parse_numbers(a.at, "--at", 2, 3, "X,Y[,HEADING] (metres, metres, degrees)");
  if (!a.scanner_mount.empty()) {
    const auto m = parse_numbers(a.scanner_mount, "--scanner-mount", 5, 5, "X,Y,ROLL,PITCH,YAW (metres, degrees)");
    o.scanner_mount.linear() = (Eigen::AngleAxisd(m[4] * M_PI / 180, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(m[3] * M_PI / 180, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(m[2] * M_PI / 180, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
    o.scanner_mount.translation() = Eigen::Vector3d(m[0], m[1], 0);
  }
  JobRunner runner(globals, "sim ros");
  hw::SiteInput site = hw::load_site(a.site);
  // The mission's one geometry (mission_setup.cpp): footprints dissolved as it does them.
  dissolve_footprints(site.map, hw::SimConfig{}.width());
  // The robot a mission with this seed drives (jobs/mission.hpp): the scene is the site's
  // own (scene.json's seed), the seed is the sensor noise's, as in `vantage mission`.
  const hw::SimConfig cfg = jobs::mission_sim_config(cmd->count("--seed") ? a.seed : 1);
  std::shared_ptr<hw::Scene> scene;
  runner.engine().execute([&] { scene = std::make_shared<hw::Scene>(hw::build_scene_mesh(site.map, site.scene)); });
  if (const MapFeature* f = hw::obstacle_at(site.map, {at[0], at[1]}))
    throw bad_input("--at " + a.at + " is inside " + to_string(f->kind) + " '" + f->id + "'", {.file = site.map.source_path});
  hw::Simulator sim(scene, cfg, at[0], at[1], at.size() == 3 ? at[2] * M_PI / 180 : 0.0);
  o.ready = [&] {
    std::cerr << "serving the simulated robot on " << o.names.move_base_action << ", " << o.names.scan_service << ", "
              << o.names.cloud_topic << " and " << o.names.odom_topic << " (Ctrl-C stops)" << std::endl;
  };
  runner.engine().execute([&] { ros::serve_simulator(sim, site.map.frame, o, *runner.options().cancel.flag()); });
  return 0;
}

}  // namespace

void register_ros_commands(CLI::App& app, const GlobalOptions& globals) {
  if (CLI::App* sim = app.get_subcommand("sim")) {
    auto a = std::make_shared<SimRosArgs>();
    CLI::App* cmd = sim->add_subcommand(
        "ros", "Serve the simulated robot over ROS 1 (move_base action, scan service, PointCloud2, odometry, tf, "
               "NavSatFix, Imu, Image, WiFi) on the ROS master of ROS_MASTER_URI, with the simulator's clock as ROS "
               "time; for `vantage mission --robot ros` and RViz");
    cmd->add_option("SITE", a->site, "Site: a folder with site.geojson [+ scene.json], or a GeoJSON or OSM file")
        ->required();
    cmd->add_option("--at", a->at, "Where the robot starts: X,Y[,HEADING] (metres in the map's frame, degrees)")
        ->required();
    cmd->add_option("--seed", a->seed, "Random seed of the sensor noise, as `vantage mission --seed` (default 1); the "
                                       "scene is the site's own");
    cmd->add_option("--config", a->config, "ROS names and timeouts (JSON; docs/ros.md)");
    cmd->add_option("--speed", a->speed, "Driving speed along a goal's path (m/s)")->capture_default_str();
    cmd->add_option("--real-time", a->real_time,
                    "Robot seconds per wall second while driving (1: real time); 0: as fast as it computes; the "
                    "parameter /vantage_sim/real_time_factor overrides it at each goal")
        ->capture_default_str();
    cmd->add_option("--scanner-mount", a->scanner_mount,
                    "The scanner's mount on base_link besides its height: X,Y,ROLL,PITCH,YAW (metres, degrees); its "
                    "tf and its clouds say so, as a driver of a scanner mounted so would (default: on the axis)");
    cmd->add_option("--scan-step", a->scan_step,
                    "Scanner step of the Trigger scan service, in azimuth and elevation (degrees; default: the "
                    "mission's, as its --scan-resolution); a scan asked with settings (vantage_msgs/Scan) uses its own");
    add_command(cmd, [a, cmd, &globals] { return run_sim_ros(*a, cmd, globals); });
  }
  CLI::App* store = app.get_subcommand("store");

  auto imp = std::make_shared<ImportBagArgs>();
  CLI::App* import = store->add_subcommand(
      "import-bag", "Add a rosbag's recorded clouds (sensor_msgs/PointCloud2) as scans, one per stop-and-scan or "
                    "time window, each with its initial pose from tf, odometry or GPS; all or none are added");
  import->add_option("BAG", imp->bag, "ROS 1 bag file")->required();
  import->add_option("STORE", imp->store, "Store file (created when missing)")->required();
  import->add_option("--cloud-topic", imp->options.cloud_topic, "The clouds' topic (sensor_msgs/PointCloud2)")
      ->required();
  import->add_option("--pose-from", imp->options.pose_from,
                     "tf:FRAME (the cloud's frame in FRAME from /tf), odom:TOPIC (nav_msgs/Odometry) or gps:TOPIC "
                     "(sensor_msgs/NavSatFix; no heading)")
      ->capture_default_str();
  import->add_option("--scan-by", imp->options.scan_by,
                     "stop: one scan per stop (clouds while the robot is at rest at one place; clouds while it moves "
                     "are skipped); time:S: one scan per S seconds of clouds")
      ->capture_default_str();
  import->add_option("--rest-translation", imp->options.rest_translation,
                     "Metres the pose may move within 0.5 s of a cloud for the robot to count as at rest")
      ->capture_default_str();
  import->add_option("--min-points", imp->options.min_points, "A scan with fewer points is skipped")
      ->capture_default_str();
  import->add_flag("--json", imp->json, "Print one JSON summary object on stdout");
  add_command(import, [imp] { return run_import_bag(*imp); });

  auto exp = std::make_shared<ExportBagArgs>();
  CLI::App* export_cmd = store->add_subcommand(
      "export-bag", "Write every scan as a sensor_msgs/PointCloud2 with its pose (registered, else initial) on /tf");
  export_cmd->add_option("STORE", exp->store, "Scan store file (only read)")->required();
  export_cmd->add_option("BAG", exp->bag, "Bag to create (must not exist)")->required();
  export_cmd->add_option("--cloud-topic", exp->options.cloud_topic, "Topic of the clouds")->capture_default_str();
  export_cmd->add_option("--world-frame", exp->options.world_frame, "Parent frame of the poses on /tf")
      ->capture_default_str();
  export_cmd->add_option("--scan-frame", exp->options.scan_frame, "The clouds' frame_id")->capture_default_str();
  export_cmd->add_flag("--initial", exp->initial, "Write the initial poses, not the registered ones");
  export_cmd->add_flag("--json", exp->json, "Print one JSON summary object on stdout");
  add_command(export_cmd, [exp] { return run_export_bag(*exp); });
}

}  // namespace vantage::cli
