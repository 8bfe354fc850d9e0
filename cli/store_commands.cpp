// vantage store import|ls|export|check: the scan store from the command line.
#include <nlohmann/json.hpp>

#include <iostream>

#include "commands.hpp"
#include "run_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/ingest_job.hpp"
#include "vantage/jobs/store_jobs.hpp"

namespace vantage::cli {

namespace {

nlohmann::json pose_json(const Pose& pose) {
  const auto m = pose_to_row_major(pose);
  return nlohmann::json(std::vector<double>(m.begin(), m.end()));
}

nlohmann::json scan_json(const ScanInfo& s) {
  nlohmann::json j{{"id", s.id},
                   {"name", s.meta.name},
                   {"sensor", s.meta.sensor},
                   {"acquired_at", s.meta.acquired_at},
                   {"points", s.point_count},
                   {"chunks", s.chunk_count},
                   {"intensity", s.has_intensity},
                   {"normals", s.has_normals},
                   {"time", s.has_time},
                   {"T_world_scan_initial", pose_json(s.meta.T_world_scan)},
                   {"T_world_scan_registered", nullptr}};
  if (s.T_world_scan_registered) j["T_world_scan_registered"] = pose_json(*s.T_world_scan_registered);
  j["covariance_initial"] = nullptr;
  if (s.meta.covariance) {
    std::vector<double> c;  // row-major 6x6, order x y z rx ry rz (scan_store.hpp)
    for (int r = 0; r < 6; ++r)
      for (int k = 0; k < 6; ++k) c.push_back((*s.meta.covariance)(r, k));
    j["covariance_initial"] = c;
  }
  const auto& reg = s.registration;
  j["registration"] = {{"status", to_string(reg.status)}, {"rmse", reg.rmse},
                       {"inlier_fraction", reg.inlier_fraction}, {"iterations", reg.iterations},
                       {"reference", reg.reference}, {"note", reg.note}};
  if (!s.bbox.empty()) {
    j["bbox_min"] = {s.bbox.min.x(), s.bbox.min.y(), s.bbox.min.z()};
    j["bbox_max"] = {s.bbox.max.x(), s.bbox.max.y(), s.bbox.max.z()};
  }
  return j;
}

struct ImportArgs {
  std::string store;
  std::vector<std::string> files;
  std::string pose;
  bool drop_invalid = false;
  std::uint32_t chunk_size = StoreOptions{}.chunk_size;
  int compression = StoreOptions{}.compression_level;
  bool json = false;
};

int run_import(const ImportArgs& a, const GlobalOptions& globals) {
  jobs::IngestRequest req;
  req.store_path = a.store;
  req.files = a.files;
  if (!a.pose.empty()) req.T_world_scan = parse_pose(a.pose, "--pose");
  req.drop_invalid = a.drop_invalid;
  req.store.chunk_size = a.chunk_size;
  req.store.compression_level = a.compression;
  JobRunner runner(globals, "import");
  const auto result = jobs::ingest(runner.engine(), req, runner.options());
  nlohmann::json scans = nlohmann::json::array();
  for (const auto& s : result.scans) {
    scans.push_back({{"id", s.id}, {"file", s.file}, {"points", s.points}, {"dropped", s.dropped}});
    std::cerr << "imported " << s.file << " as scan " << s.id << " (" << s.points << " points";
    if (s.dropped) std::cerr << ", " << s.dropped << " invalid points dropped";
    std::cerr << ")\n";
  }
  if (a.json) {
    std::cout << nlohmann::json{{"store", a.store}, {"scans", scans},
                                {"time_s", result.report.wall_time_s}}
                     .dump()
              << "\n";
  }
  return 0;
}

int run_ls(const std::string& store_path, bool json) {
  ScanStore store(store_path, {.read_only = true});
  const auto scans = store.scans();
  if (json) {
    nlohmann::json arr = nlohmann::json::array();
    std::uint64_t points = 0;
    for (const auto& s : scans) {
      arr.push_back(scan_json(s));
      points += s.point_count;
    }
    std::cout << nlohmann::json{{"store", store_path},
                                {"schema_version", store.schema_version()},
                                {"scans", arr},
                                {"points", points}}
                     .dump()
              << "\n";
    return 0;
  }
  std::printf("%6s  %12s  %7s  %-12s  %s\n", "id", "points", "chunks", "registration", "name");
  for (const auto& s : scans) {
    std::printf("%6lld  %12llu  %7u  %-12s  %s\n", static_cast<long long>(s.id),
                static_cast<unsigned long long>(s.point_count), s.chunk_count,
                to_string(s.registration.status), s.meta.name.c_str());
  }
  return 0;
}

}  // namespace

void register_store_commands(CLI::App& app, const GlobalOptions& globals) {
  CLI::App* store = app.add_subcommand("store", "Manage a scan store (an SQLite file, default "
                                                "name site.vantage)");
  store->require_subcommand(1);

  auto imp = std::make_shared<ImportArgs>();
  CLI::App* import = store->add_subcommand(
      "import", "Add point files (PLY, PCD, XYZ) as scans; all files or none are added");
  import->add_option("STORE", imp->store, "Store file (created when missing)")->required();
  import->add_option("FILE", imp->files, "Point files: .ply (ascii/binary), .pcd, .xyz")
      ->required()
      ->check(CLI::ExistingFile);
  import->add_option("--pose", imp->pose,
                     "Initial pose T_world_scan of every file: tx,ty,tz (metres),qx,qy,qz,qw "
                     "(unit quaternion); default identity");
  import->add_flag("--drop-invalid", imp->drop_invalid,
                   "Drop points with NaN/inf coordinates instead of rejecting the file");
  import->add_option("--chunk-size", imp->chunk_size, "Points per stored chunk")
      ->capture_default_str();
  import->add_option("--compression", imp->compression, "zstd level, 1 (fast) to 19 (small)")
      ->capture_default_str();
  import->add_flag("--json", imp->json, "Print one JSON summary object on stdout");
  add_command(import, [imp, &globals] { return run_import(*imp, globals); });

  auto ls = std::make_shared<std::pair<std::string, bool>>();
  CLI::App* ls_cmd = store->add_subcommand("ls", "List the scans of a store");
  ls_cmd->add_option("STORE", ls->first, "Store file")->required();
  ls_cmd->add_flag("--json", ls->second, "Print one JSON object on stdout");
  add_command(ls_cmd, [ls] { return run_ls(ls->first, ls->second); });

  auto ex = std::make_shared<jobs::ExportRequest>();
  auto frame = std::make_shared<std::string>("scan");
  CLI::App* export_cmd = store->add_subcommand("export", "Write one scan to a point file");
  export_cmd->add_option("STORE", ex->store_path, "Store file")->required();
  export_cmd->add_option("SCAN_ID", ex->scan_id, "Scan id (see 'vantage store ls')")->required();
  export_cmd->add_option("OUT", ex->out_path, "Output file: .ply, .pcd or .xyz")->required();
  export_cmd->add_option("--frame", *frame,
                         "scan: points as stored (scanner frame); world: moved by the "
                         "registered pose, or the initial one when not registered")
      ->check(CLI::IsMember({"scan", "world"}))
      ->capture_default_str();
  export_cmd->add_flag("--ascii", ex->ascii, "Write ASCII PLY/PCD instead of binary");
  add_command(export_cmd, [ex, frame, &globals] {
    ex->frame = *frame == "world" ? jobs::ExportFrame::world : jobs::ExportFrame::scan;
    JobRunner runner(globals, "export");
    const auto n = jobs::export_scan(runner.engine(), *ex, runner.options());
    std::cerr << "wrote " << n << " points to " << ex->out_path << "\n";
    return 0;
  });

  auto chk = std::make_shared<std::pair<std::string, bool>>();
  CLI::App* check = store->add_subcommand(
      "check", "Verify a store: SQLite integrity and every chunk's checksum and contents");
  check->add_option("STORE", chk->first, "Store file")->required();
  check->add_flag("--json", chk->second, "Print one JSON object on stdout");
  add_command(check, [chk, &globals] {
    JobRunner runner(globals, "check");
    const auto report = jobs::check_store(runner.engine(), chk->first, runner.options());
    if (chk->second) {
      std::cout << nlohmann::json{{"store", chk->first}, {"ok", report.ok()},
                                  {"scans", report.scans}, {"chunks", report.chunks},
                                  {"points", report.points}, {"problems", report.problems}}
                       .dump()
                << "\n";
    }
    if (!report.ok()) {
      for (std::size_t i = 1; i < report.problems.size(); ++i) {
        std::cerr << "vantage: problem: " << report.problems[i] << "\n";
      }
      throw bad_input(report.problems.front() +
                      (report.problems.size() > 1
                           ? " (and " + std::to_string(report.problems.size() - 1) + " more)"
                           : ""));
    }
    std::cerr << chk->first << ": ok (" << report.scans << " scans, " << report.chunks
              << " chunks, " << report.points << " points)\n";
    return 0;
  });
}

}  // namespace vantage::cli
