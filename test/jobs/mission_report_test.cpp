// report.html of the mission (jobs/mission_report.hpp): the page has one marker and one
// table row per view, one Fig. 14 image per next-best-view step, escapes every name,
// is well formed, tolerates missing fields, and writes nothing on bad input.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/mission_report.hpp"
#include "vantage/storage/site_map_io.hpp"

namespace {

namespace fs = std::filesystem;
using vantage::ErrorKind;
using vantage::FeatureKind;
using vantage::MapFeature;
using vantage::Point2;
using vantage::SiteMap;
using vantage::jobs::MissionReportConfig;
using vantage::jobs::render_mission_report;
using vantage::jobs::write_mission_report;
using vantage::test::TempDir;

MapFeature box(FeatureKind kind, double x0, double y0, double x1, double y1, std::string name = "") {
  MapFeature f;
  f.kind = kind;
  f.polygon.outer = {Point2(x0, y0), Point2(x1, y0), Point2(x1, y1), Point2(x0, y1)};
  f.name = std::move(name);
  return f;
}

SiteMap small_map() {
  SiteMap m;
  m.features = {box(FeatureKind::site, 0, 0, 100, 80), box(FeatureKind::region, 0, 0, 50, 80, "<b>&"),
                box(FeatureKind::region, 50, 0, 100, 80, "east"), box(FeatureKind::building, 30, 30, 60, 50, "hall"),
                box(FeatureKind::obstacle, 70, 10, 72, 30), box(FeatureKind::keepout, 75, 55, 90, 70)};
  return m;
}

// Five views: three in stage 1 (one skipped, one failed registration), two in stage 2
// with Fig. 14 images; one blocked path; a baseline; a null model.
const char* kSummary = R"({
 "site": "examples/<tiny> & \"small\"", "seed": 7, "voxel_size": 0.5, "finished": true,
 "stop_reason": "best gain 12 < min gain 50",
 "stages": {"stage1": {"views_planned": 3, "views_scanned": 2, "views_skipped": 1, "distance_m": 120.5, "time_s": 20.0},
            "stage2": {"views": 2, "distance_m": 40.0, "time_s": 8.5}},
 "views": [
  {"index": 0, "stage": 1, "target": [10, 10], "position_true": [10, 10], "position_estimated": [10.4, 10.2],
   "scan_id": 1, "status": "scanned", "attempts": 1, "distance_m": 0, "points": 1000,
   "region": {"name": "<b>&", "probability": 0.97, "true": "<b>&"},
   "registration": {"status": "registered", "rmse": 0.011, "inlier_fraction": 0.82, "note": ""},
   "pose_error": {"translation_m": 0.012, "rotation_deg": 0.05},
   "pose_error_initial": {"translation_m": 0.31, "rotation_deg": 1.2}, "coverage_after": 0.40, "nbv": null},
  {"index": 1, "stage": 1, "target": [20, 70], "position_true": null, "position_estimated": null,
   "scan_id": null, "status": "skipped", "attempts": 3, "region": null, "registration": null,
   "coverage_after": null, "nbv": null},
  {"index": 2, "stage": 1, "target": [80, 40], "position_true": [80, 40], "position_estimated": [81, 41],
   "scan_id": 2, "status": "scanned", "attempts": 2, "region": {"name": "<b>&", "probability": 0.6, "true": "east"},
   "registration": {"status": "failed", "rmse": null, "inlier_fraction": 0.1, "note": "too few <inliers>"},
   "coverage_after": 0.70},
  {"index": 3, "stage": 2, "position_true": [90, 10], "position_estimated": [90, 10], "scan_id": 3,
   "status": "scanned", "attempts": 1, "coverage_after": 0.85,
   "nbv": {"gain": 1200, "score": 1300.5, "frontier": 5400, "candidates": 8000, "figure": "nbv/step-01.png", "time_s": 1.2}},
  {"index": 4, "stage": 2, "position_true": [20, 60], "position_estimated": [20, 60], "scan_id": 4,
   "status": "scanned", "attempts": 1, "coverage_after": 0.93,
   "nbv": {"gain": 300, "score": 310, "frontier": 900, "candidates": 7000, "figure": "nbv/step 02.png", "time_s": 0.9}}
 ],
 "paths": [{"to_view": 2, "points": [[10, 10], [40, 20], [80, 40]], "status": "arrived", "length_m": 80},
           {"to_view": 3, "points": [[80, 40], [85, 30]], "status": "blocked", "length_m": 11},
           {"to_view": 3, "points": [[80, 40], [95, 25], [90, 10]], "status": "arrived", "length_m": 40}],
 "obstacles_added": [{"at": [85, 30], "radius": 1.5, "what": "vehicle '<van>'"}],
 "coverage": {"surface": 0.93, "stage1": 0.70, "patch_m": 0.25, "tolerance_m": 0.05, "ceiling": 0.96875,
              "of_ceiling": 0.96,
              "curve": {"mission": [{"views": 1, "stage": 1, "coverage": 0.40, "of_ceiling": 0.4129, "distance_m": 10},
                                    {"views": 2, "stage": 1, "coverage": 0.70, "of_ceiling": 0.7226, "distance_m": 90},
                                    {"views": 3, "stage": 2, "coverage": 0.85, "of_ceiling": 0.8774, "distance_m": 130},
                                    {"views": 4, "stage": 2, "coverage": 0.93, "of_ceiling": 0.96, "distance_m": 160.5}],
                        "seed_method": [{"views": 1, "coverage": 0.2, "of_ceiling": 0.2065, "distance_m": 0},
                                        {"views": 2, "coverage": 0.4, "of_ceiling": 0.4129, "distance_m": 50},
                                        {"views": 3, "coverage": 0.6, "of_ceiling": 0.6194, "distance_m": 100},
                                        {"views": 4, "coverage": 0.7, "of_ceiling": 0.7226, "distance_m": 150},
                                        {"views": 5, "coverage": 0.8, "of_ceiling": 0.8258, "distance_m": 200},
                                        {"views": 6, "coverage": 0.88, "of_ceiling": 0.9084, "distance_m": 300}]},
              "views_to": {"mission": {"90": 4, "95": 4, "98": null, "99": null},
                           "seed_method": {"90": 6, "95": null, "98": null, "99": null}}},
 "model": null,
 "distance_m": 160.5,
 "time_s": {"plan": 0.5, "stage1": 20.0, "stage2": 8.5, "model": 3.0, "total": 33.0},
 "faults": {"scan_retries": 1, "views_skipped": 1, "paths_blocked": 1, "registration_failed": 1, "gps_rejected": 0},
 "outputs": {"mesh": "model.ply", "summary": "summary.json"},
 "baseline": {"stage1_only": {"views": 3, "coverage": 0.70, "distance_m": 120.5},
              "seed_method": {"views": 6, "coverage": 0.88, "distance_m": 300, "time_s": 50}}
})";

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t count(const std::string& hay, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t p = hay.find(needle); p != std::string::npos; p = hay.find(needle, p + needle.size())) ++n;
  return n;
}

// A small checker: tags nest and close (void elements self-closed or listed), quotes
// balance, every '&' starts a character reference, and no bare '<' or '>' is in text.
std::string markup_error(const std::string& html) {
  static const std::set<std::string> kVoid = {"meta", "img", "br", "hr", "link", "input"};
  static const std::regex kEntity("^&(#[0-9]+|#x[0-9a-fA-F]+|[a-zA-Z]+);");
  std::vector<std::string> open;
  for (std::size_t i = 0; i < html.size();) {
    const char c = html[i];
    if (c == '&') {
      if (!std::regex_search(html.substr(i, 12), kEntity)) return "bare & at " + std::to_string(i);
      ++i;
      continue;
    }
    if (c == '>') return "bare > at " + std::to_string(i);
    if (c != '<') {
      ++i;
      continue;
    }
    if (html.compare(i, 4, "<!--") == 0) {
      i = html.find("-->", i);
      if (i == std::string::npos) return "unclosed comment";
      i += 3;
      continue;
    }
    std::size_t j = i + 1;
    char quote = 0;
    for (; j < html.size() && (quote || html[j] != '>'); ++j) {
      if (quote && html[j] == '<') return "< inside an attribute at " + std::to_string(j);
      if (html[j] == '"' || html[j] == '\'') quote = quote == html[j] ? 0 : quote ? quote : html[j];
    }
    if (j >= html.size()) return "unclosed tag at " + std::to_string(i);
    const std::string tag = html.substr(i + 1, j - i - 1);
    i = j + 1;
    if (tag.rfind("!DOCTYPE", 0) == 0) continue;
    const bool closing = tag[0] == '/';
    std::size_t k = closing ? 1 : 0;
    std::string name;
    while (k < tag.size() && (std::isalnum(static_cast<unsigned char>(tag[k])) || tag[k] == '-')) name += tag[k++];
    if (name.empty()) return "tag without a name: <" + tag + ">";
    if (closing) {
      if (open.empty() || open.back() != name)
        return "</" + name + "> closes <" + (open.empty() ? std::string("nothing") : open.back()) + ">";
      open.pop_back();
    } else if (tag.back() != '/' && !kVoid.count(name)) {
      open.push_back(name);
      if (name == "style") {  // raw text up to its end tag
        const std::size_t end = html.find("</style>", i);
        if (end == std::string::npos) return "unclosed <style>";
        i = end;
      }
    }
  }
  return open.empty() ? std::string() : "<" + open.back() + "> never closed";
}

struct MissionReport : ::testing::Test {
  TempDir dir;
  std::string outdir = dir.file("out");
  void SetUp() override {
    fs::create_directories(fs::path(outdir) / "nbv");
    vantage::test::write_text(outdir + "/nbv/step-01.png", "\x89PNG");
    vantage::test::write_text(outdir + "/nbv/step 02.png", "\x89PNG");
  }
  std::string report() {
    const auto r = write_mission_report(outdir, kSummary, small_map());
    EXPECT_TRUE(r.written);
    EXPECT_EQ(r.path, outdir + "/report.html");
    EXPECT_EQ(r.views, 5);
    EXPECT_EQ(r.nbv_figures, 2);
    EXPECT_TRUE(r.warnings.empty());
    const std::string html = read(r.path);
    EXPECT_EQ(r.bytes, html.size());
    return html;
  }
};

TEST_F(MissionReport, HasOneMarkerAndOneTableRowPerViewAndAnImagePerNbvStep) {
  const std::string html = report();
  EXPECT_EQ(count(html, "<svg class=\"map\""), 1u);
  EXPECT_EQ(count(html, "<g class=\"view "), 5u);
  EXPECT_EQ(count(html, "<g class=\"view s1"), 3u);
  EXPECT_EQ(count(html, "<g class=\"view s2"), 2u);
  EXPECT_EQ(count(html, "<g class=\"view s1 skipped\""), 1u);
  EXPECT_EQ(count(html, "<img "), 2u);
  EXPECT_NE(html.find("<img src=\"nbv/step-01.png\""), std::string::npos);
  EXPECT_NE(html.find("<img src=\"nbv/step%2002.png\""), std::string::npos);  // percent-encoded space
  EXPECT_NE(html.find("gain 1,200 &#183; added 15.00 points &#183; score 1,300.5<br />frontier 5,400"), std::string::npos);
  const std::size_t table = html.find("<table class=\"reg\">");
  ASSERT_NE(table, std::string::npos);
  const std::string body = html.substr(table, html.find("</table>", table) - table);
  EXPECT_EQ(count(body, "<tr"), 6u);  // the header and one per view
  EXPECT_EQ(count(body, "<tr class=\"fail\">"), 2u);  // the skipped view and the failed registration
  EXPECT_EQ(count(body, "flagcell\""), 1u);   // the region mismatch of view 3
  // Blocked path dashed red, the obstacle drawn, coverage points one per covered view.
  EXPECT_EQ(count(html, "stroke=\"#d93025\" stroke-width=\"2.2\" stroke-dasharray=\"6 4\""), 1u);
  EXPECT_EQ(count(html, "<g class=\"obstacle\">"), 1u);
  EXPECT_EQ(count(html, "<circle class=\"pt\""), 10u);  // this mission's 4 views and the seed's 6
  EXPECT_NE(html.find("seed's method (true poses) 90.8&#8239;% &#183; 6 views"), std::string::npos);
  EXPECT_NE(html.find("Vantage 96.0&#8239;% &#183; 4 views (2 + 2)"), std::string::npos);
  EXPECT_NE(html.find("ceiling: 96.9&#8239;% of the facade"), std::string::npos);
  EXPECT_NE(html.find("share of the coverage ceiling"), std::string::npos);
  EXPECT_NE(html.find("stage 2</text>"), std::string::npos);  // stage boundary label
  EXPECT_NE(html.find("<a href=\"model.ply\">model.ply</a>"), std::string::npos);
}

TEST_F(MissionReport, ASummaryWithoutCurvesPlotsItsViewsCoverage) {
  // An older summary.json: no ceiling, no curves; the chart draws this mission's views.
  nlohmann::json s = nlohmann::json::parse(kSummary);
  s["coverage"].erase("curve");
  s["coverage"].erase("ceiling");
  const auto r = write_mission_report(outdir, s.dump(), small_map());
  ASSERT_TRUE(r.written);
  const std::string html = read(r.path);
  EXPECT_EQ(count(html, "<circle class=\"pt\""), 4u);
  EXPECT_NE(html.find(">surface coverage</text>"), std::string::npos);
  EXPECT_EQ(html.find("ceiling: "), std::string::npos);
}

TEST_F(MissionReport, EscapesEveryNameFromTheSummaryAndTheMap) {
  const std::string html = report();
  EXPECT_EQ(html.find("<b>&"), std::string::npos);
  EXPECT_EQ(html.find("<tiny>"), std::string::npos);
  EXPECT_EQ(html.find("<van>"), std::string::npos);
  EXPECT_EQ(html.find("<inliers>"), std::string::npos);
  EXPECT_NE(html.find("&lt;b&gt;&amp;</text>"), std::string::npos);  // the map's region label
  EXPECT_NE(html.find("&lt;b&gt;&amp; (0.97)"), std::string::npos);  // the table's region cell
  EXPECT_NE(html.find("examples/&lt;tiny&gt; &amp; &quot;small&quot;"), std::string::npos);
  EXPECT_NE(html.find("vehicle &#39;&lt;van&gt;&#39;"), std::string::npos);
}

TEST_F(MissionReport, PageIsWellFormedAndDeterministic) {
  const std::string html = report();
  EXPECT_EQ(markup_error(html), "");
  EXPECT_EQ(render_mission_report(kSummary, small_map(), outdir), html);
  // The checker itself catches what it is for.
  EXPECT_NE(markup_error("<div><span></div>"), "");
  EXPECT_NE(markup_error("<p>a & b</p>"), "");
  EXPECT_NE(markup_error("<p>a</p><b>"), "");
}

TEST_F(MissionReport, MapIsNorthUpWithAScaleBar) {
  const std::string html = report();
  const std::regex marker("<g class=\"view s\\d[^\"]*\"><title>view (\\d+) [^<]*</title><circle cx=\"([0-9.]+)\" cy=\"([0-9.]+)\"");
  std::map<int, Point2> at;
  for (std::sregex_iterator it(html.begin(), html.end(), marker), end; it != end; ++it)
    at[std::stoi((*it)[1])] = Point2(std::stod((*it)[2]), std::stod((*it)[3]));
  ASSERT_EQ(at.size(), 5u);
  // View 1 at (10, 10), view 4 at (90, 10), view 5 at (20, 60): east is right, north is up.
  EXPECT_GT(at[4].x(), at[1].x());
  EXPECT_NEAR(at[4].y(), at[1].y(), 1e-9);
  EXPECT_LT(at[5].y(), at[1].y());
  // Same scale on both axes: 80 m east and 50 m north in pixels.
  EXPECT_NEAR((at[4].x() - at[1].x()) / 80, (at[1].y() - at[5].y()) / 50, 0.01);
  EXPECT_NE(html.find("&#8239;m</text>"), std::string::npos);
  EXPECT_NE(html.find(">N</text>"), std::string::npos);
}

TEST_F(MissionReport, MissingFieldsShowADash) {
  for (const char* summary : {"{}", R"({"views": null, "paths": 3, "time_s": "x"})",
                              R"({"views": [{"stage": 2, "position_true": [5, 5], "nbv": {"gain": null}}]})"}) {
    SCOPED_TRACE(summary);
    vantage::jobs::MissionReportResult r;
    const std::string html = render_mission_report(summary, small_map(), outdir, {}, &r);
    EXPECT_EQ(markup_error(html), "");
    EXPECT_NE(html.find("&#8212;"), std::string::npos);
    EXPECT_EQ(static_cast<std::size_t>(r.views), count(html, "<g class=\"view "));
  }
}

TEST_F(MissionReport, StopsAtMappedBuildingsAreListedWithTheirReLocalization) {
  const std::string summary = R"({"faults": {"blocked_by_map": 2, "relocalized": 1},
    "relocalizations": [
      {"view": 4, "stage": 1, "what": "building 'way/12'", "inliers": 812, "accepted": true,
       "error_before_m": 0.61, "error_after_m": 0.04, "note": ""},
      {"view": 5, "stage": 2, "what": "building 'way/13'", "inliers": 9, "accepted": false,
       "note": "only 9 returns near the map's edges"}]})";
  const std::string html = render_mission_report(summary, small_map(), outdir);
  EXPECT_EQ(markup_error(html), "");
  EXPECT_NE(html.find("stops at mapped buildings"), std::string::npos);
  EXPECT_NE(html.find("re-localized against the map's walls (812 returns, pose error 0.61&#8239;m before, "
                      "0.04&#8239;m after)"),
            std::string::npos);
  EXPECT_NE(html.find("no re-localization (only 9 returns near the map&#39;s edges)"), std::string::npos) << html;
}

TEST_F(MissionReport, MissingFigureBecomesAPlaceholderAndAWarning) {
  fs::remove(fs::path(outdir) / "nbv/step-01.png");
  vantage::jobs::MissionReportResult r;
  const std::string html = render_mission_report(kSummary, small_map(), outdir, {}, &r);
  EXPECT_EQ(count(html, "<img "), 1u);
  EXPECT_NE(html.find("figure not found: nbv/step-01.png"), std::string::npos);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("step-01.png"), std::string::npos);
}

TEST_F(MissionReport, ReportOutsideOutdirLinksBackIntoIt) {
  const std::string elsewhere = dir.file("pages/report.html");
  fs::create_directories(dir.file("pages"));
  const auto r = write_mission_report(outdir, kSummary, small_map(), elsewhere);
  EXPECT_EQ(r.path, elsewhere);
  const std::string html = read(elsewhere);
  EXPECT_NE(html.find("<img src=\"../out/nbv/step-01.png\""), std::string::npos);
  EXPECT_FALSE(fs::exists(fs::path(outdir) / "report.html"));
}

TEST_F(MissionReport, BadInputWritesNothing) {
  const std::string missing = dir.file("no-such-dir");
  try {
    write_mission_report(missing, kSummary, small_map());
    FAIL() << "expected BadInput";
  } catch (const vantage::Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(missing));
  // Output file in a missing folder, invalid JSON, a non-object, a bad config.
  EXPECT_THROW(write_mission_report(outdir, kSummary, small_map(), dir.file("gone/report.html")), vantage::Error);
  for (const char* bad : {"{\"views\": [", "[1, 2]"}) {
    try {
      write_mission_report(outdir, bad, small_map());
      FAIL() << "expected BadInput for " << bad;
    } catch (const vantage::Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput);
      EXPECT_NE(std::string(e.what()).find("summary"), std::string::npos) << e.what();
    }
  }
  try {
    write_mission_report(outdir, kSummary, small_map(), {}, MissionReportConfig{.map_width_px = 10});
    FAIL() << "expected BadInput";
  } catch (const vantage::Error& e) {
    EXPECT_NE(std::string(e.what()).find("map_width_px"), std::string::npos) << e.what();
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(outdir), fs::directory_iterator()), 1);  // only nbv/
  EXPECT_FALSE(fs::exists(dir.file("gone")));
}

TEST_F(MissionReport, QuadSiteMarkersLieInsideThePicture) {
  const SiteMap map = vantage::read_site_map(std::string(VANTAGE_SOURCE_DIR) + "/examples/quad/site.geojson");
  const std::string summary = R"({"site": "examples/quad", "views": [
    {"stage": 1, "position_true": [0.5, 0.5]}, {"stage": 1, "position_true": [259.5, 209.5]},
    {"stage": 2, "position_true": [130, 105]}]})";
  TempDir d;
  const std::string html = render_mission_report(summary, map, d.path().string());
  EXPECT_EQ(markup_error(html), "");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(html, m, std::regex("<svg class=\"map\"[^>]*viewBox=\"0 0 (\\d+) (\\d+)\"")));
  const double w = std::stod(m[1]), h = std::stod(m[2]);
  const std::regex circle("<g class=\"view [^>]*><title>[^<]*</title><circle cx=\"([0-9.]+)\" cy=\"([0-9.]+)\"");
  int n = 0;
  for (std::sregex_iterator it(html.begin(), html.end(), circle), end; it != end; ++it, ++n) {
    EXPECT_GT(std::stod((*it)[1]), 0);
    EXPECT_LT(std::stod((*it)[1]), w);
    EXPECT_GT(std::stod((*it)[2]), 0);
    EXPECT_LT(std::stod((*it)[2]), h);
  }
  EXPECT_EQ(n, 3);
  EXPECT_EQ(count(html, "<text class=\"rl\""), map.of_kind(FeatureKind::region).size());
}

}  // namespace
