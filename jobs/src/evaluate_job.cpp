// `vantage evaluate` (evaluate_job.hpp): the missions, a few at once, then the tables
// (evaluate_table.cpp) and the plot (evaluate_plot.cpp).
#include "vantage/jobs/evaluate_job.hpp"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "evaluate_parts.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/storage/atomic_file.hpp"

namespace vantage::jobs {

namespace fs = std::filesystem;
using nlohmann::json;

void EvaluateRequest::validate() const {
  if (out_dir.empty()) throw bad_input("evaluate: the output folder (-o) is missing");
  if (seeds.empty()) throw bad_input("evaluate: --seeds names no seed");
  if (methods.empty()) throw bad_input("evaluate: --methods names no method");
  for (const auto& m : methods)
    if (m != "vantage" && m != "stage1" && m != "seed")
      throw bad_input("evaluate: --methods: '" + m + "' is not vantage, stage1 or seed");
  if (jobs < 0) throw bad_input("evaluate: --jobs must be >= 0");
  MissionRequest probe = mission;
  probe.out_dir = out_dir;
  probe.validate();
}

std::vector<std::uint64_t> parse_seed_list(const std::string& text, const std::string& what) {
  std::vector<std::uint64_t> out;
  auto number = [&](const std::string& s) -> std::uint64_t {
    if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 18)
      throw bad_input(what + ": '" + s + "' is not a seed (a whole number), in '" + text + "'");
    return std::stoull(s);
  };
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    const std::string item = text.substr(at, comma - at);
    if (const std::size_t dash = item.find('-'); dash != std::string::npos) {
      const std::uint64_t a = number(item.substr(0, dash)), b = number(item.substr(dash + 1));
      if (b < a) throw bad_input(what + ": the range '" + item + "' runs backwards");
      if (b - a >= 1000) throw bad_input(what + ": the range '" + item + "' has more than 1000 seeds");
      for (std::uint64_t s = a; s <= b; ++s) out.push_back(s);
    } else {
      out.push_back(number(item));
    }
    at = comma + 1;
  }
  std::vector<std::uint64_t> seen;
  for (std::uint64_t s : out) {
    if (std::find(seen.begin(), seen.end(), s) != seen.end())
      throw bad_input(what + ": seed " + std::to_string(s) + " is named twice in '" + text + "'");
    seen.push_back(s);
  }
  return out;
}

EvaluateResult run_evaluation(const EvaluateRequest& request, const RunOptions& options) {
  request.validate();
  fs::create_directories(request.out_dir);
  struct Run {
    std::string method;
    std::uint64_t seed = 0;
    json summary;  // null when the mission failed
    std::string error;
  };
  std::vector<Run> runs;
  for (const auto& m : request.methods)
    for (std::uint64_t s : request.seeds) runs.push_back({m, s, nullptr, {}});
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int jobs = std::clamp(request.jobs > 0 ? request.jobs : cores / 2, 1, static_cast<int>(runs.size()));
  const int threads = std::max(1, cores / jobs);
  // Every run caches its site's ceiling in one folder, so that the first computes it.
  MissionRequest base = request.mission;
  if (base.cache_dir.empty()) base.cache_dir = (fs::path(request.out_dir) / "cache").string();
  std::atomic<std::size_t> next{0};
  std::mutex report;
  auto worker = [&] {
    Engine engine({.threads = threads});
    for (std::size_t k; (k = next++) < runs.size();) {
      Run& r = runs[k];
      if (options.cancel.cancelled()) {
        r.error = "not run: the evaluation was stopped";
        continue;
      }
      MissionRequest q = base;
      q.method = r.method;
      q.seed = r.seed;
      q.out_dir = (fs::path(request.out_dir) / (r.method + "-seed" + std::to_string(r.seed))).string();
      q.resume = fs::exists(fs::path(q.out_dir) / "site.vantage");  // a stopped evaluation goes on
      try {
        RunOptions run;
        run.cancel = options.cancel;
        const MissionResult m = run_mission(engine, q, run);
        r.summary = json::parse(m.summary_json);
        if (!m.finished) r.error = "stopped: " + m.stop_reason;
      } catch (const std::exception& e) {
        r.error = e.what();
      }
      std::lock_guard lock(report);
      if (request.on_run) request.on_run(r.method, r.seed, r.summary);
    }
  };
  std::vector<std::thread> pool;
  for (int j = 1; j < jobs; ++j) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();

  std::vector<evaluate::RunRow> rows;
  for (const Run& r : runs) rows.push_back(evaluate::row_of(r.method, r.seed, r.summary, r.error));
  EvaluateResult out;
  out.table = evaluate::table_json(request.mission.site, rows);
  out.markdown = evaluate::table_markdown(request.mission.site, rows, out.table);
  for (const auto& r : rows) out.failed_runs += !r.error.empty();
  write_file_atomically((fs::path(request.out_dir) / "evaluate.json").string(), out.table.dump(1) + "\n");
  write_file_atomically((fs::path(request.out_dir) / "evaluate.md").string(), out.markdown);
  evaluate::write_curves_png((fs::path(request.out_dir) / "curves.png").string(), rows);
  return out;
}

}  // namespace vantage::jobs
