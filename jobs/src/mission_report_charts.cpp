// The report's charts (mission_report.hpp, sections 4 and 6) as inline SVG: surface
// coverage against the views taken, with the stage boundary and the baselines of
// --compare-baseline, and the time spent in each stage.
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

struct Label {
  double y = 0;
  std::string colour, body;
};

}  // namespace

std::string coverage_svg(const Json& summary, const std::vector<View>& views) {
  const double W = 940, H = 310, L = 58, R = 250, T = 26, B = 46;
  const double pw = W - L - R, ph = H - T - B;
  struct Base { const char* key; const char* name; const char* colour; };
  const Base bases[] = {{"stage1_only", "stage 1 only", "#5f6368"}, {"seed_method", "seed method", "#9334e6"}};
  const Json* baseline = field(summary, "baseline");
  double xmax = std::max<double>(1, static_cast<double>(views.size()));
  for (const Base& b : bases)
    if (auto n = number(field(baseline, b.key), "views")) xmax = std::max(xmax, *n);
  const auto X = [&](double v) { return L + v / xmax * pw; };
  const auto Y = [&](double share) { return T + (1 - std::clamp(share, 0.0, 1.0)) * ph; };

  std::string out = svg_open("chart coverage", W, H, "coverage against views");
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
  out += text_at(L + pw / 2, H - 8, "m", "view number (order taken)");
  out += text_at(14, T + ph / 2, "m", "surface coverage", " transform=\"rotate(-90 14 " + fixed(T + ph / 2, 1) + ")\"");
  out += "\n";

  // Stage boundary between the last stage-1 view and the first stage-2 one.
  int last1 = 0, first2 = 0;
  for (const View& v : views) {
    if (v.stage == 1) last1 = v.number;
    if (v.stage == 2 && !first2) first2 = v.number;
  }
  if (last1 && first2) {
    const double xb = X(last1 + 0.5);
    out += line(xb, T - 4, xb, T + ph, "stroke=\"#80868b\" stroke-dasharray=\"4 3\"");
    out += text_at(xb - 6, T - 8, "e", "stage 1") + text_at(xb + 6, T - 8, "", "stage 2") + "\n";
  }

  // Baselines: a dashed level and a diamond at their view count.
  std::vector<Label> labels;
  for (const Base& b : bases) {
    const Json* base = field(baseline, b.key);
    const auto cov = number(base, "coverage");
    if (!cov) continue;
    const double y = Y(*cov);
    out += line(L, y, L + pw, y, std::string("stroke=\"") + b.colour + "\" stroke-dasharray=\"6 4\"");
    if (auto n = number(base, "views"))
      out += "<path d=\"M" + fixed(X(*n), 1) + "," + fixed(y - 5, 1) + " l5,5 l-5,5 l-5,-5 Z\" fill=\"" +
             b.colour + "\"/>";
    std::string body = std::string(b.name) + " " + pct(cov);
    if (auto n = number(base, "views")) body += " &#183; " + fixed(*n, 0) + " views";
    labels.push_back({y, b.colour, body});
    out += "\n";
  }

  // This mission: one line per stage, the stage-2 one starting from the last stage-1 point.
  std::vector<std::pair<double, double>> pts[2];
  std::optional<std::pair<double, double>> last;
  std::optional<double> last_cov;
  bool bridged = false;
  for (const View& v : views) {
    const auto c = number(v.json, "coverage_after");
    if (!c) continue;
    auto& s = pts[v.stage == 2 ? 1 : 0];
    if (v.stage == 2 && s.empty() && last) {
      s.push_back(*last);
      bridged = true;
    }
    s.emplace_back(X(v.number), Y(*c));
    last = std::make_pair(X(v.number), Y(*c));
    last_cov = c;
  }
  const char* colours[2] = {"#1a73e8", "#e8710a"};
  for (int k = 0; k < 2; ++k) {
    if (pts[k].size() >= 2) {
      std::string d;
      for (std::size_t i = 0; i < pts[k].size(); ++i)
        d += (i ? " L" : "M") + fixed(pts[k][i].first, 1) + "," + fixed(pts[k][i].second, 1);
      out += "<path d=\"" + d + "\" fill=\"none\" stroke=\"" + colours[k] +
             "\" stroke-width=\"2.2\" stroke-linejoin=\"round\"/>";
    }
    for (std::size_t i = (k == 1 && bridged) ? 1 : 0; i < pts[k].size(); ++i)
      out += "<circle class=\"pt\" cx=\"" + fixed(pts[k][i].first, 1) + "\" cy=\"" +
             fixed(pts[k][i].second, 1) + "\" r=\"2.6\" fill=\"" + colours[k] + "\"/>";
    out += "\n";
  }
  if (last) {
    std::optional<double> final_cov = number(field(summary, "coverage"), "surface");
    if (!final_cov) final_cov = last_cov;
    labels.push_back({last->second, first2 ? colours[1] : colours[0],
                      "this mission " + pct(final_cov) + " &#183; " + std::to_string(views.size()) + " views"});
  } else {
    out += text_at(L + pw / 2, T + ph / 2, "m", "no coverage recorded");
  }
  // Right-margin labels, pushed apart so they never overlap.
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
