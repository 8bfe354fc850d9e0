#pragma once
// Internal: the evaluation's rows, tables and plot (evaluate_job.hpp).
#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vantage::jobs::evaluate {

struct CurvePoint {
  int views = 0;
  double of_ceiling = 0;  ///< or the surface coverage where the site has no ceiling
};

/// One mission's figures, read from its summary.json.
struct RunRow {
  std::string method;
  std::uint64_t seed = 0;
  std::string error;  ///< not empty: the mission failed or was stopped
  std::string stop_reason;
  std::optional<double> views, stage1_views, stage2_views, distance_m, coverage, of_ceiling, true_poses,
      true_poses_of_ceiling, ceiling, model_error_mm, pose_p95_mm, pose_max_mm, time_s;
  nlohmann::json views_to;  ///< {"90": n, ...} of its own curve
  std::vector<CurvePoint> curve;
  std::vector<double> coverage_curve;  ///< surface coverage after each view (for the views comparison)
};

RunRow row_of(const std::string& method, std::uint64_t seed, const nlohmann::json& summary, const std::string& error);

/// evaluate.json: the runs, mean and worst per method and figure, and per seed the views
/// each method needs to reach the coverage the seed's method ends with.
nlohmann::json table_json(const std::string& site, const std::vector<RunRow>& rows);
std::string table_markdown(const std::string& site, const std::vector<RunRow>& rows, const nlohmann::json& table);

/// Share of the ceiling after every view, one line per run coloured by method.
void write_curves_png(const std::string& path, const std::vector<RunRow>& rows);

}  // namespace vantage::jobs::evaluate
