#pragma once
// report.html of `vantage mission` (issue 9): one self-contained HTML page that a person
// opens in a browser with no network access. Inline CSS and SVG, no script; the seed's
// Fig. 14 PNGs (views[].nbv.figure, relative to OUTDIR) are referenced relatively so
// the page stays small and works wherever OUTDIR is copied. Sections:
//  1. header: site, seed, finished / stop reason, key figures;
//  2. the site map (north up, scale bar, metres) with the views numbered in the order
//     taken (stage-1 views in tour order, stage-2 views in another colour), the
//     Voronoi paths driven (blocked ones dashed red, with the obstacle added), true
//     and estimated positions;
//  3. the Fig. 14 of every next-best-view step with its gain, score and frontier;
//  4. coverage against views (stage boundary, baselines of --compare-baseline);
//  5. registration quality per scan (failed and flagged rows highlighted);
//  6. time per stage and the faults met.
// The input is the mission's summary.json (format: the lead's mission job); a missing or
// null field shows as an em dash rather than failing. Every text taken from it or from
// the map (names come from user files) is HTML-escaped. The page has no timestamp:
// the same summary and map give the same bytes.
#include <cstddef>
#include <string>
#include <vector>

#include "vantage/storage/site_map.hpp"

namespace vantage::jobs {

struct MissionReportConfig {
  std::string title{};           ///< <title> and heading; empty: "Vantage mission: <site>"
  double map_width_px = 940;     ///< width of the map picture (CSS pixels); height follows the site
  /// BadInput naming the field: map_width_px must lie in [320, 4000].
  void validate() const;
};

/// What write_mission_report did; starts as failure (nothing written).
struct MissionReportResult {
  bool written = false;
  std::string path{};              ///< the report file
  std::size_t bytes = 0;           ///< its size
  int views = 0;                   ///< view markers drawn (one per summary view)
  int nbv_figures = 0;             ///< Fig. 14 images referenced
  std::vector<std::string> warnings{};  ///< e.g. a figure named in the summary but not in OUTDIR
};

/// The page's HTML for a report that lies in `outdir` (image and output links are
/// relative to it). `summary_json` is the text of summary.json. BadInput when it is not
/// a JSON object. Warnings (missing figures) go to `result` when given.
std::string render_mission_report(const std::string& summary_json, const SiteMap& map,
                                  const std::string& outdir,
                                  const MissionReportConfig& config = {},
                                  MissionReportResult* result = nullptr);

/// Writes the report atomically (storage/atomic_file.hpp) to `path`, default
/// OUTDIR/report.html. Links are made relative to the folder of `path`. BadInput naming
/// the folder when `outdir` does not exist, and nothing is written then.
MissionReportResult write_mission_report(const std::string& outdir, const std::string& summary_json,
                                         const SiteMap& map, const std::string& path = {},
                                         const MissionReportConfig& config = {});

}  // namespace vantage::jobs
