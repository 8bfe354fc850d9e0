#pragma once
// The scanner's constraints on what a visible wall piece actually images (seed section
// 4.1): minimum and maximum range, maximum grazing angle, the wall must face the
// scanner, and a horizontal field of view around a heading. Each one is a closed-form
// interval along the wall's line, so clipping is exact.
#include <array>
#include <numbers>

#include "vantage/planning/interval_set.hpp"
#include "vantage/planning/planning_scene.hpp"

namespace vantage::planning {

struct ScannerModel {
  double min_range = 1.0;    ///< metres; closer points are not measured
  double max_range = 100.0;  ///< metres; the seed's Leica scanner measures up to 100 m
  /// Radians; the largest angle between a ray and the wall's normal that still returns
  /// a usable sample (the seed uses 70 degrees).
  double max_grazing = 70.0 * std::numbers::pi / 180.0;
  double fov = 2 * std::numbers::pi;  ///< radians, horizontal field of view (360 degrees)
  double heading = 0;  ///< radians, counter-clockwise from +x, the centre of the field of view

  /// Throws a BadInput Error naming the field (e.g. "scanner.max_grazing") when a value
  /// is out of range: 0 <= min_range < max_range < inf, 0 < max_grazing <= pi/2,
  /// 0 < fov <= 2 pi, finite heading.
  void validate() const;
};

/// The parts of a wall's line that a scanner at p images: up to four intervals in metres
/// along the edge (clamped to [0, edge.length]).
struct ScanWindow {
  std::array<Interval, 4> parts;
  int count = 0;
};

/// Let D be p's distance to the edge's line and u the offset along it from the foot of
/// the perpendicular; a point at distance R = sqrt(D^2 + u^2) is imaged when
///  - the edge faces p (p on its free side, D > 0; back faces are invisible),
///  - min_range <= R <= max_range (the seed's circle cases, solved for u),
///  - its grazing angle theta, cos(theta) = D / R, is at most max_grazing, i.e.
///    |u| <= D tan(max_grazing),
///  - the ray's direction lies in the field of view: with alpha the ray's angle from the
///    wall's inward normal, u = D tan(alpha), so the FOV wedge is an interval of alpha.
ScanWindow scan_window(const Point2& p, const BoundaryEdge& edge, const ScannerModel& model);

/// Appends the parts of [lo, hi] (metres along `edge`) inside `window` as pieces.
void clip_to_window(std::uint32_t edge, double lo, double hi, const ScanWindow& window,
                    std::vector<EdgePiece>& out);

}  // namespace vantage::planning
