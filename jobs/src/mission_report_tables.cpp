// The report's HTML tables and figure grid (mission_report.hpp, sections 3, 5 and 6):
// Fig. 14 of each next-best-view step, registration quality per scan, the stages, the
// baselines and the faults.
#include <cmath>
#include <system_error>

#include "mission_report_parts.hpp"

namespace vantage::jobs::report {

namespace fs = std::filesystem;

namespace {

std::string td(const std::string& html, const char* cls = nullptr) {
  return cls ? std::string("<td class=\"") + cls + "\">" + html + "</td>" : "<td>" + html + "</td>";
}

std::string pose_error(const Json* e) {
  const auto t = number(e, "translation_m");
  const auto r = number(e, "rotation_deg");
  if (!t && !r) return kDash;
  return length(t) + " &#183; " + fmt(r, 2, "&#176;");
}

std::string view_ref(int number) {
  std::string out = "#";  // appended: "#" + std::to_string() trips GCC 12's -Wrestrict (PR 105329)
  return out.append(std::to_string(number));
}

}  // namespace

std::string nbv_grid(const std::vector<View>& views, const fs::path& outdir, const fs::path& link_base,
                     MissionReportResult& result) {
  std::string out;
  int step = 0;
  std::optional<double> before;  // coverage after the view scanned before this one
  for (const View& v : views) {
    const auto after = v.skipped ? std::nullopt : number(v.json, "coverage_after");
    const std::optional<double> prior = before;
    if (after) before = after;
    const Json* nbv = field(v.json, "nbv");
    if (!nbv || !nbv->is_object()) continue;
    ++step;
    // What the view was chosen for against what it added (issue 15: every view adds).
    const std::string added =
        after && prior ? " &#183; added " + fixed(100 * (*after - *prior), 2) + " points" : std::string();
    out += "<figure class=\"nbv\">";
    const std::string fig = text(nbv, "figure");
    std::error_code ec;
    const fs::path file = fs::path(fig).is_absolute() ? fs::path(fig) : outdir / fig;
    if (!fig.empty() && fs::is_regular_file(file, ec)) {
      const std::string ref = esc(url(link(outdir, link_base, fig)));
      out += "<a href=\"" + ref + "\"><img src=\"" + ref + "\" alt=\"Fig. 14, next-best-view step " +
             std::to_string(step) + "\" loading=\"lazy\" /></a>";
      ++result.nbv_figures;
    } else {
      out += "<div class=\"missing\">" + std::string(fig.empty() ? "no figure" : "figure not found: " + esc(fig)) +
             "</div>";
      if (!fig.empty()) result.warnings.push_back("next-best-view figure not found: " + file.string());
    }
    out += "<figcaption><b>Step " + std::to_string(step) + "</b> &#183; view " + view_ref(v.number) +
           "<br />gain " + fmt(number(nbv, "gain"), 0) + added + " &#183; score " + fmt(number(nbv, "score"), 1) +
           "<br />frontier " + fmt(number(nbv, "frontier"), 0) + "<br /><span class=\"muted\">" +
           fmt(number(nbv, "candidates"), 0) + " candidates &#183; " + duration(number(nbv, "time_s")) +
           "</span></figcaption></figure>\n";
  }
  if (!step) return "<p class=\"muted\">No next-best-view step was taken.</p>\n";
  return "<div class=\"grid\">\n" + out + "</div>\n";
}

std::string registration_table(const std::vector<View>& views) {
  if (views.empty()) return "<p class=\"muted\">No view was attempted.</p>\n";
  std::string out =
      "<table class=\"reg\">\n<thead><tr><th>View</th><th>Scan</th><th>Stage</th><th>Status (tries)</th>"
      "<th>Registration</th><th>RMSE</th><th>Inliers</th>"
      "<th title=\"fused odometry/GPS estimate against truth\">Pose error before</th>"
      "<th title=\"registered pose against truth\">Pose error after</th><th>Region (p)</th>"
      "<th>Coverage after</th></tr></thead>\n<tbody>\n";
  for (const View& v : views) {
    const int sev = severity(v);
    const Json* reg = field(v.json, "registration");
    const Json* region = field(v.json, "region");
    out += sev == 2 ? "<tr class=\"fail\">" : sev == 1 ? "<tr class=\"flag\">" : "<tr>";
    out += td(std::to_string(v.number), "num");
    out += td(fmt(number(v.json, "scan_id"), 0), "num");
    std::string stage = std::to_string(v.stage);
    if (const Json* link = field(v.json, "link"); link && link->is_object())  // mission_link.hpp
      stage += "<div class=\"note\">link for scan " + fmt(number(link, "scan"), 0) + ", " +
               fmt(number(link, "apart_m"), 0, "m") + " by road from scan " + fmt(number(link, "to"), 0) + "</div>";
    out += td(stage, "num");
    const std::string status = text(v.json, "status");
    std::string st = status.empty() ? std::string(kDash) : esc(status);
    if (const auto tries = number(v.json, "attempts"); tries && *tries != 1) st += " (" + fixed(*tries, 0) + ")";
    out += td(st, "nw");
    std::string rs = text(reg, "status");
    std::string reg_html = rs.empty() ? kDash : esc(rs);
    if (const std::string by = text(reg, "by"); !by.empty()) reg_html += " (" + esc(by) + ")";
    if (const std::string note = text(reg, "note"); !note.empty())
      reg_html += "<div class=\"note\">" + esc(note) + "</div>";
    out += td(reg_html);
    out += td(length(number(reg, "rmse")), "num");
    out += td(pct(number(reg, "inlier_fraction"), 0), "num");
    out += td(pose_error(field(v.json, "pose_error_initial")), "num");
    out += td(pose_error(field(v.json, "pose_error")), "num");
    if (region) {
      const std::string name = text(region, "name"), truth = text(region, "true");
      std::string cell = (name.empty() ? std::string(kDash) : esc(name)) + " (" +
                         fmt(number(region, "probability"), 2) + ")";
      const bool wrong = !truth.empty() && truth != name;
      if (wrong) cell += "<div class=\"note\">true: " + esc(truth) + "</div>";
      out += td(cell, wrong ? "nw flagcell" : "nw");
    } else {
      out += td(kDash);
    }
    out += td(pct(number(v.json, "coverage_after")), "num");
    out += "</tr>\n";
  }
  return out + "</tbody>\n</table>\n";
}

std::string stage_table(const Json& summary) {
  const Json* stages = field(summary, "stages");
  const Json* s1 = field(stages, "stage1");
  const Json* s2 = field(stages, "stage2");
  const Json* t = field(summary, "time_s");
  std::string out =
      "<table class=\"small\">\n<thead><tr><th>Stage</th><th>Views planned</th><th>Scanned</th>"
      "<th>Skipped</th><th>Distance</th><th>Time</th></tr></thead>\n<tbody>\n";
  out += "<tr><td>1 &#183; initial views (art gallery, tour)</td>" + td(fmt(number(s1, "views_planned"), 0), "num") +
         td(fmt(number(s1, "views_scanned"), 0), "num") + td(fmt(number(s1, "views_skipped"), 0), "num") +
         td(fmt(number(s1, "distance_m"), 1, "m"), "num") +
         td(duration(number(s1, "time_s") ? number(s1, "time_s") : number(t, "stage1")), "num") + "</tr>\n";
  std::string s2_name = "2 &#183; next-best views (voxel model)";
  if (const auto links = number(s2, "link_views"); links && *links > 0)
    s2_name += ", " + fixed(*links, 0) + " of them link views";
  out += "<tr><td>" + s2_name + "</td>" + td(kDash, "num") +
         td(fmt(number(s2, "views"), 0), "num") + td(fmt(number(s2, "views_skipped"), 0), "num") +
         td(fmt(number(s2, "distance_m"), 1, "m"), "num") +
         td(duration(number(s2, "time_s") ? number(s2, "time_s") : number(t, "stage2")), "num") + "</tr>\n";
  return out + "</tbody>\n</table>\n";
}

std::string baseline_table(const Json& summary, const std::vector<View>& views) {
  const Json* baseline = field(summary, "baseline");
  const Json* coverage = field(summary, "coverage");
  const Json* to = field(coverage, "views_to");
  int scanned = 0;
  for (const View& v : views) scanned += v.skipped ? 0 : 1;
  const auto views_to = [&](const char* key) {
    const Json* t = field(to, key);
    return td(fmt(number(t, "95"), 0) + " &#183; " + fmt(number(t, "99"), 0), "num");
  };
  std::string out =
      "<table class=\"small\">\n<thead><tr><th>Method (same run)</th><th>Views</th><th>Surface coverage</th>"
      "<th title=\"coverage / the share of the facade any reachable position can capture\">Of the ceiling</th>"
      "<th title=\"views until 95 % and 99 % of the ceiling\">Views to 95 &#183; 99 %</th>"
      "<th>Distance</th><th>Time</th></tr></thead>\n<tbody>\n";
  out += "<tr><td><b>this mission</b> (both stages)</td>" + td(std::to_string(scanned), "num") +
         td(pct(number(coverage, "surface")), "num") + td(pct(number(coverage, "of_ceiling")), "num") +
         views_to("mission") + td(fmt(number(&summary, "distance_m"), 1, "m"), "num") +
         td(duration(number(field(summary, "time_s"), "total")), "num") + "</tr>\n";
  const struct { const char* key; const char* name; } rows[] = {
      {"stage1_only", "stage 1 alone"},
      {"seed_method", "seed's method as written (random samples, no targeting; planned positions, true poses)"}};
  for (const auto& [key, name] : rows) {
    const Json* b = field(baseline, key);
    if (!b) continue;
    out += std::string("<tr><td>") + name + "</td>" + td(fmt(number(b, "views"), 0), "num") +
           td(pct(number(b, "coverage")), "num") + td(pct(number(b, "coverage_of_ceiling")), "num") + views_to(key) +
           td(fmt(number(b, "distance_m"), 1, "m"), "num") + td(duration(number(b, "time_s")), "num") + "</tr>\n";
  }
  out += "</tbody>\n</table>\n";
  if (const auto c = number(coverage, "ceiling"))
    out += "<p class=\"sub\">Ceiling: " + pct(c) +
           " of the true facade area can be captured from some position the robot can reach (dense positions, "
           "the scanner's range, field of view and grazing limits, occlusion by the whole scene).</p>\n";
  return out;
}

std::string faults_section(const Json& summary, const std::vector<View>& views) {
  const Json* faults = field(summary, "faults");
  const std::pair<const char*, const char*> counts[] = {
      {"scan_retries", "scan retries"},       {"views_skipped", "views skipped"},
      {"paths_blocked", "paths blocked"},     {"registration_failed", "registrations failed"},
      {"gps_rejected", "GPS fixes rejected"}, {"blocked_by_map", "stops at mapped buildings"}};
  std::string out = "<div class=\"cards faults\">";
  double any = 0;
  for (const auto& [key, name] : counts) {
    const auto n = number(faults, key);
    any += n.value_or(0);
    out += std::string("<div class=\"card") + (n && *n > 0 ? " warn" : "") + "\"><div class=\"v\">" +
           fmt(n, 0) + "</div><div class=\"k\">" + name + "</div></div>";
  }
  out += "</div>\n";

  std::string items;
  const Json* paths = field(summary, "paths");
  if (paths && paths->is_array())
    for (const Json& p : *paths)
      if (text(&p, "status") == "blocked") {
        const int n = view_number(views, field(&p, "to_view"));
        items += "<li>Path to view " + (n ? view_ref(n) : std::string(kDash)) + " blocked after " +
                 fmt(number(&p, "length_m"), 1, "m") + "; replanned around the obstacle.</li>\n";
      }
  if (const Json* obs = field(summary, "obstacles_added"); obs && obs->is_array())
    for (const Json& o : *obs) {
      const auto at = point(&o, "at");
      const std::string what = text(&o, "what");
      items += "<li>Obstacle added to the map: " + (what.empty() ? std::string("unmapped obstacle") : esc(what)) +
               (at ? " at (" + fixed(at->x(), 1) + ", " + fixed(at->y(), 1) + ")" : std::string()) +
               ", radius " + fmt(number(&o, "radius"), 1, "m") +
               (text(&o, "note").empty() ? std::string() : " (" + esc(text(&o, "note")) + ")") + ".</li>\n";
    }
  // Stops at buildings the map shows: the estimate was off; the robot re-localized.
  if (const Json* rel = field(summary, "relocalizations"); rel && rel->is_array())
    for (const Json& r : *rel) {
      const bool accepted = field(&r, "accepted") && field(&r, "accepted")->is_boolean() && field(&r, "accepted")->get<bool>();
      items += "<li>Stopped by " + esc(text(&r, "what")) + ", which the map shows, on the way to stage-" +
               fmt(number(&r, "stage"), 0) + " view " + fmt(number(&r, "view"), 0) + ": nothing put on the map; " +
               (accepted ? "re-localized against the map's walls (" + fmt(number(&r, "inliers"), 0) +
                               " returns, pose error " + fmt(number(&r, "error_before_m"), 2, "m") + " before, " +
                               fmt(number(&r, "error_after_m"), 2, "m") + " after)"
                         : "no re-localization (" + esc(text(&r, "note")) + ")") +
               ".</li>\n";
    }
  for (const View& v : views) {
    const auto attempts = number(v.json, "attempts");
    if (v.skipped)
      items += "<li>View " + view_ref(v.number) + " skipped after " + fmt(attempts, 0) + " attempts.</li>\n";
    else if (attempts && *attempts > 1)
      items += "<li>View " + view_ref(v.number) + " scanned on attempt " + fmt(attempts, 0) + ".</li>\n";
    const Json* reg = field(v.json, "registration");
    if (!v.skipped && severity(v) > 0) {
      const std::string note = text(reg, "note");
      items += "<li>Scan " + fmt(number(v.json, "scan_id"), 0) + " (view " + view_ref(v.number) +
               "): registration " + esc(text(reg, "status")) + (severity(v) == 2 ? ", fused pose kept" : "") +
               (note.empty() ? std::string() : ": " + esc(note)) + ".</li>\n";
    }
  }
  if (items.empty() && any == 0)
    return out + "<p class=\"ok\">No faults: every scan succeeded on its first attempt and no path was blocked.</p>\n";
  return out + (items.empty() ? std::string() : "<ul class=\"faults\">\n" + items + "</ul>\n");
}

}  // namespace vantage::jobs::report
