// The seed's Fig. 12 as a PNG: the WiFi coverage grid over the free space, the
// buildings, the access points and a colour legend with tick labels.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "localize_job_support.hpp"
#include "raster_draw.hpp"
#include "vantage/jobs/localize_coverage_job.hpp"

namespace vantage::jobs {

namespace {

// viridis at five stops: perceptually even, readable in grey.
std::uint32_t colour(double t) {
  static const std::array<std::array<double, 3>, 5> stops{
      {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}}};
  t = std::clamp(t, 0.0, 1.0) * 4;
  const int i = std::min(3, static_cast<int>(t));
  const double f = t - i;
  std::uint32_t c = 0;
  for (int ch = 0; ch < 3; ++ch) {
    const double v = stops[i][ch] * (1 - f) + stops[i + 1][ch] * f;
    c = (c << 8) | static_cast<std::uint32_t>(std::lround(v));
  }
  return c;
}

using raster::rect;
using raster::text;

}  // namespace

mapping::RgbImage coverage_figure(const WifiCoverageGrid& g, const SiteMap& map, const hw::Scene& scene, int scale) {
  const int mw = g.nx * scale, mh = g.ny * scale, legend = 90;
  mapping::RgbImage img(mw + legend, std::max(mh, 200));
  rect(img, 0, 0, img.width, img.height, 0xffffff);
  std::vector<const MapFeature*> keepouts = map.of_kind(FeatureKind::keepout);
  const std::vector<const MapFeature*> obstacles = map.obstacles();
  const auto inside_any = [](const std::vector<const MapFeature*>& fs, const Point2& p) {
    for (const MapFeature* f : fs)
      if (in_polygon(f->polygon, p)) return true;
    return false;
  };
  for (int iy = 0; iy < g.ny; ++iy) {
    for (int ix = 0; ix < g.nx; ++ix) {
      const float v = g.value[static_cast<std::size_t>(iy) * g.nx + ix];
      const Point2 p = g.origin + Point2((ix + 0.5) * g.cell, (iy + 0.5) * g.cell);
      std::uint32_t c = 0xffffff;
      if (!std::isnan(v)) c = colour((v - g.lo) / (g.hi - g.lo));
      else if (inside_any(obstacles, p)) c = 0x505050;
      else if (inside_any(keepouts, p)) c = 0xc8d8c0;
      const int y0 = (g.ny - 1 - iy) * scale;  // north up
      rect(img, ix * scale, y0, (ix + 1) * scale, y0 + scale, c);
    }
  }
  for (const hw::AccessPoint& ap : scene.mesh().access_points) {
    const int x = static_cast<int>((ap.position.x() - g.origin.x()) / g.cell * scale);
    const int y = mh - 1 - static_cast<int>((ap.position.y() - g.origin.y()) / g.cell * scale);
    rect(img, x - 3, y - 3, x + 4, y + 4, 0x000000);
    rect(img, x - 2, y - 2, x + 3, y + 3, 0xffffff);
  }
  // Legend: a vertical bar from lo (bottom) to hi (top) with ticks and labels.
  const int bx = mw + 12, top = 28, bottom = img.height - 12;
  text(img, bx, 8, g.metric == CoverageMetric::count ? "APs" : "dBm", 2, 0x000000);
  for (int y = top; y < bottom; ++y) {
    const double t = 1.0 - static_cast<double>(y - top) / std::max(1, bottom - top - 1);
    rect(img, bx, y, bx + 16, y + 1, colour(t));
  }
  const double span = g.hi - g.lo;
  const double step = g.metric == CoverageMetric::count ? std::max(1.0, std::ceil(span / 6)) : 10.0;
  for (double v = std::ceil(g.lo / step) * step; v <= g.hi + 1e-9; v += step) {
    const int y = bottom - 1 - static_cast<int>(std::lround((v - g.lo) / span * (bottom - top - 1)));
    rect(img, bx + 16, y, bx + 21, y + 1, 0x000000);
    char label[16];
    std::snprintf(label, sizeof label, "%.0f", v);
    text(img, bx + 24, y - 5, label, 2, 0x000000);
  }
  return img;
}

}  // namespace vantage::jobs
