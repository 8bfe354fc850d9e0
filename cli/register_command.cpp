// vantage register: batch registration of every scan of a store (ICP between
// overlapping scans, Ceres pose graph), registered poses written back (seed section 4.3).
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "run_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/register_job.hpp"

namespace vantage::cli {

namespace {

struct RegisterArgs {
  jobs::RegisterRequest req;
  std::string loss = "huber";
  bool json = false;
};

int run_register(RegisterArgs& a, const GlobalOptions& globals) {
  a.req.config.graph.loss = registration::parse_robust_kernel(a.loss, "--loss");
  JobRunner runner(globals, "register");
  const auto r = jobs::register_store(runner.engine(), a.req, runner.options());
  const auto& b = r.batch;
  std::size_t registered = 0;
  for (const auto& q : b.quality) registered += q.status == RegistrationStatus::registered;
  if (registered < b.quality.size())
    warn(std::to_string(b.quality.size() - registered) + " of " + std::to_string(b.quality.size()) +
         " scans could not be registered and keep their poses");
  if (a.json) {
    nlohmann::json scans = nlohmann::json::array();
    for (std::size_t i = 0; i < r.ids.size(); ++i) {
      const auto& q = b.quality[i];
      scans.push_back({{"id", r.ids[i]},
                       {"status", to_string(q.status)},
                       {"rmse", q.rmse},
                       {"inlier_fraction", q.inlier_fraction},
                       {"iterations", q.iterations},
                       {"note", q.note},
                       {"T_world_scan", pose_to_row_major(b.T_world_scan[i])}});
    }
    nlohmann::json pairs = nlohmann::json::array();
    for (const auto& p : b.pairs)
      pairs.push_back({{"target", r.ids[p.target]},
                       {"source", r.ids[p.source]},
                       {"status", to_string(p.icp.status)},
                       {"rmse", p.icp.rmse},
                       {"inlier_fraction", p.icp.inlier_fraction}});
    std::cout << nlohmann::json{{"scans", scans},
                                {"registered", registered},
                                {"failed", b.quality.size() - registered},
                                {"pairs", pairs},
                                {"edges", b.edges},
                                {"graph",
                                 {{"ok", b.graph.ok},
                                  {"iterations", b.graph.iterations},
                                  {"initial_cost", b.graph.initial_cost},
                                  {"final_cost", b.graph.final_cost},
                                  {"summary", b.graph.summary}}},
                                {"time_s", r.report.wall_time_s}}
                     .dump()
              << "\n";
  } else {
    std::printf("%zu of %zu scans registered (%zu of %zu pairs as pose-graph edges), %.2f s\n", registered,
                b.quality.size(), b.edges, b.pairs.size(), r.report.wall_time_s);
    for (std::size_t i = 0; i < r.ids.size(); ++i)
      std::printf("  scan %lld: %s, rmse %.4f m, %s\n", static_cast<long long>(r.ids[i]), to_string(b.quality[i].status),
                  b.quality[i].rmse, b.quality[i].note.c_str());
  }
  return 0;
}

}  // namespace

void register_register_command(CLI::App& app, const GlobalOptions& globals) {
  auto a = std::make_shared<RegisterArgs>();
  auto& c = a->req.config;
  CLI::App* cmd = app.add_subcommand(
      "register", "Register every scan of a store (pairwise ICP + pose graph) and write the registered poses");
  cmd->add_option("STORE", a->req.store_path, "Scan store file")->required();
  cmd->add_option("--max-pair-distance", c.max_pair_distance,
                  "Largest distance between two scanners for their scans to be paired (metres)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--neighbors", c.max_neighbors, "Partners tried per scan, nearest first (count)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--min-overlap", c.icp.min_inlier_fraction,
                  "Matched fraction of a pair's source points below which it is too little overlap (0-1)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--loss", a->loss, "Robust loss on pose-graph edges: huber, cauchy or none")->capture_default_str();
  cmd->add_option("--loss-scale", c.graph.loss_scale, "Where the robust loss bends (standard deviations)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--prior-sigma", c.graph.default_translation_sigma,
                  "Position sigma of initial poses stored without a covariance (metres)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--json", a->json,
                "Print one JSON object: scans [{id, status, rmse, inlier_fraction, iterations, note, "
                "T_world_scan}], registered, failed, pairs, edges, graph, time_s");
  add_command(cmd, [a, &globals] { return run_register(*a, globals); });
}

}  // namespace vantage::cli
