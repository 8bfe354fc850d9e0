// vantage model: the store's scans merged into a mesh (Curless & Levoy's volumetric
// method, seed end of section 6) and, optionally, a merged point cloud.
#include <nlohmann/json.hpp>

#include <iostream>

#include "commands.hpp"
#include "run_support.hpp"
#include "vantage/jobs/model_job.hpp"

namespace vantage::cli {

namespace {
struct ModelArgs {
  jobs::ModelRequest req;
  bool json = false;
};
}  // namespace

void register_model_command(CLI::App& app, const GlobalOptions& globals) {
  auto a = std::make_shared<ModelArgs>();
  mapping::TsdfConfig& t = a->req.tsdf;
  CLI::App* cmd = app.add_subcommand(
      "model", "Merge the store's scans (registered poses, else initial ones) into a mesh: a truncated "
               "signed-distance field (Curless & Levoy 1996) meshed at its zero level");
  cmd->add_option("STORE", a->req.store_path, "Scan store file")->required();
  cmd->add_option("-o,--output", a->req.mesh_path, "Mesh file to write (.ply, binary; world frame, metres)")
      ->required();
  cmd->add_option("--voxel", t.voxel_size, "TSDF voxel size (metres)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--truncation", t.truncation, "Truncation band, +- this many voxels around each point")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  cmd->add_option("--range-reference", t.range_reference,
                  "Range weight 1/(1+(r/R)^2) with this R (metres); 0 = no range weight")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--max-range", t.max_range, "Skip points farther than this (metres); 0 = unlimited")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--min-weight", a->req.mesh.min_weight,
                  "No surface where a voxel's accumulated weight is below this (carves low-confidence parts)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--adaptivity", a->req.mesh.adaptivity, "Mesh adaptivity, 0 (uniform) to 1 (fewest triangles)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--fill-passes", a->req.mesh.fill_passes,
                  "Passes filling unseen voxels between sparse rays before meshing (count, 0-8; 0 = none)")
      ->check(CLI::Range(0, 8))
      ->capture_default_str();
  cmd->add_option("--points", a->req.points_path,
                  "Also write the merged, voxel-downsampled cloud of all scans (.ply or .pcd; world frame)");
  cmd->add_option("--points-voxel", a->req.points_voxel,
                  "Voxel size of the merged cloud (metres); default 0 = the TSDF voxel size")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--json", a->json, "Print one JSON summary object on stdout");
  add_command(cmd, [a, &globals] {
    JobRunner runner(globals, "model");
    const jobs::ModelResult r = jobs::build_model(runner.engine(), a->req, runner.options());
    std::cerr << "modelled " << r.scans << " scan(s) (" << r.points_in << " points, " << r.voxels
              << " voxels): " << r.triangles << " triangles written to " << a->req.mesh_path;
    if (!a->req.points_path.empty()) std::cerr << ", " << r.points_out << " points to " << a->req.points_path;
    std::cerr << "\n";
    if (a->json) {
      nlohmann::json j{{"mesh", a->req.mesh_path},
                       {"scans", r.scans},
                       {"vertices", r.vertices},
                       {"triangles", r.triangles},
                       {"area_m2", r.area},
                       {"points", r.points_in},
                       {"voxels", r.voxels},
                       {"voxel", a->req.tsdf.voxel_size},
                       {"cloud", a->req.points_path.empty() ? nlohmann::json() : nlohmann::json(a->req.points_path)},
                       {"cloud_points", r.points_out},
                       {"time_s", r.report.wall_time_s}};
      std::cout << j.dump() << "\n";
    }
    return 0;
  });
}

}  // namespace vantage::cli
