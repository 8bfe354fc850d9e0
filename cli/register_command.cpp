// vantage register: batch registration of every scan of a store (ICP between
// overlapping scans, Ceres pose graph), registered poses written back (seed section 4.3).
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

struct RegisterArgs {
  jobs::RegisterRequest req;
  std::string loss = "cauchy";
  bool incremental = false;
  bool json = false;
};

nlohmann::json scan_json(std::int64_t id, const RegistrationQuality& q, const Pose& T) {
  return {{"id", id},
          {"status", to_string(q.status)},
          {"rmse", q.rmse},
          {"inlier_fraction", q.inlier_fraction},
          {"iterations", q.iterations},
          {"note", q.note},
          {"T_world_scan", pose_to_row_major(T)}};
}

int run_incremental(RegisterArgs& a, const GlobalOptions& globals) {
  jobs::IncrementalRequest req;
  req.store_path = a.req.store_path;
  req.config.icp = a.req.config.icp;
  req.scale_to_data = true;
  JobRunner runner(globals, "register");
  const auto r = jobs::register_new_scans(runner.engine(), req, runner.options());
  say_scale(r.scale, "scans");
  std::size_t registered = 0;
  nlohmann::json scans = nlohmann::json::array();
  for (std::size_t i = 0; i < r.ids.size(); ++i) {
    const auto& o = r.outcomes[i];
    registered += o.quality.status == RegistrationStatus::registered;
    scans.push_back(scan_json(r.ids[i], o.quality, o.T_world_scan));
  }
  if (registered < r.ids.size())
    warn(std::to_string(r.ids.size() - registered) + " of " + std::to_string(r.ids.size()) +
         " scans could not be registered and keep their poses");
  if (a.json) {
    std::cout << nlohmann::json{{"mode", "incremental"}, {"scans", scans}, {"registered", registered},
                                {"failed", r.ids.size() - registered}, {"already", r.already}, {"scale", scale_json(r.scale)},
                                {"time_s", r.report.wall_time_s}}
                     .dump()
              << "\n";
  } else {
    std::printf("%zu of %zu new scans registered against the model (%zu registered before), %.2f s\n", registered,
                r.ids.size(), r.already, r.report.wall_time_s);
    for (std::size_t i = 0; i < r.ids.size(); ++i)
      std::printf("  scan %lld: %s, %s\n", static_cast<long long>(r.ids[i]), to_string(r.outcomes[i].quality.status),
                  r.outcomes[i].quality.note.c_str());
  }
  return 0;
}

int run_register(RegisterArgs& a, const GlobalOptions& globals) {
  if (a.incremental) return run_incremental(a, globals);
  a.req.config.graph.loss = registration::parse_robust_kernel(a.loss, "--loss");
  JobRunner runner(globals, "register");
  const auto r = jobs::register_store(runner.engine(), a.req, runner.options());
  say_scale(r.scale, "scans");
  const auto& b = r.batch;
  std::size_t registered = 0;
  for (const auto& q : b.quality) registered += q.status == RegistrationStatus::registered;
  if (registered < b.quality.size())
    warn(std::to_string(b.quality.size() - registered) + " of " + std::to_string(b.quality.size()) +
         " scans could not be registered and keep their poses");
  if (a.json) {
    nlohmann::json scans = nlohmann::json::array();
    for (std::size_t i = 0; i < r.ids.size(); ++i) scans.push_back(scan_json(r.ids[i], b.quality[i], b.T_world_scan[i]));
    nlohmann::json pairs = nlohmann::json::array();
    for (const auto& p : b.pairs)
      pairs.push_back({{"target", r.ids[p.target]},
                       {"source", r.ids[p.source]},
                       {"status", to_string(p.icp.status)},
                       {"rmse", p.icp.rmse},
                       {"inlier_fraction", p.icp.inlier_fraction},
                       {"message", p.icp.message}});
    std::cout << nlohmann::json{{"mode", "batch"},
                                {"scans", scans},
                                {"registered", registered},
                                {"failed", b.quality.size() - registered},
                                {"pairs", pairs},
                                {"edges", b.edges},
                                {"scale", scale_json(r.scale)},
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
      std::printf("  scan %lld: %s, rmse %.4g m, %s\n", static_cast<long long>(r.ids[i]), to_string(b.quality[i].status),
                  b.quality[i].rmse, b.quality[i].note.c_str());
    for (const auto& p : b.pairs)
      if (!p.icp.converged)
        std::printf("  pair %lld-%lld: %s: %s\n", static_cast<long long>(r.ids[p.target]),
                    static_cast<long long>(r.ids[p.source]), to_string(p.icp.status), p.icp.message.c_str());
  }
  return 0;
}

}  // namespace

void register_register_command(CLI::App& app, const GlobalOptions& globals) {
  auto a = std::make_shared<RegisterArgs>();
  a->req.scale_to_data = true;
  auto& c = a->req.config;
  CLI::App* cmd = app.add_subcommand(
      "register", "Register every scan of a store (pairwise ICP + pose graph) and write the registered poses");
  cmd->add_option("STORE", a->req.store_path, "Scan store file")->required();
  const SetByUser set = add_batch_registration_options(cmd, c, a->loss);
  cmd->add_flag("--incremental", a->incremental,
                "Register only the scans not registered yet, in id order, each against the model of those "
                "registered before it (as a mission does after every scan); no pose graph");
  cmd->add_flag("--json", a->json,
                "Print one JSON object: mode, scans [{id, status, rmse (m), inlier_fraction, iterations, note, "
                "T_world_scan (16, row-major)}], registered, failed, time_s, scale {extent, spacing (m), factor}; batch adds pairs (with "
                "their message), edges, graph; "
                "incremental adds already");
  add_command(cmd, [a, &globals, set] {
    a->req.pair_distance_set = set.pair_distance->count() > 0;
    a->req.prior_sigma_set = set.prior_sigma->count() > 0;
    return run_register(*a, globals);
  });
}

}  // namespace vantage::cli
