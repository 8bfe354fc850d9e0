// batch.json and report.html of `vantage batch` (batch_parts.hpp). Anchor: Leica Cyclone
// REGISTER 360's registration report, per link its overlap and error, worst first.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "../mission_report_parts.hpp"
#include "batch_parts.hpp"

namespace vantage::jobs::batch {

namespace {

using report::esc;
using report::fixed;
using nlohmann::json;

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(); }

json link_json(const BatchJobResult& r, const BatchLink& l) {
  const auto& p = r.batch.pairs[l.pair];
  json j{{"target", r.ids[p.target]},
         {"source", r.ids[p.source]},
         {"flag", l.flag},
         {"icp_status", to_string(p.icp.status)},
         {"overlap", p.icp.inlier_fraction},
         {"rmse_m", p.icp.rmse},
         {"inliers", p.icp.inliers},
         {"iterations", p.icp.iterations},
         {"message", p.icp.message}};
  if (p.submap_scans > 0) j["submap_scans"] = p.submap_scans;
  if (p.icp.converged) {
    const auto T = pose_to_row_major(p.icp.T_target_source);
    j["T_target_source"] = std::vector<double>(T.begin(), T.end());
    std::vector<double> info;  // row-major 6x6, the tangent order of registration/icp.hpp
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) info.push_back(p.icp.information(r, c));
    j["information"] = info;
  }
  if (l.flag != "failed" && l.flag != "gated") {
    j["edge_error"] = l.edge_error;
    j["sigma_m"] = number_or_null(l.sigma_m);
  }
  return j;
}

// Local metres to SVG pixels, north up, fitted to what is drawn.
struct Frame {
  Point2 lo = Point2::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  double s = 1, pad = 16, width = 960, height = 0;
  void include(const Point2& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void fit() {
    if (!std::isfinite(lo.x())) lo = hi = Point2::Zero();
    const Point2 span = (hi - lo).cwiseMax(Point2::Constant(1e-6));
    s = (width - 2 * pad) / span.x();
    if (span.y() * s > 1.1 * width) s = (1.1 * width - 2 * pad) / span.y();
    height = span.y() * s + 2 * pad;
  }
  std::string x(const Point2& p) const { return fixed(pad + (p.x() - lo.x()) * s, 1); }
  std::string y(const Point2& p) const { return fixed(pad + (hi.y() - p.y()) * s, 1); }
};

const char* colour(const std::string& flag) {
  if (flag == "outlier") return "#d93025";
  if (flag == "weak") return "#f9ab00";
  if (flag == "good") return "#1e8e3e";
  return "#9aa0a6";  // gated, failed: no edge
}

std::string graph_svg(const BatchJobResult& r, const SiteMap* map, const std::vector<Point2>& positions) {
  Frame f;
  for (const auto& p : positions) f.include(p);
  if (map)
    for (const auto& feat : map->features)
      if (feat.kind == FeatureKind::building || feat.kind == FeatureKind::obstacle)
        for (const auto& q : feat.polygon.outer) f.include(q);
  f.fit();
  std::string out = "<svg viewBox=\"0 0 " + fixed(f.width, 0) + " " + fixed(f.height, 0) +
                    "\" role=\"img\" aria-label=\"the registration graph\">\n";
  if (map)
    for (const auto& feat : map->features) {
      if (feat.kind != FeatureKind::building && feat.kind != FeatureKind::obstacle) continue;
      std::string d;
      for (std::size_t i = 0; i < feat.polygon.outer.size(); ++i)
        d += (i ? " L" : "M") + f.x(feat.polygon.outer[i]) + "," + f.y(feat.polygon.outer[i]);
      out += "<path d=\"" + d + " Z\" fill=\"#e8eaed\" stroke=\"#bdc1c6\" stroke-width=\"0.8\"/>\n";
    }
  // Edges under their nodes; links without an edge dashed.
  for (auto it = r.links.rbegin(); it != r.links.rend(); ++it) {
    const auto& p = r.batch.pairs[it->pair];
    const bool edge = it->flag != "failed" && it->flag != "gated";
    out += "<line x1=\"" + f.x(positions[p.target]) + "\" y1=\"" + f.y(positions[p.target]) + "\" x2=\"" +
           f.x(positions[p.source]) + "\" y2=\"" + f.y(positions[p.source]) + "\" stroke=\"" + colour(it->flag) +
           "\" stroke-width=\"" + (edge ? "1.6" : "0.8") + "\"" + (edge ? "" : " stroke-dasharray=\"3 3\"") +
           "><title>" + std::to_string(r.ids[p.target]) + " - " + std::to_string(r.ids[p.source]) + ": " + it->flag +
           "</title></line>\n";
  }
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const bool ok = r.batch.quality[i].status == RegistrationStatus::registered;
    out += "<circle cx=\"" + f.x(positions[i]) + "\" cy=\"" + f.y(positions[i]) + "\" r=\"3.2\" fill=\"" +
           (ok ? "#1a73e8" : "#d93025") + "\"><title>scan " + std::to_string(r.ids[i]) + ": " +
           esc(r.batch.quality[i].note) + "</title></circle>\n";
  }
  return out + "</svg>\n";
}

std::string td(const std::string& s, bool num = false) {
  return std::string(num ? "<td class=\"num\">" : "<td>") + s + "</td>";
}

std::string card(const std::string& v, const std::string& k) {
  return "<div class=\"card\"><div class=\"v\">" + v + "</div><div class=\"k\">" + k + "</div></div>\n";
}

}  // namespace

std::string batch_json(const BatchRequest& req, const BatchJobResult& r, const std::vector<std::string>& names,
                       const std::vector<Pose>& initial, const json& config) {
  std::size_t registered = 0;
  for (const auto& q : r.batch.quality) registered += q.status == RegistrationStatus::registered;
  std::map<std::string, int> flags;
  json links = json::array();
  for (const auto& l : r.links) {
    ++flags[l.flag];
    links.push_back(link_json(r, l));
  }
  json scans = json::array();
  for (std::size_t i = 0; i < r.scans.size(); ++i) {
    const auto& s = r.scans[i];
    const auto m = pose_to_row_major(r.batch.T_world_scan[i]);
    json j{{"id", s.id},
           {"name", i < names.size() ? names[i] : ""},
           {"status", to_string(r.batch.quality[i].status)},
           {"note", r.batch.quality[i].note},
           {"group", i < r.batch.group.size() ? r.batch.group[i] : -1},
           {"pose_change_m", s.change_m},
           {"pose_change_deg", s.change_deg},
           {"T_world_scan", std::vector<double>(m.begin(), m.end())}};
    if (i < initial.size()) {
      const auto m0 = pose_to_row_major(initial[i]);
      j["T_world_scan_initial"] = std::vector<double>(m0.begin(), m0.end());
    }
    if (s.has_truth) {
      j["error_m"] = s.error_m;
      j["error_deg"] = s.error_deg;
    }
    scans.push_back(j);
  }
  const auto& c = req.config;
  return json{{"store", req.store_path},
              {"scans", r.ids.size()},
              {"registered", registered},
              {"failed", r.ids.size() - registered},
              {"points", r.points},
              {"ranks", r.ranks},
              {"reused_links", r.reused_links},
              {"config", config},
              {"pairs", r.batch.pairs.size()},
              {"edges", r.batch.edges},
              {"flags", flags},
              {"scale", {{"extent", r.scale.extent}, {"spacing", r.scale.spacing}, {"factor", r.scale.factor}}},
              {"settings",
               {{"max_pair_distance_m", c.max_pair_distance * (req.pair_distance_set ? 1 : r.scale.factor)},
                {"neighbors", c.max_neighbors},
                {"prior_gate", c.prior_gate},
                {"submap_neighbors", c.submap_neighbors},
                {"min_overlap", c.icp.min_inlier_fraction},
                {"mesh_voxel_m", req.mesh_voxel * r.scale.factor},
                {"grid_voxel_m", req.grid_voxel * r.scale.factor}}},
              {"graph",
               {{"ok", r.batch.graph.ok},
                {"iterations", r.batch.graph.iterations},
                {"initial_cost", r.batch.graph.initial_cost},
                {"final_cost", r.batch.graph.final_cost},
                {"message", r.batch.message}}},
              {"links", links},
              {"scan_results", scans},
              {"model", {{"vertices", r.mesh_vertices}, {"triangles", r.mesh_triangles}}},
              {"cloud_points", r.cloud_points},
              {"voxels", {{"occupied", r.grid_occupied}, {"empty", r.grid_empty}}},
              {"outputs", r.outputs},
              {"time_s", r.phase_s}}
      .dump(1);
}

std::string batch_html(const BatchRequest& req, const BatchJobResult& r, const SiteMap* map,
                       const std::vector<Point2>& positions) {
  std::size_t registered = 0;
  for (const auto& q : r.batch.quality) registered += q.status == RegistrationStatus::registered;
  std::map<std::string, int> flags;
  for (const auto& l : r.links) ++flags[l.flag];
  std::string out = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Registration report: " +
                    esc(req.store_path) + "</title>\n<style>" + report::stylesheet() +
                    "</style>\n</head>\n<body>\n<main>\n<header class=\"top\">\n<h1>Registration report</h1>\n"
                    "<p class=\"sub\">" + esc(req.store_path) + ": " + std::to_string(r.ids.size()) + " scans, " +
                    report::grouped(static_cast<double>(r.points)) + " points</p>\n<div class=\"cards\">\n";
  out += card(std::to_string(registered) + " of " + std::to_string(r.ids.size()), "scans registered");
  out += card(std::to_string(r.batch.edges) + " of " + std::to_string(r.batch.pairs.size()), "links as graph edges");
  out += card(std::to_string(flags["outlier"]) + " / " + std::to_string(flags["weak"]) + " / " +
                  std::to_string(flags["gated"]),
              "outliers / weak / gated");
  out += card(report::grouped(static_cast<double>(r.mesh_triangles)), "mesh triangles (model.ply)");
  out += "</div>\n";
  if (r.scale.factor < 1)
    out += "<p class=\"sub\" style=\"margin-top:12px\">Scans " + fixed(r.scale.extent, 3) + " m across, points " +
           report::mm(r.scale.spacing, 2) + " apart: every distance scaled by " + fixed(r.scale.factor, 4) + ".</p>\n";
  out += "</header>\n<section id=\"graph\">\n<h2>The graph</h2>\n<figure class=\"mapfig\">" +
         graph_svg(r, map, positions) +
         "<figcaption>Scanners at their registered positions (blue; red: not registered), links green (good), "
         "amber (weak), red (outlier), grey dashed (gated or failed: no edge)" +
         std::string(map ? ", over the site map." : ".") + "</figcaption></figure>\n</section>\n";
  out += "<section id=\"links\">\n<h2>Links, worst first</h2>\n<div class=\"scroll\"><table class=\"reg\">\n<tr><th>link</th>"
         "<th>flag</th><th>overlap</th><th>RMSE</th><th>inliers</th><th>edge error</th><th>sigma</th><th>note</th></tr>\n";
  for (const auto& l : r.links) {
    const auto& p = r.batch.pairs[l.pair];
    const bool edge = l.flag != "failed" && l.flag != "gated";
    const char* cls = l.flag == "outlier" ? " class=\"fail\"" : l.flag == "weak" || l.flag == "gated" ? " class=\"flag\"" : "";
    out += std::string("<tr") + cls + ">" +
           td("scan " + std::to_string(r.ids[p.target]) + " &#8596; " + std::to_string(r.ids[p.source]) +
              (p.submap_scans ? " (submap of " + std::to_string(p.submap_scans) + ")" : "")) +
           td(l.flag) + td(report::pct(p.icp.inlier_fraction), true) + td(report::mm(p.icp.rmse), true) +
           td(report::grouped(static_cast<double>(p.icp.inliers)), true) +
           td(edge ? fixed(l.edge_error, 2) + " &#963;" : report::kDash, true) +
           td(edge && std::isfinite(l.sigma_m) ? report::length(l.sigma_m) : report::kDash, true) +
           td("<span class=\"note\">" + esc(p.icp.message) + "</span>") + "</tr>\n";
  }
  out += "</table></div>\n</section>\n<section id=\"scans\">\n<h2>Scans</h2>\n<div class=\"scroll\"><table class=\"reg\">\n"
         "<tr><th>scan</th><th>status</th><th>pose change</th><th>turn</th>";
  const bool truth = std::any_of(r.scans.begin(), r.scans.end(), [](const BatchScanResult& s) { return s.has_truth; });
  if (truth) out += "<th>error</th><th>error turn</th>";
  out += "<th>note</th></tr>\n";
  for (std::size_t i = 0; i < r.scans.size(); ++i) {
    const auto& s = r.scans[i];
    const auto& q = r.batch.quality[i];
    out += std::string(q.status == RegistrationStatus::registered ? "<tr>" : "<tr class=\"fail\">") +
           td(std::to_string(s.id) + " <span class=\"note\">" + esc(s.name) + "</span>") + td(to_string(q.status)) +
           td(report::length(s.change_m), true) + td(fixed(s.change_deg, 2) + "&#176;", true);
    if (truth)
      out += s.has_truth ? td(report::length(s.error_m), true) + td(fixed(s.error_deg, 3) + "&#176;", true)
                         : td(report::kDash) + td(report::kDash);
    out += td("<span class=\"note\">" + esc(q.note) + "</span>") + "</tr>\n";
  }
  out += "</table></div>\n</section>\n<footer>vantage batch: model.ply, cloud.ply, voxels.vdb, batch.json</footer>\n"
         "</main>\n</body>\n</html>\n";
  return out;
}

}  // namespace vantage::jobs::batch
