// The evaluation's rows and tables (evaluate_parts.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "evaluate_parts.hpp"

namespace vantage::jobs::evaluate {

using nlohmann::json;

namespace {

std::optional<double> num(const json& j, std::initializer_list<const char*> path) {
  const json* at = &j;
  for (const char* k : path) {
    if (!at->is_object() || !at->contains(k)) return std::nullopt;
    at = &(*at)[k];
  }
  return at->is_number() ? std::optional<double>(at->get<double>()) : std::nullopt;
}

json opt(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

/// The figures of the table, the key of each in evaluate.json, and whether less is better.
struct Figure {
  const char* key;
  std::optional<double> RunRow::*field;
  bool less_is_better;
};
const Figure kFigures[] = {
    {"views", &RunRow::views, true},
    {"distance_m", &RunRow::distance_m, true},
    {"coverage", &RunRow::coverage, false},
    {"of_ceiling", &RunRow::of_ceiling, false},
    {"true_poses_of_ceiling", &RunRow::true_poses_of_ceiling, false},
    {"model_error_mm", &RunRow::model_error_mm, true},
    {"pose_error_p95_mm", &RunRow::pose_p95_mm, true},
    {"time_s", &RunRow::time_s, true},
};

/// The first view after which `curve` reaches `target` (surface coverage), else none.
std::optional<double> views_to_reach(const std::vector<double>& curve, double target) {
  for (std::size_t i = 0; i < curve.size(); ++i)
    if (curve[i] >= target - 1e-12) return static_cast<double>(i + 1);
  return std::nullopt;
}

std::string cell(const std::optional<double>& v, int decimals, double scale = 1) {
  if (!v) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, *v * scale);
  return buf;
}

}  // namespace

RunRow row_of(const std::string& method, std::uint64_t seed, const json& s, const std::string& error) {
  RunRow r;
  r.method = method;
  r.seed = seed;
  r.error = error;
  if (!s.is_object()) {
    if (r.error.empty()) r.error = "no summary";
    return r;
  }
  r.stop_reason = s.value("stop_reason", "");
  r.stage1_views = num(s, {"stages", "stage1", "views"});
  r.stage2_views = num(s, {"stages", "stage2", "views"});
  r.distance_m = num(s, {"distance_m"});
  r.coverage = num(s, {"coverage", "surface"});
  r.of_ceiling = num(s, {"coverage", "of_ceiling"});
  r.true_poses = num(s, {"coverage", "surface_true_poses"});
  r.true_poses_of_ceiling = num(s, {"coverage", "true_poses_of_ceiling"});
  r.ceiling = num(s, {"coverage", "ceiling"});
  if (auto e = num(s, {"model", "error_mean_m"})) r.model_error_mm = *e * 1000;
  if (auto e = num(s, {"pose_errors", "p95_translation_m"})) r.pose_p95_mm = *e * 1000;
  if (auto e = num(s, {"pose_errors", "max_translation_m"})) r.pose_max_mm = *e * 1000;
  r.time_s = num(s, {"time_s", "total"});
  const json& cov = s.value("coverage", json::object());
  if (cov.contains("views_to") && cov["views_to"].contains("mission")) r.views_to = cov["views_to"]["mission"];
  if (cov.contains("curve") && cov["curve"].contains("mission"))
    for (const json& p : cov["curve"]["mission"]) {
      const double c = p.value("coverage", 0.0);
      const double y = p.contains("of_ceiling") && p["of_ceiling"].is_number() ? p["of_ceiling"].get<double>() : c;
      r.curve.push_back({p.value("views", 0), y});
      r.coverage_curve.push_back(c);
    }
  r.views = static_cast<double>(r.curve.size());
  return r;
}

json table_json(const std::string& site, const std::vector<RunRow>& rows) {
  json runs = json::array();
  for (const RunRow& r : rows) {
    json j = {{"method", r.method}, {"seed", r.seed}};
    if (!r.error.empty()) j["error"] = r.error;
    for (const Figure& f : kFigures) j[f.key] = opt(r.*f.field);
    j["stage1_views"] = opt(r.stage1_views);
    j["stage2_views"] = opt(r.stage2_views);
    j["coverage_true_poses"] = opt(r.true_poses);
    j["ceiling"] = opt(r.ceiling);
    j["pose_error_max_mm"] = opt(r.pose_max_mm);
    j["views_to"] = r.views_to;
    j["stop_reason"] = r.stop_reason;
    runs.push_back(j);
  }
  // Mean and worst of each figure per method, over the runs that finished.
  json methods = json::object();
  std::vector<std::string> names;
  for (const RunRow& r : rows)
    if (std::find(names.begin(), names.end(), r.method) == names.end()) names.push_back(r.method);
  for (const std::string& m : names) {
    json per = json::object();
    for (const Figure& f : kFigures) {
      std::vector<double> v;
      for (const RunRow& r : rows)
        if (r.method == m && r.error.empty() && (r.*f.field)) v.push_back(*(r.*f.field));
      if (v.empty()) continue;
      double mean = 0;
      for (double x : v) mean += x / static_cast<double>(v.size());
      per[f.key] = {{"mean", mean}, {"worst", f.less_is_better ? *std::max_element(v.begin(), v.end())
                                                              : *std::min_element(v.begin(), v.end())},
                    {"runs", v.size()}};
    }
    methods[m] = per;
  }
  // The views each method needs to reach what the seed's method ends with, seed by seed.
  json versus = json::array();
  for (const RunRow& seed_run : rows) {
    if (seed_run.method != "seed" || !seed_run.error.empty() || !seed_run.coverage) continue;
    json row = {{"seed", seed_run.seed}, {"seed_method_coverage", *seed_run.coverage},
                {"seed_method_views", seed_run.views ? json(*seed_run.views) : json(nullptr)}};
    for (const RunRow& r : rows) {
      if (r.seed != seed_run.seed || r.method == "seed" || !r.error.empty()) continue;
      const auto n = views_to_reach(r.coverage_curve, *seed_run.coverage);
      row[r.method] = {{"views", opt(n)},
                       {"fewer", n && seed_run.views && *seed_run.views > 0 ? json(1 - *n / *seed_run.views)
                                                                            : json(nullptr)}};
    }
    versus.push_back(row);
  }
  return {{"site", site}, {"runs", runs}, {"methods", methods}, {"versus_seed_method", versus}};
}

std::string table_markdown(const std::string& site, const std::vector<RunRow>& rows, const json& table) {
  std::string md = "# Evaluation of " + site + "\n\n";
  md += "| method | seed | views | distance m | coverage % | of ceiling % | true poses, of ceiling % | model error mm | "
        "pose p95 mm | time s | views to 95 / 99 % |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const RunRow& r : rows) {
    if (!r.error.empty()) {
      md += "| " + r.method + " | " + std::to_string(r.seed) + " | failed: " + r.error + " |\n";
      continue;
    }
    auto to = [&](const char* k) {
      return r.views_to.is_object() && r.views_to.contains(k) && r.views_to[k].is_number()
                 ? std::to_string(r.views_to[k].get<int>())
                 : std::string("-");
    };
    md += "| " + r.method + " | " + std::to_string(r.seed) + " | " + cell(r.views, 0) + " | " + cell(r.distance_m, 0) +
          " | " + cell(r.coverage, 2, 100) + " | " + cell(r.of_ceiling, 2, 100) + " | " +
          cell(r.true_poses_of_ceiling, 2, 100) + " | " + cell(r.model_error_mm, 1) + " | " + cell(r.pose_p95_mm, 0) +
          " | " + cell(r.time_s, 0) + " | " + to("95") + " / " + to("99") + " |\n";
  }
  for (const char* which : {"mean", "worst"}) {
    for (const auto& [m, per] : table.at("methods").items()) {
      auto v = [&](const char* key, int decimals, double scale) {
        return per.contains(key) ? cell(per[key][which].get<double>(), decimals, scale) : std::string("-");
      };
      md += std::string("| **") + m + " " + which + "** | | " + v("views", 1, 1) + " | " + v("distance_m", 0, 1) + " | " +
            v("coverage", 2, 100) + " | " + v("of_ceiling", 2, 100) + " | " + v("true_poses_of_ceiling", 2, 100) +
            " | " + v("model_error_mm", 1, 1) + " | " + v("pose_error_p95_mm", 0, 1) + " | " + v("time_s", 0, 1) +
            " | |\n";
    }
  }
  const json& versus = table.at("versus_seed_method");
  if (!versus.empty()) {
    md += "\nViews to reach the coverage the seed's method ends with, in the same seed:\n\n"
          "| seed | seed's method: coverage % | its views | vantage: views | fewer % | stage1: views | fewer % |\n"
          "|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const json& r : versus) {
      auto part = [&](const char* m) {
        if (!r.contains(m)) return std::string("- | -");
        const json& x = r[m];
        const std::string n = x["views"].is_number() ? std::to_string(x["views"].get<int>()) : "never";
        const std::string f = x["fewer"].is_number() ? cell(x["fewer"].get<double>(), 1, 100) : "-";
        return n + " | " + f;
      };
      md += "| " + std::to_string(r["seed"].get<std::uint64_t>()) + " | " +
            cell(r["seed_method_coverage"].get<double>(), 2, 100) + " | " +
            (r["seed_method_views"].is_number() ? std::to_string(r["seed_method_views"].get<int>()) : "-") + " | " +
            part("vantage") + " | " + part("stage1") + " |\n";
    }
  }
  return md;
}

}  // namespace vantage::jobs::evaluate
