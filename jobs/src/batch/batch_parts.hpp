#pragma once
// Private pieces of the batch pipeline (batch_job.hpp): what became of each link and
// scan, and the two reports.
#include <nlohmann/json.hpp>

#include <array>
#include <map>
#include <optional>
#include <string>
#include <utility>

#include "vantage/jobs/batch_job.hpp"
#include "vantage/storage/site_map.hpp"

namespace vantage::jobs::batch {

/// Below this share of a source's points matched, an accepted link is weak.
inline constexpr double kWeakOverlap = 0.2;

/// The links of `result.batch`, worst first: outliers by edge error, weak and good
/// links by edge error, then gated and failed ones.
std::vector<BatchLink> classify_links(const registration::BatchResult& batch);

/// batch.json's text (the request's settings, the scale, every link and scan, the graph,
/// the phases' times and the outputs).
std::string batch_json(const BatchRequest& request, const BatchJobResult& result,
                       const std::vector<std::string>& scan_names, const std::vector<Pose>& initial,
                       const nlohmann::json& config);

/// report.html's text: the figures, the graph over the map (`map` may be empty), the
/// links worst first and the scans.
std::string batch_html(const BatchRequest& request, const BatchJobResult& result, const SiteMap* map,
                       const std::vector<Point2>& positions);

/// j as a whole number in [lo, hi]; BadInput naming `what` and the file otherwise (a
/// float or out-of-range value cast to an integer would be undefined behaviour).
std::int64_t whole(const nlohmann::json& j, std::int64_t lo, std::int64_t hi, const char* what,
                   const std::string& path);

/// What a run's poses and outputs depend on besides the store: the effective settings.
nlohmann::json config_key(const registration::BatchConfig& config, double mesh_voxel, double grid_voxel,
                          double cloud_voxel);

/// The last run's results in OUTDIR (its batch.json), for --incremental.
struct Earlier {
  nlohmann::json config;                                                   ///< its config_key
  std::map<std::pair<std::int64_t, std::int64_t>, registration::PairResult> links;  ///< by (target, source) id
  std::map<std::int64_t, std::array<double, 16>> initial;                  ///< each scan's initial pose then
};
/// Nullopt when there is no batch.json; BadInput naming it when it cannot be read back.
std::optional<Earlier> read_earlier(const std::string& path);

}  // namespace vantage::jobs::batch
