// The report's site map (mission_report.hpp, section 2): the SiteMap's features, the
// Voronoi paths actually driven, the views in the order taken and the fused position
// estimates, as one inline SVG, north up, with a scale bar and a legend.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "mission_report_parts.hpp"

namespace vantage::jobs::report {

namespace {

constexpr const char* kStage1 = "#1a73e8", *kStage2 = "#e8710a", *kBlocked = "#d93025";
constexpr const char* kRegionColours[] = {"#8e24aa", "#00897b", "#6d8b00", "#3949ab", "#c2185b", "#5d4037"};

// Local metres (x east, y north) to SVG pixels (y down), north up.
struct Frame {
  Point2 lo = Point2::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  double s = 1, left = 16, top = 16, width = 960, map_h = 0;
  void include(const Point2& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void fit(double width_px) {
    width = width_px;
    if (!std::isfinite(lo.x())) lo = hi = Point2::Zero();
    Point2 span = (hi - lo).cwiseMax(Point2::Constant(1.0));
    lo -= 0.02 * span;
    hi = lo + 1.04 * span;
    span = hi - lo;
    s = (width - 2 * left) / span.x();
    // Keep a tall site from making a page-long picture.
    if (span.y() * s > 1.25 * width) s = (1.25 * width - 2 * top) / span.y();
    map_h = span.y() * s;
  }
  Point2 px(const Point2& p) const { return {left + (p.x() - lo.x()) * s, top + (hi.y() - p.y()) * s}; }
  std::string xy(const Point2& p) const {
    const Point2 q = px(p);
    return fixed(q.x(), 1) + "," + fixed(q.y(), 1);
  }
};

std::string attr_xy(const char* xname, const char* yname, const Point2& q) {
  std::string out = " ";
  out.append(xname).append("=\"").append(fixed(q.x(), 1)).append("\" ");
  out.append(yname).append("=\"").append(fixed(q.y(), 1)).append("\"");
  return out;
}

std::string ring_path(const Frame& f, const Ring2& r) {
  std::string d;
  for (std::size_t i = 0; i < r.size(); ++i) d.append(i ? " L" : " M").append(f.xy(r[i]));
  if (!r.empty()) d += " Z";
  return d;
}

std::string polygon(const Frame& f, const MapFeature& feat, const std::string& style) {
  std::string d = ring_path(f, feat.polygon.outer);
  for (const Ring2& h : feat.polygon.holes) d += ring_path(f, h);
  std::string title = feat.name.empty() ? feat.id : feat.name;
  std::string out = "<path fill-rule=\"evenodd\" d=\"" + d + "\" " + style + ">";
  if (!title.empty()) out.append("<title>").append(esc(title)).append("</title>");
  return out + "</path>\n";
}

// Area-weighted centroid of a ring (falls back to the vertex mean for a degenerate one).
Point2 centroid(const Ring2& r) {
  double a = 0;
  Point2 c = Point2::Zero(), mean = Point2::Zero();
  for (std::size_t i = 0; i < r.size(); ++i) {
    const Point2& p = r[i];
    const Point2& q = r[(i + 1) % r.size()];
    const double w = p.x() * q.y() - q.x() * p.y();
    a += w;
    c += w * (p + q);
    mean += p;
  }
  if (std::abs(a) < 1e-9) return r.empty() ? mean : mean / static_cast<double>(r.size());
  return c / (3 * a);
}

// 1, 2 or 5 times a power of ten, at most `metres`.
double nice_length(double metres) {
  const double p = std::pow(10.0, std::floor(std::log10(std::max(metres, 1e-3))));
  for (const double m : {5.0, 2.0, 1.0})
    if (m * p <= metres) return m * p;
  return p;
}

std::string polyline(const Frame& f, const std::vector<Point2>& pts, const std::string& style,
                     const std::string& title) {
  std::string d;
  for (std::size_t i = 0; i < pts.size(); ++i) d.append(i ? " L" : "M").append(f.xy(pts[i]));
  return "<path fill=\"none\" d=\"" + d + "\" " + style + "><title>" + title + "</title></path>\n";
}

void legend(std::string& out, double x0, double y0, double width) {
  struct Item { const char* svg; const char* label; };
  const Item items[] = {
      {"<circle cx=\"8\" cy=\"0\" r=\"6\" fill=\"#1a73e8\" stroke=\"#fff\"/>", "stage-1 view (tour order)"},
      {"<circle cx=\"8\" cy=\"0\" r=\"6\" fill=\"#e8710a\" stroke=\"#fff\"/>", "stage-2 view (next best)"},
      {"<circle cx=\"8\" cy=\"0\" r=\"5.5\" fill=\"#fff\" stroke=\"#80868b\" stroke-dasharray=\"2 2\"/>", "skipped view"},
      {"<path d=\"M5 -3 L11 3 M5 3 L11 -3\" stroke=\"#202124\" stroke-width=\"1.4\"/>", "estimated position"},
      {"<path d=\"M0 0 H16\" stroke=\"#1a73e8\" stroke-width=\"2.2\"/>", "path driven, stage 1"},
      {"<path d=\"M0 0 H16\" stroke=\"#e8710a\" stroke-width=\"2.2\"/>", "path driven, stage 2"},
      {"<path d=\"M0 0 H16\" stroke=\"#d93025\" stroke-width=\"2.2\" stroke-dasharray=\"4 3\"/>", "blocked path"},
      {"<circle cx=\"8\" cy=\"0\" r=\"5\" fill=\"#d93025\" fill-opacity=\"0.25\" stroke=\"#d93025\"/>", "obstacle added"},
      {"<rect x=\"1\" y=\"-5\" width=\"14\" height=\"10\" fill=\"#aab1bb\" stroke=\"#6f7782\"/>", "building / obstacle"},
      {"<rect x=\"1\" y=\"-5\" width=\"14\" height=\"10\" fill=\"url(#vr-hatch)\" stroke=\"#e57373\"/>", "keep-out"},
      {"<rect x=\"1\" y=\"-5\" width=\"14\" height=\"10\" fill=\"#8e24aa\" fill-opacity=\"0.1\" stroke=\"#8e24aa\" stroke-dasharray=\"3 2\"/>", "region (topological)"},
      {"<rect x=\"3.5\" y=\"-4.5\" width=\"9\" height=\"9\" fill=\"#188038\" stroke=\"#fff\"/>", "start"},
  };
  const double col = 176;
  const int per_row = std::max(1, static_cast<int>(width / col));
  for (int i = 0; i < static_cast<int>(std::size(items)); ++i) {
    const double x = x0 + (i % per_row) * col, y = y0 + (i / per_row) * 20;
    out += "<g transform=\"translate(" + fixed(x, 1) + " " + fixed(y, 1) + ")\">" + items[i].svg +
           "<text x=\"22\" y=\"4\" class=\"lg\">" + items[i].label + "</text></g>\n";
  }
}

}  // namespace

std::string map_svg(const Json& summary, const std::vector<View>& views, const SiteMap& map,
                    double width_px) {
  Frame f;
  for (const MapFeature& feat : map.features)
    if (!feat.generated)
      for (const Point2& p : feat.polygon.outer) f.include(p);
  for (const View& v : views)
    for (const auto& p : {v.truth, v.estimate})
      if (p) f.include(*p);
  const Json* paths = field(summary, "paths");
  if (paths && paths->is_array())
    for (const Json& path : *paths)
      if (const Json* pts = field(path, "points"); pts && pts->is_array())
        for (const Json& q : *pts)
          if (auto p = point(&q)) f.include(*p);
  f.fit(width_px);

  const double legend_w = f.width - 2 * f.left - 240;  // scale bar left, north arrow right
  const int rows = static_cast<int>(std::ceil(12.0 / std::max(1, static_cast<int>(legend_w / 176))));
  const double band = 24 + rows * 20.0;
  const double height = f.top + f.map_h + band;
  std::string out = "<svg class=\"map\" xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 " +
                    fixed(f.width, 0) + " " + fixed(height, 0) + "\" width=\"" + fixed(f.width, 0) +
                    "\" height=\"" + fixed(height, 0) + "\" role=\"img\" aria-label=\"site map\">\n";
  out += "<style>.lg{font:12px system-ui,sans-serif;fill:#3c4043}.vn{font:bold 9.5px system-ui,sans-serif;"
         "fill:#fff;text-anchor:middle}.rl{font:italic 13px system-ui,sans-serif;paint-order:stroke;"
         "stroke:#fff;stroke-width:3px;text-anchor:middle}.sb{font:11px system-ui,sans-serif;fill:#3c4043;"
         "text-anchor:middle}</style>\n";
  out += "<defs><pattern id=\"vr-hatch\" width=\"6\" height=\"6\" patternUnits=\"userSpaceOnUse\" "
         "patternTransform=\"rotate(45)\"><rect width=\"6\" height=\"6\" fill=\"#fdecea\"/>"
         "<path d=\"M0 0 V6\" stroke=\"#f3a6a0\" stroke-width=\"2\"/></pattern></defs>\n";
  out += "<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n";

  // Map features, bottom to top: site, regions, keep-outs, buildings and obstacles.
  for (const MapFeature* feat : map.of_kind(FeatureKind::site))
    out += polygon(f, *feat, feat->generated
                                 ? "fill=\"#f8f9f6\" stroke=\"#9aa0a6\" stroke-dasharray=\"6 4\""
                                 : "fill=\"#f8f9f6\" stroke=\"#5f6368\" stroke-width=\"1.5\"");
  const auto regions = map.of_kind(FeatureKind::region);
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const std::string c = kRegionColours[i % std::size(kRegionColours)];
    out += polygon(f, *regions[i], "fill=\"" + c + "\" fill-opacity=\"0.05\" stroke=\"" + c +
                                       "\" stroke-opacity=\"0.45\" stroke-dasharray=\"6 4\"");
  }
  for (const MapFeature* feat : map.of_kind(FeatureKind::keepout))
    out += polygon(f, *feat, "fill=\"url(#vr-hatch)\" stroke=\"#e57373\"");
  for (const MapFeature* feat : map.obstacles())
    out += polygon(f, *feat, feat->kind == FeatureKind::building
                                 ? "fill=\"#aab1bb\" stroke=\"#6f7782\" stroke-width=\"0.8\""
                                 : "fill=\"#80868b\" stroke=\"#5f6368\" stroke-width=\"0.8\"");
  for (std::size_t i = 0; i < regions.size(); ++i)
    if (!regions[i]->name.empty())
      out += "<text class=\"rl\"" + attr_xy("x", "y", f.px(centroid(regions[i]->polygon.outer))) +
             " fill=\"" + kRegionColours[i % std::size(kRegionColours)] + "\">" + esc(regions[i]->name) +
             "</text>\n";

  // Paths driven: arrived ones in their stage's colour, blocked ones dashed red on top.
  if (paths && paths->is_array())
    for (const bool blocked_pass : {false, true})
      for (const Json& path : *paths) {
        const bool blocked = text(&path, "status") == "blocked";
        if (blocked != blocked_pass) continue;
        std::vector<Point2> pts;
        if (const Json* arr = field(path, "points"); arr && arr->is_array())
          for (const Json& q : *arr)
            if (auto p = point(&q)) pts.push_back(*p);
        if (pts.size() < 2) continue;
        const int n = view_number(views, field(path, "to_view"));
        const bool stage2 = n > 0 && views[n - 1].stage == 2;
        std::string title = blocked ? "blocked path" : "path";
        if (n) title += " to view " + std::to_string(n);
        title += ", " + fmt(number(&path, "length_m"), 1, "m");
        const std::string style =
            blocked ? std::string("stroke=\"") + kBlocked + "\" stroke-width=\"2.2\" stroke-dasharray=\"6 4\""
                    : std::string("stroke=\"") + (stage2 ? kStage2 : kStage1) +
                          "\" stroke-width=\"2.2\" stroke-opacity=\"0.8\"";
        out += polyline(f, pts, style + " stroke-linejoin=\"round\" stroke-linecap=\"round\"", title);
      }
  if (const Json* obs = field(summary, "obstacles_added"); obs && obs->is_array())
    for (const Json& o : *obs) {
      const auto at = point(&o, "at");
      if (!at) continue;
      const Point2 c = f.px(*at);
      const double r = std::max(5.0, number(&o, "radius").value_or(1.0) * f.s);
      const std::string what = text(&o, "what");
      out += "<g class=\"obstacle\"><circle" + attr_xy("cx", "cy", c) + " r=\"" + fixed(r, 1) +
             "\" fill=\"#d93025\" fill-opacity=\"0.25\" stroke=\"#d93025\" stroke-width=\"1.5\"/>"
             "<title>obstacle added: " + esc(what.empty() ? "unmapped" : what) + "</title></g>\n";
    }

  // The start: where the first path driven begins.
  const Json* first = paths && paths->is_array() && !paths->empty() ? field((*paths)[0], "points") : nullptr;
  if (first && first->is_array() && !first->empty())
    if (const auto start = point(&first->front())) {
      const Point2 c = f.px(*start);
      out += "<g class=\"start\"><title>start</title><rect x=\"" + fixed(c.x() - 5, 1) + "\" y=\"" +
             fixed(c.y() - 5, 1) + "\" width=\"10\" height=\"10\" fill=\"#188038\" stroke=\"#fff\"/></g>\n";
    }
  // Estimates under the markers: an x and a line from the true position.
  for (const View& v : views) {
    if (!v.estimate) continue;
    const Point2 e = f.px(*v.estimate);
    if (v.truth)
      out += "<path d=\"M" + f.xy(*v.truth) + " L" + f.xy(*v.estimate) +
             "\" stroke=\"#202124\" stroke-width=\"1\"/>";
    out += "<path d=\"M" + fixed(e.x() - 3, 1) + "," + fixed(e.y() - 3, 1) + " l6,6 m0,-6 l-6,6\" "
           "stroke=\"#202124\" stroke-width=\"1.4\"/>\n";
  }
  // View markers, numbered in the order taken; one <g class="view"> each.
  const double r = views.size() >= 100 ? 10 : 8.5;
  for (const View& v : views) {
    const auto at = v.truth ? v.truth : v.estimate ? v.estimate : v.target;
    if (!at) continue;
    const Point2 c = f.px(*at);
    const std::string fill = v.skipped ? "#fff" : v.stage == 2 ? kStage2 : kStage1;
    std::string title = "view " + std::to_string(v.number) + " (stage " + std::to_string(v.stage) +
                        "): " + esc(text(v.json, "status"));
    if (const Json* reg = field(v.json, "region"))
      title += ", region " + esc(text(reg, "name")) + " p=" + fmt(number(reg, "probability"), 2);
    if (v.truth && v.estimate)
      title += ", estimate off by " + fmt((*v.truth - *v.estimate).norm(), 2, "m");
    out += "<g class=\"view s" + std::to_string(v.stage) + (v.skipped ? " skipped" : "") +
           "\"><title>" + title + "</title><circle" + attr_xy("cx", "cy", c) + " r=\"" + fixed(r, 1) +
           "\" fill=\"" + fill + "\" stroke=\"" + (v.skipped ? "#80868b" : "#fff") + "\" stroke-width=\"1.2\"" +
           (v.skipped ? " stroke-dasharray=\"2 2\"" : "") + "/><text class=\"vn\"" +
           attr_xy("x", "y", c + Point2(0, 3.4)) + (v.skipped ? " style=\"fill:#5f6368\"" : "") + ">" +
           std::to_string(v.number) + "</text></g>\n";
  }

  // Bottom band: scale bar (left), legend, north arrow (right).
  const double y0 = f.top + f.map_h + 18;
  const double len = nice_length(200 / f.s), len_px = len * f.s;
  const std::string unit = len >= 1000 ? "km" : "m";
  const double shown = len >= 1000 ? len / 1000 : len;
  for (int k = 0; k < 4; ++k)
    out += "<rect x=\"" + fixed(f.left + k * len_px / 4, 1) + "\" y=\"" + fixed(y0, 1) + "\" width=\"" +
           fixed(len_px / 4, 1) + "\" height=\"6\" fill=\"" + (k % 2 ? "#fff" : "#3c4043") +
           "\" stroke=\"#3c4043\" stroke-width=\"0.8\"/>";
  for (int k = 0; k <= 2; ++k)
    out += "<text class=\"sb\" x=\"" + fixed(f.left + k * len_px / 2, 1) + "\" y=\"" + fixed(y0 + 20, 1) +
           "\">" + fixed(shown * k / 2, shown < 2 ? 1 : 0) + (k == 2 ? "&#8239;" + unit : "") + "</text>";
  out += "\n";
  legend(out, f.left + 200, y0 + 4, legend_w);
  const double nx = f.width - f.left - 12;
  out += "<g transform=\"translate(" + fixed(nx, 1) + " " + fixed(y0 + 4, 1) + ")\">"
         "<path d=\"M0 -12 L6 6 L0 2 L-6 6 Z\" fill=\"#3c4043\"/>"
         "<text class=\"sb\" x=\"0\" y=\"20\" style=\"font-weight:bold\">N</text></g>\n";
  out += "</svg>\n";
  return out;
}

}  // namespace vantage::jobs::report
