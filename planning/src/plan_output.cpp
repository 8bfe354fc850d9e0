#include "vantage/planning/plan_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <nlohmann/json.hpp>

namespace vantage::planning {

std::string views_geojson(const InitialViewResult& result, const MapProjection& projection) {
  nlohmann::json features = nlohmann::json::array();
  for (std::size_t i = 0; i < result.views.size(); ++i) {
    const PlannedView& v = result.views[i];
    const Point2 p = projection.to_input(v.position);
    features.push_back({{"type", "Feature"},
                        {"geometry", {{"type", "Point"}, {"coordinates", {p.x(), p.y()}}}},
                        {"properties",
                         {{"index", i},
                          {"new_length_m", v.new_length},
                          {"visible_length_m", v.visible_length},
                          {"overlap_length_m", v.overlap_length},
                          {"targeted", v.targeted}}}});
  }
  const nlohmann::json doc{{"type", "FeatureCollection"}, {"features", features}};
  return doc.dump(1) + "\n";
}

namespace {

// Local metres to SVG user units (y down), fitted to a 1200-unit-wide picture.
struct Canvas {
  Point2 lo, hi;
  double scale = 1, width = 1200, height = 1200, margin = 20;
  std::string out;

  std::string xy(const Point2& p) const {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.2f,%.2f", margin + (p.x() - lo.x()) * scale,
                  margin + (hi.y() - p.y()) * scale);
    return buf;
  }
  void ring(const Ring2& r) {
    for (std::size_t i = 0; i < r.size(); ++i) out += (i ? " L" : " M") + xy(r[i]);
    out += " Z";
  }
  void line(const Point2& a, const Point2& b, const std::string& style) {
    out += "<path d=\"M" + xy(a) + " L" + xy(b) + "\" " + style + "/>\n";
  }
};

// A distinct colour per view, none of them red (red marks uncovered boundary).
std::string view_colour(std::size_t i) {
  static const char* const palette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd",
                                        "#8c564b", "#e377c2", "#bcbd22", "#17becf",
                                        "#393b79", "#637939", "#d6a000", "#7b4173"};
  return palette[i % (sizeof palette / sizeof palette[0])];
}

void pieces(Canvas& c, const InitialViewResult& r, const std::vector<EdgePiece>& list,
            const std::string& style) {
  for (const EdgePiece& p : list) {
    const BoundaryEdge& e = r.boundary[p.edge];
    c.line(e.a + p.lo * e.dir, e.a + p.hi * e.dir, style);
  }
}

}  // namespace

std::string plan_svg(const SiteMap& map, const InitialViewResult& result) {
  Canvas c;
  c.lo = Point2::Constant(std::numeric_limits<double>::infinity());
  c.hi = -c.lo;
  for (const MapFeature& f : map.features)
    for (const Point2& p : f.polygon.outer) {
      c.lo = c.lo.cwiseMin(p);
      c.hi = c.hi.cwiseMax(p);
    }
  for (const PlannedView& v : result.views) {
    c.lo = c.lo.cwiseMin(v.position);
    c.hi = c.hi.cwiseMax(v.position);
  }
  if (!(c.hi.x() > c.lo.x())) c.hi.x() = c.lo.x() + 1;
  if (!(c.hi.y() > c.lo.y())) c.hi.y() = c.lo.y() + 1;
  c.scale = (c.width - 2 * c.margin) / (c.hi.x() - c.lo.x());
  c.height = (c.hi.y() - c.lo.y()) * c.scale + 2 * c.margin + 30;
  char head[512];
  std::snprintf(head, sizeof head,
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
                "viewBox=\"0 0 %.0f %.0f\">\n<defs><pattern id=\"hatch\" width=\"8\" height=\"8\" "
                "patternUnits=\"userSpaceOnUse\" patternTransform=\"rotate(45)\"><rect width=\"8\" "
                "height=\"8\" fill=\"#fbe3e1\"/><line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"8\" "
                "stroke=\"#e57373\" stroke-width=\"2\"/></pattern></defs>\n"
                "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n",
                c.width, c.height, c.width, c.height);
  c.out = head;
  auto polygon = [&](const MapFeature& f, const std::string& style) {
    c.out += "<path fill-rule=\"evenodd\" d=\"";
    c.ring(f.polygon.outer);
    for (const Ring2& h : f.polygon.holes) c.ring(h);
    c.out += "\" " + style + "/>\n";
  };
  for (const MapFeature& f : map.features)
    if (f.kind == FeatureKind::site)
      polygon(f, f.generated ? "fill=\"none\" stroke=\"#bbbbbb\" stroke-dasharray=\"6,4\""
                             : "fill=\"#fafafa\" stroke=\"#424242\" stroke-width=\"1.5\"");
  for (const MapFeature& f : map.features)
    if (f.kind == FeatureKind::keepout) polygon(f, "fill=\"url(#hatch)\" stroke=\"#e57373\"");
  for (const MapFeature& f : map.features)
    if (f.kind == FeatureKind::building || f.kind == FeatureKind::obstacle)
      polygon(f, "fill=\"#c8c8c8\" stroke=\"#8a8a8a\" stroke-width=\"0.5\"");
  pieces(c, result, result.uncovered, "stroke=\"red\" stroke-width=\"3\" stroke-linecap=\"round\"");
  pieces(c, result, result.unreachable,
         "stroke=\"black\" stroke-width=\"3\" stroke-dasharray=\"1,3\"");
  for (std::size_t i = 0; i < result.views.size(); ++i)
    pieces(c, result, result.views[i].covered,
           "stroke=\"" + view_colour(i) + "\" stroke-width=\"2.5\"");
  const double r = std::clamp(0.004 * c.width, 3.0, 8.0);
  for (std::size_t i = 0; i < result.views.size(); ++i) {
    const std::string at = c.xy(result.views[i].position);
    const std::string x = at.substr(0, at.find(',')), y = at.substr(at.find(',') + 1);
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "<circle cx=\"%s\" cy=\"%s\" r=\"%.1f\" fill=\"%s\" stroke=\"white\"/>"
                  "<text x=\"%s\" y=\"%s\" dx=\"%.1f\" dy=\"-%.1f\" font-family=\"sans-serif\" "
                  "font-size=\"%.0f\" fill=\"#212121\">%zu</text>\n",
                  x.c_str(), y.c_str(), r, view_colour(i).c_str(), x.c_str(), y.c_str(), r, r,
                  3 * r, i);
    c.out += buf;
  }
  char legend[256];
  std::snprintf(
      legend, sizeof legend,
      "<text x=\"%.0f\" y=\"%.0f\" font-family=\"sans-serif\" font-size=\"16\">%zu views, "
      "coverage %.2f%% (reachable %.2f%%); red: uncovered, dotted: unreachable</text>\n",
      c.margin, c.height - 10, result.views.size(), 100 * result.coverage,
      100 * result.reachable_coverage);
  c.out += legend;
  c.out += "</svg>\n";
  return c.out;
}

}  // namespace vantage::planning
