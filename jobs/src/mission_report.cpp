// report.html of `vantage mission` (mission_report.hpp): the page, its header and key
// figures, and the atomic write. Sections are rendered by mission_report_{map,charts,
// tables}.cpp.
#include "vantage/jobs/mission_report.hpp"

#include <cmath>
#include <system_error>

#include "mission_report_parts.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/storage/atomic_file.hpp"

namespace vantage::jobs {

namespace fs = std::filesystem;
using namespace report;

namespace {

// One stylesheet, no external fonts: the page must render offline. No child
// combinators or entities here so the text stays plain for checkers.
constexpr const char* kCss = R"(
:root{--ink:#202124;--muted:#5f6368;--line:#dadce0;--s1:#1a73e8;--s2:#e8710a;--bad:#d93025;--flag:#f9ab00}
*{box-sizing:border-box}
body{margin:0;font:14px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;color:var(--ink);background:#f1f3f4}
main{max-width:1040px;margin:0 auto;padding:24px 20px 48px}
header.top{background:#fff;border:1px solid var(--line);border-radius:8px;padding:20px 24px;margin-bottom:20px}
h1{font-size:22px;margin:0 0 4px;font-weight:600}
h2{font-size:17px;margin:0 0 12px;font-weight:600}
section{background:#fff;border:1px solid var(--line);border-radius:8px;padding:18px 24px;margin-bottom:20px}
.sub{color:var(--muted);margin:0 0 14px}
.badge{display:inline-block;padding:1px 10px;border-radius:10px;font-size:12px;font-weight:600;vertical-align:2px;margin-left:8px}
.badge.ok{background:#e6f4ea;color:#137333}.badge.stop{background:#fef7e0;color:#b06000}
.cards{display:grid;grid-template-columns:repeat(auto-fill,minmax(270px,1fr));gap:10px}
.cards.faults{grid-template-columns:repeat(auto-fill,minmax(150px,1fr))}
.card{border:1px solid var(--line);border-radius:6px;padding:10px 12px;background:#fafbfc}
.card .v{font-size:20px;font-weight:600;white-space:nowrap}.card .k{font-size:12.5px;font-weight:500}
.card .d{color:var(--muted);font-size:12px;margin-top:2px}
.card.warn{border-color:var(--flag);background:#fffbeb}
.muted{color:var(--muted)}.ok{color:#137333}
svg{display:block;max-width:100%;height:auto}
figure{margin:0}figcaption{font-size:12.5px;color:var(--ink);margin-top:6px}
.mapfig figcaption{color:var(--muted)}
.grid{display:grid;grid-template-columns:repeat(auto-fill,minmax(230px,1fr));gap:16px}
.nbv img{width:100%;image-rendering:pixelated;border:1px solid var(--line);border-radius:4px;background:#fafafa}
.missing{aspect-ratio:1;display:flex;align-items:center;justify-content:center;text-align:center;padding:10px;border:1px dashed var(--line);color:var(--muted);border-radius:4px;font-size:12px}
.scroll{overflow-x:auto}
table{border-collapse:collapse;width:100%;font-size:12.5px}
th{text-align:left;font-weight:600;color:var(--muted);border-bottom:2px solid var(--line);padding:6px 7px;white-space:nowrap}
td{border-bottom:1px solid #eceff1;padding:4px 7px;vertical-align:top}
table.reg{font-size:12px}
td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
tr.fail td{background:#fce8e6}tr.flag td{background:#fef7e0}td.flagcell{background:#fef7e0}
.note{font-size:11.5px;color:var(--muted)}.nw{white-space:nowrap}
table.small{width:auto;min-width:60%;margin-top:14px}
ul.faults{margin:14px 0 0;padding-left:20px}
.outputs a{margin-right:12px}
footer{color:var(--muted);font-size:12px;text-align:center}
)";

std::string card(const std::string& value, const std::string& key, const std::string& sub = "") {
  std::string out = "<div class=\"card\"><div class=\"v\">" + value + "</div><div class=\"k\">" + key + "</div>";
  if (!sub.empty()) out += "<div class=\"d\">" + sub + "</div>";
  return out + "</div>";
}

std::string header(const Json& s, const std::vector<View>& views, const std::string& title) {
  const Json* stages = field(s, "stages");
  const Json* s1 = field(stages, "stage1");
  const Json* s2 = field(stages, "stage2");
  const Json* cov = field(s, "coverage");
  const Json* model = field(s, "model");
  const Json* pose = field(s, "pose_errors");
  const Json* finished = field(s, "finished");
  const std::string stop = text(&s, "stop_reason");
  std::string out = "<header class=\"top\">\n<h1>" + esc(title);
  if (finished && finished->is_boolean())
    out += finished->get<bool>() ? "<span class=\"badge ok\">finished</span>"
                                 : "<span class=\"badge stop\">stopped</span>";
  out += "</h1>\n<p class=\"sub\">seed " + fmt(number(&s, "seed"), 0) + " &#183; voxel " +
         fmt(number(&s, "voxel_size"), 2, "m") + " &#183; stop reason: " + (stop.empty() ? std::string(kDash) : esc(stop)) +
         "</p>\n";

  auto s1_scanned = number(s1, "views_scanned");
  auto s2_views = number(s2, "views");
  if (!s1_scanned || !s2_views) {  // fall back to counting the views themselves
    double n1 = 0, n2 = 0;
    for (const View& v : views) (v.stage == 2 ? n2 : n1) += v.skipped ? 0 : 1;
    if (!s1_scanned && !views.empty()) s1_scanned = n1;
    if (!s2_views && !views.empty()) s2_views = n2;
  }
  out += "<div class=\"cards\">";
  const Json* t = field(s, "time_s");
  out += card(fmt(s1_scanned, 0) + " + " + fmt(s2_views, 0), "views, stage 1 + 2",
              fmt(number(s1, "views_planned"), 0) + " planned in stage 1");
  out += card(fmt(number(&s, "distance_m"), 0, "m"), "distance driven",
              "stage 1 " + fmt(number(s1, "distance_m"), 0, "m") + " &#183; stage 2 " + fmt(number(s2, "distance_m"), 0, "m"));
  out += card(pct(number(cov, "surface")), "surface coverage",
              "stage 1 alone " + pct(number(cov, "stage1")) + " &#183; facade within " + mm(number(cov, "tolerance_m"), 0));
  out += card(mm(number(model, "error_mean_m")), "model error, mean", "p95 " + mm(number(model, "error_p95_m")));
  out += card(mm(number(pose, "mean_translation_m")), "scan pose error, mean",
              "p95 " + mm(number(pose, "p95_translation_m")) + " &#183; rotation " +
                  fmt(number(pose, "mean_rotation_deg"), 2, "&#176;"));
  out += card(duration(number(t, "total")), "total time",
              "stage 1 " + duration(number(t, "stage1")) + " &#183; stage 2 " + duration(number(t, "stage2")));
  out += "</div>\n";
  if (model)
    out += "<p class=\"sub\" style=\"margin:12px 0 0\">mesh " + fmt(number(model, "vertices"), 0) +
           " vertices, " + fmt(number(model, "triangles"), 0) + " triangles</p>\n";
  return out + "</header>\n";
}

std::string outputs(const Json& s, const fs::path& outdir, const fs::path& link_base) {
  const Json* o = field(s, "outputs");
  if (!o || !o->is_object()) return {};
  std::string links;
  for (auto it = o->begin(); it != o->end(); ++it) {
    if (!it->is_string() || it.key() == "report") continue;
    const std::string rel = it->get<std::string>();
    links += "<a href=\"" + esc(url(link(outdir, link_base, rel))) + "\">" + esc(rel) + "</a> ";
  }
  return links.empty() ? std::string() : "<p class=\"outputs\">Files: " + links + "</p>\n";
}

std::string section(const char* id, const char* title, const std::string& body) {
  return std::string("<section id=\"") + id + "\">\n<h2>" + title + "</h2>\n" + body + "</section>\n";
}

}  // namespace

namespace report {

const char* stylesheet() { return kCss; }

std::string render(const std::string& summary_json, const SiteMap& map, const fs::path& outdir,
                   const fs::path& link_base, const MissionReportConfig& config, MissionReportResult& result) {
  config.validate();
  Json s;
  try {
    s = Json::parse(summary_json);
  } catch (const Json::exception& e) {
    throw bad_input(std::string("mission summary is not valid JSON: ") + e.what());
  }
  if (!s.is_object()) throw bad_input("mission summary must be a JSON object");
  const std::vector<View> views = read_views(s);
  result.views = 0;
  for (const View& v : views) result.views += (v.truth || v.estimate || v.target) ? 1 : 0;

  std::string site = text(&s, "site");
  const std::string title = !config.title.empty() ? config.title
                                                  : "Vantage mission: " + (site.empty() ? std::string("site") : site);
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\" />\n"
                     "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\" />\n<title>" +
                     esc(title) + "</title>\n<style>" + kCss + "</style>\n</head>\n<body>\n<main>\n";
  html += header(s, views, title);

  int n1 = 0, n2 = 0;
  for (const View& v : views) (v.stage == 2 ? n2 : n1)++;
  html += section("map", "Site map, views and paths driven",
                  "<figure class=\"mapfig\">\n" + map_svg(s, views, map, config.map_width_px) +
                      "<figcaption>North up, local metres (x east, y north). " + std::to_string(n1) +
                      " stage-1 views numbered in tour order, " + std::to_string(n2) +
                      " stage-2 views continuing the count; each marker sits at the true position, the "
                      "&#215; at the fused estimate. Hover a marker or path for details.</figcaption>\n</figure>\n");
  html += section("nbv", "Next-best-view steps (seed Fig. 14)",
                  "<p class=\"sub\">Voxel model projected on the ground plane before each stage-2 scan: "
                  "unseen (yellow, green on building footprints), seen-occupied (black), seen-empty "
                  "(white), earlier views (red), chosen view (orange).</p>\n" +
                      nbv_grid(views, outdir, link_base, result));
  html += section("coverage", "Coverage against views", coverage_svg(s, views) + baseline_table(s, views));
  html += section("registration", "Registration quality per scan",
                  "<p class=\"sub\">Registered by the final pose graph, by the scan's registration "
                  "against the model while driving (model), or to the map's walls (map). "
                  "Highlighted: red, failed or skipped (fused pose kept); amber, "
                  "flagged or region mismatch. Pose errors are against the simulator's truth "
                  "(translation &#183; rotation).</p>\n<div class=\"scroll\">\n" + registration_table(views) +
                      "</div>\n");
  html += section("time", "Time per stage", time_svg(s) + stage_table(s));
  html += section("faults", "Faults and recovery", faults_section(s, views));
  html += "<footer>" + outputs(s, outdir, link_base) +
          "Generated by Vantage from summary.json; self-contained, no network needed.</footer>\n";
  html += "</main>\n</body>\n</html>\n";
  return html;
}

}  // namespace report

void MissionReportConfig::validate() const {
  if (!(map_width_px >= 320 && map_width_px <= 4000))
    throw bad_input("map_width_px must lie in [320, 4000] pixels, got " + fixed(map_width_px, 1));
}

std::string render_mission_report(const std::string& summary_json, const SiteMap& map, const std::string& outdir,
                                  const MissionReportConfig& config, MissionReportResult* result) {
  MissionReportResult local;
  MissionReportResult& r = result ? *result : local;
  return report::render(summary_json, map, outdir, outdir, config, r);
}

MissionReportResult write_mission_report(const std::string& outdir, const std::string& summary_json,
                                         const SiteMap& map, const std::string& path,
                                         const MissionReportConfig& config) {
  std::error_code ec;
  if (outdir.empty() || !fs::is_directory(outdir, ec))
    throw bad_input("output folder does not exist", {.file = outdir});
  MissionReportResult result;
  result.path = path.empty() ? (fs::path(outdir) / "report.html").string() : path;
  fs::path base = fs::path(result.path).parent_path();
  if (base.empty()) base = ".";
  const std::string html = report::render(summary_json, map, outdir, base, config, result);
  write_file_atomically(result.path, html);
  result.bytes = html.size();
  result.written = true;
  return result;
}

}  // namespace vantage::jobs
