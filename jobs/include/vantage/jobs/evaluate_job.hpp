#pragma once
// `vantage evaluate` (issue 15): the mission with each method (MissionRequest::method:
// vantage, stage1, seed) and each seed on one site, under the same conditions (robot,
// noise, faults, registration), several missions at once where the cores allow. Writes
// OUT/<method>-seed<N>/ (each mission's own outputs), OUT/evaluate.json and
// OUT/evaluate.md (one row per run: views, distance, coverage, share of the ceiling,
// coverage at the true poses, model error, pose error, time; mean and worst per method;
// the views each method needs to reach the coverage the seed's method ends with) and
// OUT/curves.png (share of the ceiling after every view, one line per run).
#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "vantage/engine/engine.hpp"
#include "vantage/jobs/mission.hpp"

namespace vantage::jobs {

struct EvaluateRequest {
  MissionRequest mission;  ///< the settings of every run; site, out_dir, seed and method are set per run
  std::string out_dir;
  std::vector<std::uint64_t> seeds{1, 2, 3, 4, 5};
  std::vector<std::string> methods{"vantage", "stage1", "seed"};
  int jobs = 0;  ///< missions at once; 0: half the cores, at least 1
  /// Called after each run (from the thread that ran it): method, seed, its summary.
  std::function<void(const std::string&, std::uint64_t, const nlohmann::json&)> on_run;
  /// BadInput naming the flag.
  void validate() const;
};

struct EvaluateResult {
  nlohmann::json table;  ///< what evaluate.json holds
  std::string markdown;  ///< what evaluate.md holds
  int failed_runs = 0;   ///< missions that stopped with an error (their row says why)
};

/// Runs every (method, seed) mission and writes the tables and the plot. A mission that
/// fails is reported in its row and the others go on; a stop request (RunOptions cancel)
/// stops the missions after their current step, resumable one by one.
EvaluateResult run_evaluation(const EvaluateRequest& request, const RunOptions& options = {});

/// "1-5", "1,3,7" or "2": the seeds, each at most once, in order. BadInput naming `what`.
std::vector<std::uint64_t> parse_seed_list(const std::string& text, const std::string& what = "--seeds");

}  // namespace vantage::jobs
