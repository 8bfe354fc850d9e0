// The evaluation's curves as a PNG (evaluate_parts.hpp): share of the ceiling after
// every view, one line per run, one colour per method, with axes and a legend.
#include <algorithm>
#include <cmath>
#include <map>

#include "evaluate_parts.hpp"
#include "raster_draw.hpp"

namespace vantage::jobs::evaluate {

void write_curves_png(const std::string& path, const std::vector<RunRow>& rows) {
  constexpr int W = 960, H = 540, L = 70, R = 200, T = 30, B = 60, kText = 2;
  const int pw = W - L - R, ph = H - T - B;
  mapping::RgbImage img(W, H);
  raster::rect(img, 0, 0, W, H, 0xffffff);
  int xmax = 1;
  double ymin = 1;
  for (const RunRow& r : rows)
    for (const CurvePoint& p : r.curve) {
      xmax = std::max(xmax, p.views);
      ymin = std::min(ymin, p.of_ceiling);
    }
  // The interesting part is near the top: from the lowest tenth any curve reaches.
  ymin = std::clamp(std::floor(ymin * 10) / 10, 0.0, 0.9);
  const auto X = [&](double v) { return L + v / xmax * pw; };
  const auto Y = [&](double v) { return T + (1 - (std::clamp(v, ymin, 1.02) - ymin) / (1 - ymin)) * ph; };
  for (int k = 0; k <= 10; ++k) {
    const double v = ymin + (1 - ymin) * k / 10;
    raster::line(img, L, Y(v), L + pw, Y(v), k == 0 ? 0x9aa0a6 : 0xe8eaed);
    const std::string label = std::to_string(static_cast<int>(std::lround(v * 100))) + "%";
    raster::text(img, L - 8 - raster::text_width(label, kText), static_cast<int>(Y(v)) - 5, label, kText, 0x3c4043);
  }
  int step = 1000;  // about ten ticks of 1, 2 or 5 times a power of ten
  for (int s : {1, 2, 5, 10, 20, 50, 100, 200, 500})
    if (xmax / s <= 10) {
      step = s;
      break;
    }
  for (int v = 0; v <= xmax; v += step) {
    raster::line(img, X(v), T + ph, X(v), T + ph + 5, 0x9aa0a6);
    const std::string label = std::to_string(v);
    raster::text(img, static_cast<int>(X(v)) - raster::text_width(label, kText) / 2, T + ph + 10, label, kText, 0x3c4043);
  }
  raster::text(img, L + pw / 2 - raster::text_width("views scanned", kText) / 2, H - 24, "views scanned", kText, 0x3c4043);
  raster::text(img, 8, 8, "share of the coverage ceiling", kText, 0x3c4043);
  const std::map<std::string, std::uint32_t> colours{{"vantage", 0x1a73e8}, {"stage1", 0x188038}, {"seed", 0x9334e6}};
  std::vector<std::string> seen;
  for (const RunRow& r : rows) {
    const auto c = colours.count(r.method) ? colours.at(r.method) : 0x5f6368u;
    for (std::size_t i = 1; i < r.curve.size(); ++i)
      raster::line(img, X(r.curve[i - 1].views), Y(r.curve[i - 1].of_ceiling), X(r.curve[i].views),
                   Y(r.curve[i].of_ceiling), c, 2);
    if (!r.curve.empty() && std::find(seen.begin(), seen.end(), r.method) == seen.end()) seen.push_back(r.method);
  }
  raster::line(img, L, Y(1.0), L + pw, Y(1.0), 0x5f6368);
  int ly = T + 10;
  for (const std::string& m : seen) {
    const auto c = colours.count(m) ? colours.at(m) : 0x5f6368u;
    raster::rect(img, L + pw + 16, ly + 3, L + pw + 40, ly + 7, c);
    raster::text(img, L + pw + 48, ly, m == "seed" ? "seed's method" : m == "stage1" ? "stage 1 alone" : "vantage", kText,
                 c);
    ly += 20;
  }
  raster::text(img, L + pw + 16, ly + 6, "one line per seed", kText, 0x5f6368);
  mapping::write_png(path, img);
}

}  // namespace vantage::jobs::evaluate
