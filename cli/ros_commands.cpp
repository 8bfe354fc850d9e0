// vantage store import-bag | export-bag: rosbag in and out (issue 18; ros/bag.hpp). Built
// only with the ROS bridge (VANTAGE_WITH_ROS).
#include <nlohmann/json.hpp>

#include <iostream>

#include "commands.hpp"
#include "vantage/ros/bag.hpp"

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

}  // namespace

void register_ros_commands(CLI::App& app, const GlobalOptions& /*globals*/) {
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
