// vantage align: pairwise point-to-plane ICP of two point files (seed section 4.3).
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "registration_options.hpp"
#include "run_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/register_job.hpp"

namespace vantage::cli {

namespace {

struct AlignArgs {
  jobs::AlignRequest req;
  std::string init;
  double max_distance = 0;  // 0: the built-in outdoor schedule
  int levels = 3;
  double voxel = -1;  // < 0: max_distance / 3
  std::string kernel = "huber";
  int neighbors = registration::IcpConfig{}.normal_neighbors;
  double min_overlap = registration::IcpConfig{}.min_inlier_fraction;
  bool json = false;
};

int run_align(AlignArgs& a, const GlobalOptions& globals) {
  auto& c = a.req.config;
  if (a.max_distance > 0) c = registration::IcpConfig::pyramid(a.max_distance, a.levels, a.voxel);
  a.req.scale_to_data = !(a.max_distance > 0);
  c.kernel = registration::parse_robust_kernel(a.kernel, "--kernel");
  c.normal_neighbors = a.neighbors;
  c.min_inlier_fraction = a.min_overlap;
  if (!a.init.empty()) a.req.T_target_source_init = parse_pose(a.init, "--init");
  JobRunner runner(globals, "align");
  const auto r = jobs::align_files(runner.engine(), a.req, runner.options());
  const auto& icp = r.icp;
  say_scale(r.scale, "clouds");
  if (!icp.converged) warn(icp.message);
  if (a.json) {
    nlohmann::json j{{"T", pose_to_row_major(icp.T_target_source)},
                     {"converged", icp.converged},
                     {"status", to_string(icp.status)},
                     {"iterations", icp.iterations},
                     {"rmse", icp.rmse},
                     {"inlier_fraction", icp.inlier_fraction},
                     {"inliers", icp.inliers},
                     {"source_points", r.source_points},
                     {"target_points", r.target_points},
                     {"time_s", icp.time_s},
                     {"message", icp.message},
                     {"scale", scale_json(r.scale)}};
    std::cout << j.dump() << "\n";
  } else {
    std::printf("%s after %d iterations: rmse %.6g m, %.1f %% of %zu source points matched, %.3f s\n",
                to_string(icp.status), icp.iterations, icp.rmse, 100 * icp.inlier_fraction, icp.source_points,
                icp.time_s);
    std::printf("T_target_source = %s  (tx,ty,tz,qx,qy,qz,qw)\n", format_pose(icp.T_target_source).c_str());
  }
  return 0;
}

}  // namespace

void register_align_command(CLI::App& app, const GlobalOptions& globals) {
  auto a = std::make_shared<AlignArgs>();
  CLI::App* cmd = app.add_subcommand(
      "align", "Register SOURCE to TARGET (point files) by point-to-plane ICP; prints T_target_source");
  cmd->add_option("SOURCE", a->req.source_path, "Point file to move (PLY, PCD or XYZ)")->required();
  cmd->add_option("TARGET", a->req.target_path, "Point file to register to (PLY, PCD or XYZ)")->required();
  cmd->add_option("--init", a->init,
                  "Initial guess of T_target_source as tx,ty,tz,qx,qy,qz,qw (metres, unit quaternion; "
                  "default identity)");
  cmd->add_option("--max-distance", a->max_distance,
                  "Largest correspondence distance at the finest level (metres); coarser levels use 3x, 9x, "
                  "...; default: the outdoor schedule 2.5, 0.75, 0.2 m, scaled down to clouds less than 20 m across")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--levels", a->levels, "Coarse-to-fine levels with --max-distance (count)")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  cmd->add_option("--voxel", a->voxel,
                  "Finest voxel size with --max-distance (metres; 0 = no downsampling; default "
                  "max-distance / 3)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--kernel", a->kernel, "Robust kernel: none, huber or cauchy")->capture_default_str();
  cmd->add_option("--neighbors", a->neighbors, "Neighbours of the PCA normals (count)")
      ->check(CLI::Range(3, 256))
      ->capture_default_str();
  cmd->add_option("--min-overlap", a->min_overlap,
                  "Matched fraction of source points below which the pair is too little overlap (0-1)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_flag("--json", a->json,
                "Print one JSON object: T (16 numbers, row-major), converged, status, iterations, rmse (m), "
                "inlier_fraction, time_s, message, scale {extent, spacing (m), factor}");
  add_command(cmd, [a, &globals] { return run_align(*a, globals); });
}

}  // namespace vantage::cli
