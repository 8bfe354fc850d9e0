// vantage batch STORE -o OUTDIR: a store of scans to one registered model (issue 16;
// jobs/batch_job.hpp).
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "registration_options.hpp"
#include "run_support.hpp"
#include "vantage/jobs/batch_job.hpp"

namespace vantage::cli {

namespace {

struct BatchArgs {
  jobs::BatchRequest req;
  std::string loss = "cauchy";
  bool json = false;
};

int run_batch_command(BatchArgs& a, const GlobalOptions& globals) {
  const jobs::BatchRanks ranks = jobs::batch_ranks();  // MPI starts here under mpirun
  a.req.config.graph.loss = registration::parse_robust_kernel(a.loss, "--loss");
  JobRunner runner(globals, "batch");
  const auto r = jobs::run_batch(runner.engine(), a.req, runner.options());
  if (ranks.rank != 0) return 0;  // rank 0 reports and writes
  say_scale(r.scale, "scans");
  std::size_t registered = 0;
  for (const auto& q : r.batch.quality) registered += q.status == RegistrationStatus::registered;
  std::map<std::string, int> flags;
  for (const auto& l : r.links) ++flags[l.flag];
  if (registered < r.ids.size())
    warn(std::to_string(r.ids.size() - registered) + " of " + std::to_string(r.ids.size()) +
         " scans could not be registered and keep their initial poses");
  if (a.json) {
    std::cout << nlohmann::json{{"out", a.req.out_dir},       {"scans", r.ids.size()},
                                {"registered", registered},   {"pairs", r.batch.pairs.size()},
                                {"edges", r.batch.edges},     {"flags", flags},
                                {"triangles", r.mesh_triangles}, {"cloud_points", r.cloud_points},
                                {"scale", scale_json(r.scale)}, {"time_s", r.phase_s}, {"ranks", r.ranks}, {"reused_links", r.reused_links},
                                {"outputs", r.outputs}}
                     .dump()
              << "\n";
    return 0;
  }
  std::printf("%zu of %zu scans registered; %zu of %zu links as edges (%d weak, %d outliers, %d gated); "
              "mesh %zu triangles, cloud %zu points; %.1f s%s\n",
              registered, r.ids.size(), r.batch.edges, r.batch.pairs.size(), flags["weak"], flags["outlier"],
              flags["gated"], r.mesh_triangles, r.cloud_points, r.report.wall_time_s,
              r.ranks > 1 ? (" on " + std::to_string(r.ranks) + " ranks").c_str() : "");
  if (a.req.incremental)
    std::printf("  %zu links kept from the last run, %zu computed now\n", r.reused_links,
                r.batch.pairs.size() - r.reused_links);
  int shown = 0;
  for (const auto& l : r.links) {
    if (l.flag == "good" || shown == 5) break;
    const auto& p = r.batch.pairs[l.pair];
    std::printf("  scan %lld <-> %lld: %s, overlap %.0f %%, RMSE %.4g m%s%s\n", static_cast<long long>(r.ids[p.target]),
                static_cast<long long>(r.ids[p.source]), l.flag.c_str(), 100 * p.icp.inlier_fraction, p.icp.rmse,
                p.icp.message.empty() ? "" : ": ", p.icp.message.c_str());
    ++shown;
  }
  std::printf("wrote model.ply, cloud.ply, voxels.vdb, report.html and batch.json to %s\n", a.req.out_dir.c_str());
  return 0;
}

}  // namespace

void register_batch_command(CLI::App& app, const GlobalOptions& globals) {
  auto a = std::make_shared<BatchArgs>();
  auto& q = a->req;
  auto& c = q.config;
  CLI::App* cmd = app.add_subcommand(
      "batch", "Reconstruct a store of scans into one registered model: pairwise ICP, a pose graph, a merged "
               "mesh, cloud and voxel grid, and a registration report");
  cmd->add_option("STORE", q.store_path, "Scan store file (only read)")->required();
  cmd->add_option("-o,--output", q.out_dir,
                  "Output folder: model.ply, cloud.ply, voxels.vdb, report.html, batch.json")
      ->required();
  const SetByUser set = add_batch_registration_options(cmd, c, a->loss);
  cmd->add_option("--mesh-voxel", q.mesh_voxel, "TSDF voxel of model.ply (metres; scaled down with the rest)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--cloud-voxel", q.cloud_voxel, "Voxel of the merged cloud.ply (metres; 0: the mesh voxel)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--grid-voxel", q.grid_voxel,
                  "Voxel of voxels.vdb, the seen-empty / seen-occupied / unseen grid (metres; scaled down with "
                  "the rest)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--incremental", q.incremental,
                "Add to the last run in OUTDIR: only pairs with a scan new since then are registered, the "
                "graph and the merge are done again; the same result as a full run (a full run when OUTDIR "
                "holds none)");
  cmd->add_option("--map", q.map_path, "Site map (GeoJSON or OSM) to draw the graph over in report.html");
  cmd->add_option("--truth", q.truth_path, "True poses (`vantage sim survey`'s STORE.truth.json): pose errors in "
                                           "the report");
  cmd->add_flag("--json", a->json,
                "Print one JSON object: out, scans, registered, pairs, edges, flags, triangles, cloud_points, scale, "
                "time_s (per step), outputs, ranks, reused_links");
  add_command(cmd, [a, &globals, set] {
    a->req.pair_distance_set = set.pair_distance->count() > 0;
    a->req.prior_sigma_set = set.prior_sigma->count() > 0;
    return run_batch_command(*a, globals);
  });
}

}  // namespace vantage::cli
