// What `vantage tour` reads and writes (tour.hpp): view points from GeoJSON, the tour
// as GeoJSON, and SVG figures of the tour (seed Fig. 6) and the roadmap (Figs. 9-10).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "vantage/engine/error.hpp"
#include "vantage/planning/tour.hpp"
#include "vantage/storage/json_limits.hpp"

namespace vantage::planning {

namespace {

// Local metres to SVG user units (y down), fitted to a 1200-unit-wide picture.
struct Canvas {
  Point2 lo = Point2::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  double scale = 1, width = 1200, height = 1200, margin = 20;
  std::string out;

  void fit(const SiteMap& map) {
    for (const MapFeature& f : map.features)
      for (const Point2& p : f.polygon.outer) include(p);
    if (!(hi.x() > lo.x())) hi.x() = lo.x() + 1;
    if (!(hi.y() > lo.y())) hi.y() = lo.y() + 1;
    scale = (width - 2 * margin) / (hi.x() - lo.x());
    height = (hi.y() - lo.y()) * scale + 2 * margin + 30;
    char head[256];
    std::snprintf(head, sizeof head,
                  "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
                  "viewBox=\"0 0 %.0f %.0f\">\n<rect width=\"100%%\" height=\"100%%\" "
                  "fill=\"white\"/>\n",
                  width, height, width, height);
    out = head;
  }
  void include(const Point2& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  std::string xy(const Point2& p) const {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.2f,%.2f", margin + (p.x() - lo.x()) * scale,
                  margin + (hi.y() - p.y()) * scale);
    return buf;
  }
  void polyline(const std::vector<Point2>& pts, const std::string& style) {
    if (pts.size() < 2) return;
    out += "<path fill=\"none\" d=\"";
    for (std::size_t i = 0; i < pts.size(); ++i) out += (i ? " L" : "M") + xy(pts[i]);
    out += "\" " + style + "/>\n";
  }
  void map(const SiteMap& m) {
    auto ring = [&](const Ring2& r) {
      for (std::size_t i = 0; i < r.size(); ++i) out += (i ? " L" : " M") + xy(r[i]);
      out += " Z";
    };
    auto polygon = [&](const MapFeature& f, const std::string& style) {
      out += "<path fill-rule=\"evenodd\" d=\"";
      ring(f.polygon.outer);
      for (const Ring2& h : f.polygon.holes) ring(h);
      out += "\" " + style + "/>\n";
    };
    for (const MapFeature& f : m.features)
      if (f.kind == FeatureKind::site)
        polygon(f, "fill=\"#fafafa\" stroke=\"#424242\" stroke-width=\"1.5\"");
    for (const MapFeature& f : m.features)
      if (f.kind == FeatureKind::keepout) polygon(f, "fill=\"#fbe3e1\" stroke=\"#e57373\"");
    for (const MapFeature& f : m.features)
      if (f.kind == FeatureKind::building || f.kind == FeatureKind::obstacle)
        polygon(f, "fill=\"#c8c8c8\" stroke=\"#8a8a8a\" stroke-width=\"0.5\"");
  }
  void marker(const Point2& p, const std::string& fill, const std::string& label) {
    const std::string at = xy(p);
    const std::string x = at.substr(0, at.find(',')), y = at.substr(at.find(',') + 1);
    out += "<circle cx=\"" + x + "\" cy=\"" + y + "\" r=\"5\" fill=\"" + fill +
           "\" stroke=\"white\"/><text x=\"" + x + "\" y=\"" + y +
           "\" dx=\"6\" dy=\"-6\" font-family=\"sans-serif\" font-size=\"14\" fill=\"#212121\">" +
           label + "</text>\n";
  }
  void legend(const std::string& text) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "<text x=\"%.0f\" y=\"%.0f\" ", margin, height - 10);
    out += std::string(buf) + "font-family=\"sans-serif\" font-size=\"16\">" + text + "</text>\n</svg>\n";
  }
};

}  // namespace

std::vector<Point2> read_view_points(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw bad_input("cannot open the views file", {.file = path});
  std::ostringstream text;
  text << in.rdbuf();
  check_json_depth(text.str(), path);
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for 1e99999
    throw bad_input(std::string("not valid JSON: ") + e.what(), {.file = path});
  }
  // json::value() throws a type_error for a "type" that is not a string.
  auto type_of = [](const nlohmann::json& j) {
    const auto it = j.find("type");
    return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
  };
  if (!doc.is_object() || type_of(doc) != "FeatureCollection" ||
      !doc.contains("features") || !doc["features"].is_array())
    throw bad_input("expected a GeoJSON FeatureCollection of Point features", {.file = path});
  std::vector<Point2> points;
  const auto& features = doc["features"];
  for (std::size_t i = 0; i < features.size(); ++i) {
    const auto& f = features[i];
    const ErrorLocation at{.file = path, .feature = static_cast<std::int64_t>(i)};
    if (!f.is_object() || !f.contains("geometry") || !f["geometry"].is_object())
      throw bad_input("feature without a geometry object", at);
    const auto& g = f["geometry"];
    if (type_of(g) != "Point") continue;
    const auto& c = g.contains("coordinates") ? g["coordinates"] : nlohmann::json();
    if (!c.is_array() || c.size() < 2 || !c[0].is_number() || !c[1].is_number())
      throw bad_input("a Point's coordinates must be an array [x, y] of numbers", at);
    const Point2 p(c[0].get<double>(), c[1].get<double>());
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()))
      throw bad_input("a Point's coordinates must be finite numbers", at);
    points.push_back(p);
  }
  if (points.empty()) throw bad_input("the views file has no Point feature", {.file = path});
  return points;
}

std::string tour_geojson(const TourResult& tour, const Point2& start,
                         const std::vector<Point2>& views, const MapProjection& projection) {
  nlohmann::json features = nlohmann::json::array();
  for (std::size_t k = 0; k < tour.order.size(); ++k) {
    const Point2 p = projection.to_input(views[tour.order[k]]);
    features.push_back({{"type", "Feature"},
                        {"geometry", {{"type", "Point"}, {"coordinates", {p.x(), p.y()}}}},
                        {"properties",
                         {{"order", k},
                          {"view", tour.order[k]},
                          {"leg_length_m", k < tour.legs.size() ? tour.legs[k].length_m : 0.0}}}});
  }
  nlohmann::json line = nlohmann::json::array();
  for (const Point2& q : tour.path.points) {
    const Point2 p = projection.to_input(q);
    line.push_back({p.x(), p.y()});
  }
  if (line.size() < 2) {  // a LineString needs two positions
    const Point2 p = projection.to_input(start);
    line = {{p.x(), p.y()}, {p.x(), p.y()}};
  }
  const bool closed = tour.legs.size() > tour.order.size();
  features.push_back({{"type", "Feature"},
                      {"geometry", {{"type", "LineString"}, {"coordinates", line}}},
                      {"properties",
                       {{"length_m", tour.length_m},
                        {"min_clearance_m", tour.path.min_clearance_m},
                        {"closed", closed}}}});
  const nlohmann::json doc{{"type", "FeatureCollection"}, {"features", features}};
  return doc.dump(1) + "\n";
}

std::string tour_svg(const SiteMap& map, const TourResult& tour, const Point2& start,
                     const std::vector<Point2>& views) {
  Canvas c;
  for (const Point2& v : views) c.include(v);
  c.include(start);
  c.fit(map);
  c.map(map);
  c.polyline(tour.path.points, "stroke=\"#1565c0\" stroke-width=\"2\" stroke-linejoin=\"round\"");
  c.marker(start, "#2e7d32", "start");
  for (std::size_t k = 0; k < tour.order.size(); ++k)
    c.marker(views[tour.order[k]], "#d84315", std::to_string(k + 1));
  char text[160];
  std::snprintf(text, sizeof text, "%zu views in tour order, %.1f m drivable path (green: start)",
                tour.order.size(), tour.length_m);
  c.legend(text);
  return c.out;
}

std::string roadmap_svg(const SiteMap& map, const Roadmap& roadmap) {
  Canvas c;
  c.fit(map);
  c.map(map);
  // Colour by clearance: red at the robot radius, through to blue at 4x it.
  const double r = roadmap.config().robot_radius;
  for (const RoadmapEdge& e : roadmap.edges()) {
    const double t = std::clamp((e.min_clearance - r) / (3 * r), 0.0, 1.0);
    char style[96];
    std::snprintf(style, sizeof style, "stroke=\"rgb(%d,%d,%d)\" stroke-width=\"1.2\"",
                  static_cast<int>(220 * (1 - t)), 60, static_cast<int>(60 + 180 * t));
    c.polyline(e.polyline, style);
  }
  char text[160];
  std::snprintf(text, sizeof text,
                "roadmap: %zu vertices, %zu edges; red: clearance near %.2f m, blue: 4x",
                roadmap.vertices().size(), roadmap.edges().size(), r);
  c.legend(text);
  return c.out;
}

}  // namespace vantage::planning
