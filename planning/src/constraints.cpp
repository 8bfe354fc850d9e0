#include "vantage/planning/constraints.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "geometry2.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::planning {

namespace {

constexpr double kPi = std::numbers::pi;

double wrap_pi(double a) {  // into (-pi, pi]
  a = std::remainder(a, 2 * kPi);
  return a <= -kPi ? a + 2 * kPi : a;
}

void check(bool ok, const char* field, double value, const char* rule, bool angle = false) {
  if (ok) return;
  std::string shown = std::to_string(value);
  if (angle) shown += " rad (" + std::to_string(value * 180 / kPi) + " deg)";
  throw bad_input(std::string("scanner.") + field + " = " + shown + " is out of range: " + rule);
}

}  // namespace

void ScannerModel::validate() const {
  check(std::isfinite(min_range) && min_range >= 0, "min_range", min_range,
        "must be a finite distance >= 0 m");
  check(std::isfinite(max_range) && max_range > min_range, "max_range", max_range,
        "must be finite and larger than min_range");
  check(max_grazing > 0 && max_grazing <= kPi / 2, "max_grazing", max_grazing,
        "must be in (0, 90] degrees", true);
  check(fov > 0 && fov <= 2 * kPi, "fov", fov, "must be in (0, 360] degrees", true);
  check(std::isfinite(heading), "heading", heading, "must be finite", true);
}

ScanWindow scan_window(const Point2& p, const BoundaryEdge& edge, const ScannerModel& m) {
  ScanWindow w;
  const Point2 ap = p - edge.a;
  const double D = ap.dot(edge.normal);
  if (!(D > 1e-9) || D > m.max_range) return w;  // back face, edge-on, or out of range
  const double foot = ap.dot(edge.dir);          // edge parameter of the perpendicular's foot

  // Range annulus and grazing cone: |u| in [u_lo, u_hi] (seed section 4.1).
  const double u_lo = m.min_range > D ? std::sqrt(m.min_range * m.min_range - D * D) : 0.0;
  double u_hi = std::sqrt(m.max_range * m.max_range - D * D);
  if (m.max_grazing < kPi / 2) u_hi = std::min(u_hi, D * std::tan(m.max_grazing));
  if (u_lo > u_hi) return w;
  std::array<Interval, 2> sym;
  int nsym = 0;
  if (u_lo > 0) {
    sym[nsym++] = {-u_hi, -u_lo};
    sym[nsym++] = {u_lo, u_hi};
  } else {
    sym[nsym++] = {-u_hi, u_hi};
  }

  // Field of view: alpha = angle from the inward normal -n, positive towards +dir.
  std::array<Interval, 2> fov;
  int nfov = 0;
  if (m.fov >= 2 * kPi) {
    fov[nfov++] = {-u_hi, u_hi};
  } else {
    const Point2 inward = -edge.normal;
    const double c = wrap_pi(m.heading - std::atan2(inward.y(), inward.x()));
    const double lim = kPi / 2 - 1e-12;
    for (int k = -1; k <= 1 && nfov < 2; ++k) {
      const double a0 = std::max(c - m.fov / 2 + 2 * kPi * k, -lim);
      const double a1 = std::min(c + m.fov / 2 + 2 * kPi * k, lim);
      if (a0 < a1) fov[nfov++] = {D * std::tan(a0), D * std::tan(a1)};
    }
  }

  for (int i = 0; i < nsym; ++i)
    for (int j = 0; j < nfov; ++j) {
      const double lo = std::max({sym[i].lo, fov[j].lo, -foot}) + foot;
      const double hi = std::min({sym[i].hi, fov[j].hi, edge.length - foot}) + foot;
      if (hi - lo > kIntervalEps) w.parts[w.count++] = {lo, hi};
    }
  for (int i = 1; i < w.count; ++i)  // at most four parts: insertion sort by start
    for (int j = i; j > 0 && w.parts[j].lo < w.parts[j - 1].lo; --j)
      std::swap(w.parts[j], w.parts[j - 1]);
  return w;
}

void clip_to_window(std::uint32_t edge, double lo, double hi, const ScanWindow& window,
                    std::vector<EdgePiece>& out) {
  for (int i = 0; i < window.count; ++i) {
    const double a = std::max(lo, window.parts[i].lo), b = std::min(hi, window.parts[i].hi);
    if (b - a > kIntervalEps) out.push_back({edge, a, b});
  }
}

}  // namespace vantage::planning
