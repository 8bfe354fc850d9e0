#pragma once
// A ground-truth world for the mapping and next-best-view tests (the voxblox pattern):
// axis-aligned box buildings on a ground plane, and a 360-degree scanner simulated by
// exact ray casting (slab test against every box). The Embree simulator of hw/ is not
// needed for these tests.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "vantage/storage/point_cloud.hpp"

namespace vantage::test {

struct Box {
  Eigen::Vector3d min, max;
};

struct BoxWorld {
  std::vector<Box> boxes;
  double ground_z = 0.5;  ///< the ground plane (inside voxel layer 0 at 1 m)

  /// Distance along unit `d` from `o` to the first surface, or +inf.
  double cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    double best = std::numeric_limits<double>::infinity();
    if (d.z() < 0) best = (ground_z - o.z()) / d.z();
    for (const Box& b : boxes) {
      double t0 = 0, t1 = best;
      for (int i = 0; i < 3 && t0 <= t1; ++i) {
        if (d[i] == 0) {
          if (o[i] < b.min[i] || o[i] > b.max[i]) t0 = t1 + 1;
          continue;
        }
        double a = (b.min[i] - o[i]) / d[i], c = (b.max[i] - o[i]) / d[i];
        if (a > c) std::swap(a, c);
        t0 = std::max(t0, a);
        t1 = std::min(t1, c);
      }
      if (t0 <= t1 && t0 > 0) best = t0;
    }
    return best;
  }

  /// A scan from `origin`: azimuth 0..360 and elevation [el_min, el_max] in steps of
  /// `step_deg`; returns the world-frame hits within max_range. With no_return > 0 a
  /// ray that hits nothing within max_range is reported at that distance, as scanners
  /// report no-return beams (integration then clears it up to its max range).
  PointCloud scan(const Eigen::Vector3d& origin, double step_deg = 1.0, double el_min = -60,
                  double el_max = 60, double max_range = 1e9, double no_return = 0) const {
    PointCloud pc;
    const double r = std::numbers::pi / 180;
    for (double el = el_min; el <= el_max + 1e-9; el += step_deg)
      for (double az = 0; az < 360 - 1e-9; az += step_deg) {
        const Eigen::Vector3d d(std::cos(el * r) * std::cos(az * r), std::cos(el * r) * std::sin(az * r),
                                std::sin(el * r));
        double t = cast(origin, d);
        if (!(t <= max_range)) {
          if (no_return <= 0) continue;
          t = no_return;
        }
        const Eigen::Vector3d p = origin + t * d;
        pc.x.push_back(static_cast<float>(p.x()));
        pc.y.push_back(static_cast<float>(p.y()));
        pc.z.push_back(static_cast<float>(p.z()));
      }
    return pc;
  }

  bool inside(const Eigen::Vector3d& p) const {
    for (const Box& b : boxes)
      if ((p.array() >= b.min.array()).all() && (p.array() <= b.max.array()).all()) return true;
    return false;
  }
};

}  // namespace vantage::test
