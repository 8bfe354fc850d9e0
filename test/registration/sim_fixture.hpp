#pragma once
// Simulated scans of examples/quad for the registration tests: the scene is built once,
// scans are coarse (1 deg grid, ~25k points) to keep the suite fast. The scanner returns
// up to 88 deg of grazing, as a real one does on the ground (the simulator's default of
// 70 deg, the planning limit, hides the ground beyond 2.7 m and leaves the height of a
// pair of street scans unobservable).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <string>

#include "vantage/hw/sim_models.hpp"
#include "vantage/hw/site_scene.hpp"

namespace vantage::registration::test {

inline const hw::Scene& quad_scene() {
  static const std::unique_ptr<hw::Scene> scene = [] {
    const auto site = hw::load_site(std::string(VANTAGE_SOURCE_DIR) + "/examples/quad");
    return std::make_unique<hw::Scene>(hw::build_scene_mesh(site.map, site.scene));
  }();
  return *scene;
}

inline hw::ScanSettings coarse_settings() {
  hw::ScanSettings s;
  s.h_resolution = s.v_resolution = 1.0 * M_PI / 180;
  s.max_range = 60;
  s.max_grazing = 88 * M_PI / 180;
  return s;
}

/// The scanner 1 m above the ground at (x, y), turned by `heading` (radians).
inline Pose scan_pose(double x, double y, double heading) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, quad_scene().ground_height(x, y) + 1.0);
  return T;
}

inline PointCloud scan_at(const Pose& T_world_scan, std::uint64_t seed) {
  return hw::simulate_scan(quad_scene(), T_world_scan, coarse_settings(), seed).cloud;
}

/// A rotation of `deg` degrees about `axis` and a translation of `metres` along `dir`.
inline Pose perturbation(double metres, const Eigen::Vector3d& dir, double deg, const Eigen::Vector3d& axis) {
  Pose E = Pose::Identity();
  E.linear() = Eigen::AngleAxisd(deg * M_PI / 180, axis.normalized()).toRotationMatrix();
  E.translation() = dir.normalized() * metres;
  return E;
}

inline double translation_error(const Pose& a, const Pose& b) { return (a.translation() - b.translation()).norm(); }
inline double rotation_error_deg(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd(a.rotation().transpose() * b.rotation()).angle() * 180 / M_PI;
}

}  // namespace vantage::registration::test
