#pragma once
// Private pieces of the mission report (mission_report.hpp): tolerant access to
// summary.json (a missing, null or mistyped field reads as absent), HTML escaping and
// number formatting, and the renderers of each section. Every function returning HTML
// returns it ready to paste: text from the summary or the map is escaped inside.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vantage/jobs/mission_report.hpp"

namespace vantage::jobs::report {

using Json = nlohmann::json;

/// The em dash shown for a missing value (an entity, so the page is plain ASCII).
inline constexpr const char* kDash = "&#8212;";

// --- summary access ---------------------------------------------------------------
/// j[key] when j is an object holding a non-null key, else nullptr.
const Json* field(const Json& j, const char* key);
const Json* field(const Json* j, const char* key);
/// A finite number at j[key], else nullopt.
std::optional<double> number(const Json* j, const char* key);
/// A string at j[key] (numbers and booleans as JSON text), else "".
std::string text(const Json* j, const char* key);
/// An [x, y] pair of finite numbers.
std::optional<Point2> point(const Json* j);
std::optional<Point2> point(const Json* j, const char* key);

// --- text ---------------------------------------------------------------------------
/// HTML-escapes & < > " ' (safe in text and in quoted attribute values).
std::string esc(std::string_view s);
/// "%.*f" in the C locale; "-0" printed as "0".
std::string fixed(double v, int decimals);
/// A number with thousands separators: 1234567.8 -> "1,234,568" (decimals = 0).
std::string grouped(double v, int decimals = 0);
/// Formatted value with a unit, or kDash.
std::string fmt(std::optional<double> v, int decimals, std::string_view unit = "");
/// A share in [0, 1] as a percentage ("96.3 %"), or kDash.
std::string pct(std::optional<double> share, int decimals = 1);
/// Metres shown as millimetres ("8.0 mm"), or kDash.
std::string mm(std::optional<double> metres, int decimals = 1);
/// An error length: millimetres below 1 m (no decimals from 100 mm), else metres.
std::string length(std::optional<double> metres);
/// Seconds as "42.0 s", "3 min 05 s" or "1 h 02 min", or kDash.
std::string duration(std::optional<double> seconds);
/// A relative path as a URL reference (percent-encodes all but unreserved and '/').
std::string url(const std::filesystem::path& relative);

/// The reports' one stylesheet (no external fonts: pages render offline).
const char* stylesheet();

// --- views ----------------------------------------------------------------------------
/// One entry of summary.views, flattened for the renderers.
struct View {
  int number = 0;       ///< 1-based position in summary.views (the order taken)
  int index = 0;        ///< its "index" (what paths[].to_view refers to)
  int stage = 1;
  bool skipped = false;
  std::optional<Point2> truth, estimate, target;
  const Json* json = nullptr;
};
std::vector<View> read_views(const Json& summary);
/// The 1-based view number of paths[].to_view, or 0.
int view_number(const std::vector<View>& views, const Json* to_view);
/// Registration verdict of a view: 0 fine, 1 flagged, 2 failed or skipped.
int severity(const View& v);

// --- sections ------------------------------------------------------------------------
std::string map_svg(const Json& summary, const std::vector<View>& views, const SiteMap& map,
                    double width_px);
std::string coverage_svg(const Json& summary, const std::vector<View>& views);
std::string time_svg(const Json& summary);
std::string nbv_grid(const std::vector<View>& views, const std::filesystem::path& outdir,
                     const std::filesystem::path& link_base, MissionReportResult& result);
std::string registration_table(const std::vector<View>& views);
std::string faults_section(const Json& summary, const std::vector<View>& views);
std::string stage_table(const Json& summary);
std::string baseline_table(const Json& summary, const std::vector<View>& views);

/// `rel` (relative to outdir, or absolute) as a reference from link_base.
std::filesystem::path link(const std::filesystem::path& outdir, const std::filesystem::path& link_base,
                           const std::string& rel);

/// The whole page; link_base is the folder the page will lie in.
std::string render(const std::string& summary_json, const SiteMap& map,
                   const std::filesystem::path& outdir, const std::filesystem::path& link_base,
                   const MissionReportConfig& config, MissionReportResult& result);

}  // namespace vantage::jobs::report
