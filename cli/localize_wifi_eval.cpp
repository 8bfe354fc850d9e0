// vantage localize wifi-eval: WiFi fingerprint matching scored on real UJIIndoorLoc data
// (issue 6, "Real data"; seed section 4.2.4).
#include <nlohmann/json.hpp>

#include <charconv>
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "run_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/wifi_eval_job.hpp"

namespace vantage::cli {

namespace {

using localization::UjiScores;
using localization::UjiSplitSpec;

struct WifiEvalArgs {
  jobs::WifiEvalRequest req;
  std::string holdout, split_by, leave_one_out, representation, distance;
  double test_fraction = 0.25;
  std::uint64_t seed = 1;
  bool json = false;
};

UjiSplitSpec::Key parse_key(const std::string& text, const std::string& flag) {
  if (text == "user") return UjiSplitSpec::Key::user;
  if (text == "phone") return UjiSplitSpec::Key::phone;
  throw bad_input(flag + " must name user or phone, got '" + text + "'");
}

/// "user=3" or "phone=13,14".
UjiSplitSpec parse_holdout(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos) throw bad_input("--holdout must be user=ID[,ID...] or phone=ID[,ID...], got '" + text + "'");
  UjiSplitSpec s;
  s.key = parse_key(text.substr(0, eq), "--holdout");
  std::size_t start = eq + 1;
  for (;;) {
    const auto comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    int id = 0;
    auto [p, err] = std::from_chars(item.data(), item.data() + item.size(), id);
    if (item.empty() || err != std::errc() || p != item.data() + item.size())
      throw bad_input("--holdout: '" + item + "' is not an integer id");
    s.holdout.push_back(id);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return s;
}

nlohmann::json to_json(const UjiScores& s) {
  return {{"building_hit", s.building_hit}, {"floor_hit", s.floor_hit},     {"region_hit", s.region_hit},
          {"mean_error_m", s.mean_error_m}, {"median_error_m", s.median_error_m}, {"p75_error_m", s.p75_error_m},
          {"test_rows", s.test_rows},       {"no_signal", s.no_signal},     {"mean_confidence", s.mean_confidence},
          {"log_loss", s.log_loss},         {"covered_rows", s.covered_rows},
          {"covered_region_hit", s.covered_region_hit}, {"time_s", s.seconds}};
}

void print_scores(const char* label, const UjiScores& s) {
  std::printf("%-28s building %6.2f %%  floor %6.2f %%  region %6.2f %%  error mean %.2f m, median %.2f m", label,
              100 * s.building_hit, 100 * s.floor_hit, 100 * s.region_hit, s.mean_error_m, s.median_error_m);
  // Rows at reference points the training rows also recorded (held-out splits only).
  if (s.covered_rows) std::printf("; region %.2f %% at the %zu covered rows", 100 * s.covered_region_hit, s.covered_rows);
  std::printf("\n");
}

int run_wifi_eval(WifiEvalArgs& a, const GlobalOptions& globals) {
  auto& c = a.req.config;
  if (!a.representation.empty()) c.representation = localization::parse_wifi_representation(a.representation);
  if (!a.distance.empty()) c.distance = localization::parse_wifi_distance(a.distance);
  const int ways = !a.req.test_path.empty() + !a.holdout.empty() + !a.split_by.empty() + !a.leave_one_out.empty();
  if (ways != 1)
    throw bad_input("give exactly one of --test FILE, --holdout KEY=IDS, --split-by KEY or --leave-one-out KEY");
  if (!a.holdout.empty()) a.req.split = parse_holdout(a.holdout);
  if (!a.split_by.empty()) {
    UjiSplitSpec s;
    s.key = parse_key(a.split_by, "--split-by");
    s.test_fraction = a.test_fraction;
    s.seed = a.seed;
    a.req.split = s;
  }
  if (!a.leave_one_out.empty()) {
    UjiSplitSpec s;
    s.key = parse_key(a.leave_one_out, "--leave-one-out");
    s.leave_one_out = true;
    a.req.split = s;
  }
  JobRunner runner(globals, "wifi-eval");
  const auto r = jobs::wifi_eval(runner.engine(), a.req, runner.options());
  std::string method = to_string(c.representation);
  method += '/';
  method += to_string(c.distance);
  method += " k=" + std::to_string(c.k);
  if (a.json) {
    nlohmann::json j = to_json(r.method);
    j["split"] = r.split;
    j["folds"] = r.folds;
    j["train_rows"] = r.train_rows;
    j["regions"] = r.regions;
    j["config"] = {{"k", c.k},
                   {"representation", to_string(c.representation)},
                   {"distance", to_string(c.distance)},
                   {"weight_power", c.weight_power},
                   {"smoothing", c.smoothing},
                   {"missing_dbm", c.missing_dbm}};
    if (r.baseline) j["baseline"] = to_json(*r.baseline);
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::printf("%zu test rows, %s; %zu training rows%s, %d regions (building, floor)\n", r.method.test_rows,
              r.split.c_str(), r.train_rows, r.folds > 1 ? " per fold" : "", r.regions);
  print_scores(method.c_str(), r.method);
  if (r.baseline) print_scores("baseline 1-NN raw/euclidean", *r.baseline);
  std::fflush(stdout);
  if (r.method.no_signal) warn(std::to_string(r.method.no_signal) + " test rows hear no access point (counted as misses)");
  return 0;
}

}  // namespace

void add_localize_wifi_eval_command(CLI::App& localize, const GlobalOptions& globals) {
  auto a = std::make_shared<WifiEvalArgs>();
  const localization::WifiMatcherConfig d;
  CLI::App* cmd = localize.add_subcommand(
      "wifi-eval", "Score WiFi fingerprint matching on UJIIndoorLoc files (train on one, test on another or a held-out part)");
  cmd->add_option("--train", a->req.train_path, "Training fingerprints: UJIIndoorLoc CSV, gzipped or plain")->required();
  cmd->add_option("--test", a->req.test_path, "Test fingerprints in the same format (default: none; see --holdout)");
  cmd->add_option("--holdout", a->holdout,
                  "Test on these groups of --train, train on the rest: user=ID[,ID...] or phone=ID[,ID...]");
  cmd->add_option("--split-by", a->split_by, "Hold out random whole groups of --train: user or phone (see --test-fraction)");
  cmd->add_option("--test-fraction", a->test_fraction, "Share of rows to hold out with --split-by (0-1)")
      ->check(CLI::Range(1e-9, 1.0 - 1e-9))->capture_default_str();
  cmd->add_option("--seed", a->seed, "Seed of the --split-by draw")->capture_default_str();
  cmd->add_option("--leave-one-out", a->leave_one_out,
                  "Test every group of --train in turn, trained on the others: user or phone");
  cmd->add_option("--k", a->req.config.k, "Neighbours that vote (count)")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--representation", a->representation,
                  std::string("RSSI representation: raw, positive, exponential, powed (default ") +
                      to_string(d.representation) + ")");
  cmd->add_option("--distance", a->distance,
                  std::string("Signal-space distance: euclidean, manhattan, sorensen (default ") + to_string(d.distance) + ")");
  cmd->add_option("--weight-power", a->req.config.weight_power,
                  "Vote weight 1/(distance + 1e-6)^P; 0 = majority vote")->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--smoothing", a->req.config.smoothing, "Probability share spread evenly over regions, [0, 1)")
      ->check(CLI::Range(0.0, 1.0 - 1e-9))->capture_default_str();
  cmd->add_option("--missing-dbm", a->req.config.missing_dbm, "RSSI of an access point not heard (dBm, < 0)")
      ->capture_default_str();
  cmd->add_flag("--baseline", a->req.baseline, "Also score the plain 1-NN baseline (raw dBm, Euclidean) on the same split");
  cmd->add_flag("--json", a->json, "Print one JSON summary object on stdout");
  add_command(cmd, [a, &globals] { return run_wifi_eval(*a, globals); });
}

}  // namespace vantage::cli
