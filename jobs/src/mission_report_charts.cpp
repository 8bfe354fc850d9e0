// The report's charts (mission_report.hpp, sections 4 and 6) as inline SVG: coverage
// (as a share of the ceiling where it is known) after every view taken, for this mission
// (stage 2 in its own colour) and the seed's method of --compare-baseline, and the time
// spent in each stage.
#include <algorithm>
#include <cmath>

#include "mission_report_parts.hpp"

namespace vantage::jobs::report {

namespace {

constexpr const char* kFont = "font:12px system-ui,sans-serif;fill:#3c4043";

std::string svg_open(const char* cls, double w, double h, const char* label) {
  return std::string("<svg class=\"") + cls + "\" xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 " +
         fixed(w, 0) + " " + fixed(h, 0) + "\" width=\"" + fixed(w, 0) + "\" height=\"" + fixed(h, 0) +
         "\" role=\"img\" aria-label=\"" + label + "\">\n<style>.t{" + kFont +
         "}.e{text-anchor:end}.m{text-anchor:middle}.b{font-weight:600}</style>\n"
         "<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n";
}

std::string text_at(double x, double y, const std::string& cls, const std::string& body,
                    const std::string& extra = "") {
  return "<text class=\"t " + cls + "\" x=\"" + fixed(x, 1) + "\" y=\"" + fixed(y, 1) + "\"" + extra + ">" +
         body + "</text>";
}

std::string line(double x1, double y1, double x2, double y2, const std::string& style) {
  return "<line x1=\"" + fixed(x1, 1) + "\" y1=\"" + fixed(y1, 1) + "\" x2=\"" + fixed(x2, 1) +
         "\" y2=\"" + fixed(y2, 1) + "\" " + style + "/>";
}

// An integer tick step of 1, 2 or 5 times a power of ten giving about `n` ticks.
int tick_step(double range, int n) {
  const double raw = std::max(1.0, range / n);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return static_cast<int>(m * p);
  return static_cast<int>(10 * p);
}

constexpr const char* kStage2Colour = "#e8710a";

struct Label {
  double y = 0;
  std::string colour, body;
};

/// One curve: a point per view (its tooltip: coverage and distance) joined by a line;
/// points of stage 2 in their own colour, their line from the last stage-1 point.
struct SeriesSvg {
  std::string svg;
  int stage1 = 0, stage2 = 0;  ///< points drawn of each stage
};
template <class XF, class YF, class ShareF>
SeriesSvg series_svg(const Json& pts, const char* name, const char* base_colour, XF X, YF Y, ShareF share) {
  SeriesSvg out;
  std::string d[2];
  std::optional<std::pair<double, double>> last1;
  for (const Json& p : pts) {
    const auto v = number(&p, "views");
    const auto y = share(p);
    if (!v || !y) continue;
    const int stage = static_cast<int>(number(&p, "stage").value_or(1));
    const std::string xy = fixed(X(*v), 1) + "," + fixed(Y(*y), 1);
    const std::string tip = "<title>" + std::string(name) + ", view " + fixed(*v, 0) + ": " + pct(y) + ", " +
                            fixed(number(&p, "distance_m").value_or(0), 0) + " m driven</title>";
    if (stage == 2) {
      if (d[1].empty()) d[1] = last1 ? "M" + fixed(last1->first, 1) + "," + fixed(last1->second, 1) + " L" : "M";
      else d[1] += " L";
      d[1] += xy;
      ++out.stage2;
    } else {
      d[0] += (d[0].empty() ? "M" : " L") + xy;
      last1 = std::make_pair(X(*v), Y(*y));
      ++out.stage1;
    }
    out.svg += "<circle class=\"pt\" cx=\"" + fixed(X(*v), 1) + "\" cy=\"" + fixed(Y(*y), 1) + "\" r=\"2.4\" fill=\"" +
               (stage == 2 ? kStage2Colour : base_colour) + "\">" + tip + "</circle>";
  }
  for (int k = 0; k < 2; ++k)
    if (!d[k].empty())
      out.svg += "<path d=\"" + d[k] + "\" fill=\"none\" stroke=\"" + (k ? kStage2Colour : base_colour) +
                 "\" stroke-width=\"2\" stroke-linejoin=\"round\"/>";
  return out;
}

}  // namespace

std::string coverage_svg(const Json& summary, const std::vector<View>& views) {
  const double W = 940, H = 330, L = 58, R = 300, T = 26, B = 46;  // R: the labels
  const double pw = W - L - R, ph = H - T - B;
  const Json* coverage = field(summary, "coverage");
  Json derived;  // a summary written before the curves: this mission's from its views
  const Json* curves = field(coverage, "curve");
  if (!curves) {
    Json pts = Json::array();
    int n = 0;
    for (const View& v : views)
      if (const auto c = number(v.json, "coverage_after"); c && !v.skipped)
        pts.push_back({{"views", ++n}, {"stage", v.stage}, {"coverage", *c}});
    derived = {{"mission", pts}};
    curves = &derived;
  }
  const auto ceiling = number(coverage, "ceiling");
  const bool of_ceiling = ceiling && *ceiling > 0;
  // y: share of the ceiling where it is known, else of the facade.
  const auto share = [&](const Json& p) -> std::optional<double> {
    if (of_ceiling) return number(&p, "of_ceiling");
    return number(&p, "coverage");
  };
  struct Series { const char* key; const char* name; const char* colour; };
  const std::string method = text(&summary, "method");
  const char* own = method == "seed" ? "seed's method" : method == "stage1" ? "stage 1 alone" : "Vantage";
  const Series series[] = {{"mission", own, "#1a73e8"}, {"seed_method", "seed's method (true poses)", "#9334e6"}};
  double xmax = 1;
  for (const Series& c : series)
    if (const Json* pts = field(curves, c.key); pts && pts->is_array() && !pts->empty())
      xmax = std::max(xmax, number(&pts->back(), "views").value_or(0));
  const auto X = [&](double v) { return L + v / xmax * pw; };
  const auto Y = [&](double v) { return T + (1 - std::clamp(v, 0.0, 1.0)) * ph; };

  std::string out = svg_open("chart coverage", W, H, "coverage against views taken");
  for (int k = 0; k <= 5; ++k) {
    const double y = Y(k / 5.0);
    out += line(L, y, L + pw, y, k ? "stroke=\"#e8eaed\"" : "stroke=\"#9aa0a6\"");
    out += text_at(L - 6, y + 4, "e", std::to_string(k * 20) + "&#8239;%");
  }
  const int step = tick_step(xmax, 10);
  for (int v = 0; v <= xmax; v += step) {
    out += line(X(v), T + ph, X(v), T + ph + 4, "stroke=\"#9aa0a6\"");
    out += text_at(X(v), T + ph + 17, "m", std::to_string(v));
  }
  out += text_at(L + pw / 2, H - 8, "m", "views scanned");
  const std::string ylabel = of_ceiling ? "share of the coverage ceiling" : "surface coverage";
  out += text_at(14, T + ph / 2, "m", ylabel, " transform=\"rotate(-90 14 " + fixed(T + ph / 2, 1) + ")\"");
  out += "\n";
  std::vector<Label> labels;
  if (of_ceiling) labels.push_back({Y(1.0), "#5f6368", "ceiling: " + pct(ceiling) + " of the facade"});

  bool any = false;
  for (const Series& c : series) {
    const Json* pts = field(curves, c.key);
    if (!pts || !pts->is_array() || pts->empty()) continue;
    any = true;
    const SeriesSvg drawn = series_svg(*pts, c.name, c.colour, X, Y, share);
    const int n1 = drawn.stage1, n2 = drawn.stage2;
    out += drawn.svg;
    if (n1 && n2) {  // the stage boundary
      const double xb = X(n1 + 0.5);
      out += line(xb, T - 4, xb, T + ph, "stroke=\"#80868b\" stroke-dasharray=\"4 3\"");
      out += text_at(xb - 6, T - 8, "e", "stage 1") + text_at(xb + 6, T - 8, "", "stage 2");
    }
    out += "\n";
    const Json& end = pts->back();
    std::string body = std::string(c.name) + " " + pct(share(end));
    body += " &#183; " + std::to_string(n1 + n2) + " views";
    if (n2) body += " (" + std::to_string(n1) + " + " + std::to_string(n2) + ")";
    labels.push_back({Y(share(end).value_or(0)), n2 ? kStage2Colour : c.colour, body});
  }
  if (of_ceiling) out += line(L, Y(1.0), L + pw, Y(1.0), "stroke=\"#5f6368\" stroke-dasharray=\"6 4\"");
  if (!any) out += text_at(L + pw / 2, T + ph / 2, "m", "no coverage recorded");
  // Right-margin labels, pushed apart so they never overlap; short enough to fit.
  std::sort(labels.begin(), labels.end(), [](const Label& a, const Label& b) { return a.y < b.y; });
  for (std::size_t i = 1; i < labels.size(); ++i) labels[i].y = std::max(labels[i].y, labels[i - 1].y + 15);
  for (const Label& l : labels)
    out += text_at(L + pw + 8, l.y + 4, "b", l.body, " style=\"fill:" + l.colour + "\"");
  out += "\n</svg>\n";
  return out;
}

std::string time_svg(const Json& summary) {
  const Json* t = field(summary, "time_s");
  std::vector<std::pair<std::string, double>> rows;
  const std::pair<const char*, const char*> known[] = {
      {"plan", "planning"}, {"stage1", "stage 1"}, {"stage2", "stage 2"}, {"model", "model"}};
  for (const auto& [key, name] : known)
    if (auto v = number(t, key)) rows.emplace_back(name, *v);
  if (t && t->is_object())
    for (auto it = t->begin(); it != t->end(); ++it) {
      const std::string& k = it.key();
      const bool seen = k == "total" || std::any_of(std::begin(known), std::end(known),
                                                    [&](const auto& p) { return k == p.first; });
      if (!seen && it->is_number()) rows.emplace_back(esc(k), it->get<double>());
    }
  if (rows.empty()) return "<p class=\"muted\">No times recorded.</p>\n";
  double sum = 0, vmax = 0;
  for (const auto& r : rows) {
    sum += std::max(0.0, r.second);
    vmax = std::max(vmax, r.second);
  }
  const double total = number(t, "total").value_or(sum);
  const double W = 940, L = 96, R = 190, row = 28, T = 8;
  const double H = T + row * static_cast<double>(rows.size()) + 28;
  std::string out = svg_open("chart time", W, H, "time per stage");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double y = T + row * static_cast<double>(i);
    const double w = vmax > 0 ? std::max(0.0, rows[i].second) / vmax * (W - L - R) : 0;
    out += text_at(L - 8, y + 18, "e", rows[i].first);
    out += "<rect x=\"" + fixed(L, 1) + "\" y=\"" + fixed(y + 5, 1) + "\" width=\"" + fixed(std::max(w, 1.0), 1) +
           "\" height=\"18\" rx=\"2\" fill=\"" + (i % 2 ? "#8ab4f8" : "#1a73e8") + "\"/>";
    std::string label = duration(rows[i].second);
    if (total > 0) label += " (" + fixed(100 * rows[i].second / total, 0) + "&#8239;%)";
    out += text_at(L + w + 6, y + 18, "", label) + "\n";
  }
  const double yb = T + row * static_cast<double>(rows.size()) + 4;
  out += line(L, T, L, yb - 2, "stroke=\"#9aa0a6\"");
  out += text_at(L, yb + 16, "b", "total " + duration(total) +
                                      (total > sum + 0.05 ? " (other work: " + duration(total - sum) + ")" : ""));
  out += "\n</svg>\n";
  return out;
}

}  // namespace vantage::jobs::report
