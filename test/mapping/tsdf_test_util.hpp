#pragma once
// Analytic scans for the TSDF tests: a plane and a sphere, hit by the rays of a
// spherical grid from a scanner position, with optional Gaussian range noise.
#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "vantage/storage/point_cloud.hpp"

namespace vantage::test {

/// Distance along unit d from o to the surface, or +inf.
struct Plane {
  double z = 0;  ///< the plane z = const
  double cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    if (d.z() >= 0 && o.z() > z) return std::numeric_limits<double>::infinity();
    const double t = (z - o.z()) / d.z();
    return t > 0 ? t : std::numeric_limits<double>::infinity();
  }
};

struct Sphere {
  Eigen::Vector3d c{0, 0, 0};
  double r = 1;
  double cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    const Eigen::Vector3d oc = o - c;
    const double b = oc.dot(d), cc = oc.squaredNorm() - r * r, disc = b * b - cc;
    if (disc < 0) return std::numeric_limits<double>::infinity();
    const double t = -b - std::sqrt(disc);
    return t > 0 ? t : std::numeric_limits<double>::infinity();
  }
};

/// World-frame hits of a scan from `origin`: azimuth 0..360, elevation [el_min, el_max]
/// (degrees) in steps of `step_deg`, within max_range, with range noise `sigma`.
template <class Surface>
PointCloud analytic_scan(const Surface& s, const Eigen::Vector3d& origin, double step_deg, double el_min,
                         double el_max, double max_range = 1e9, double sigma = 0, unsigned seed = 1) {
  PointCloud pc;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 1);
  const double k = std::numbers::pi / 180;
  for (double el = el_min; el <= el_max + 1e-9; el += step_deg)
    for (double az = 0; az < 360 - 1e-9; az += step_deg) {
      const Eigen::Vector3d d(std::cos(el * k) * std::cos(az * k), std::cos(el * k) * std::sin(az * k),
                              std::sin(el * k));
      double t = s.cast(origin, d);
      if (!(t <= max_range)) continue;
      if (sigma > 0) t += sigma * noise(rng);
      const Eigen::Vector3d p = origin + t * d;
      pc.x.push_back(static_cast<float>(p.x()));
      pc.y.push_back(static_cast<float>(p.y()));
      pc.z.push_back(static_cast<float>(p.z()));
    }
  return pc;
}

}  // namespace vantage::test
