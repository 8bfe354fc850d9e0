#pragma once
// Private pieces of the batch pipeline (batch_job.hpp): what became of each link and
// scan, and the two reports.
#include <string>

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
                       const std::vector<std::string>& scan_names);

/// report.html's text: the figures, the graph over the map (`map` may be empty), the
/// links worst first and the scans.
std::string batch_html(const BatchRequest& request, const BatchJobResult& result, const SiteMap* map,
                       const std::vector<Point2>& positions);

}  // namespace vantage::jobs::batch
