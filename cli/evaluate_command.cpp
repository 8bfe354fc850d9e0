// vantage evaluate: the mission with several methods and seeds on one site, in tables and
// a plot (jobs/evaluate_job.hpp).
#include <csignal>
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "run_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/evaluate_job.hpp"

namespace vantage::cli {

namespace {

struct EvaluateArgs {
  jobs::EvaluateRequest req;
  std::string seeds = "1-5", methods = "vantage,stage1,seed";
  std::function<void()> apply_settings;
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while (at <= s.size()) {
    const std::size_t comma = std::min(s.find(',', at), s.size());
    out.push_back(s.substr(at, comma - at));
    at = comma + 1;
  }
  return out;
}

int run_evaluate_command(EvaluateArgs& a, const GlobalOptions& globals) {
  a.apply_settings();
  a.req.seeds = jobs::parse_seed_list(a.seeds);
  a.req.methods = split(a.methods);
  a.req.on_run = [](const std::string& method, std::uint64_t seed, const nlohmann::json& s) {
    if (!s.is_object()) {
      std::fprintf(stderr, "evaluate: %s seed %llu failed\n", method.c_str(), static_cast<unsigned long long>(seed));
      return;
    }
    const auto& c = s.at("coverage");
    char share[32] = "-";
    if (c.at("of_ceiling").is_number()) std::snprintf(share, sizeof share, "%.2f %%", 100 * c["of_ceiling"].get<double>());
    std::fprintf(stderr, "evaluate: %s seed %llu: %zu views, coverage %.2f %%, %s of the ceiling\n", method.c_str(),
                 static_cast<unsigned long long>(seed), c.at("curve").at("mission").size(),
                 100 * c.value("surface", 0.0), share);
  };
  JobRunner runner(globals, "evaluate");
  const jobs::EvaluateResult r = jobs::run_evaluation(a.req, runner.options());
  std::cout << r.markdown;
  if (runner.stop_signal()) {
    std::cerr << "vantage: evaluation stopped; run the same command again to go on\n";
    return 128 + runner.stop_signal();
  }
  std::fprintf(stderr, "evaluate: wrote %s/evaluate.json, evaluate.md and curves.png", a.req.out_dir.c_str());
  if (r.failed_runs) std::fprintf(stderr, " (%d runs failed)", r.failed_runs);
  std::fprintf(stderr, "\n");
  return r.failed_runs ? 1 : 0;
}

}  // namespace

void register_evaluate_command(CLI::App& app, const GlobalOptions& globals) {
  auto a = std::make_shared<EvaluateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "evaluate", "Run the mission with several methods and seeds on one site: a table (JSON, Markdown) and curves (PNG)");
  cmd->add_option("SITE", a->req.mission.site, "Site: as for `vantage mission`")->required();
  cmd->add_option("-o,--output", a->req.out_dir,
                  "Output folder: METHOD-seedN/ per mission, evaluate.json, evaluate.md, curves.png")
      ->required();
  cmd->add_option("--seeds", a->seeds, "Seeds: a range 1-5, a list 1,3,7, or both")->capture_default_str();
  cmd->add_option("--methods", a->methods, "Methods, comma-separated: vantage, stage1, seed")->capture_default_str();
  cmd->add_option("--jobs", a->req.jobs, "Missions at once (0: half the cores, at least 1)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  a->apply_settings = add_mission_settings(cmd, a->req.mission);
  add_command(cmd, [a, &globals] { return run_evaluate_command(*a, globals); });
}

}  // namespace vantage::cli
