#pragma once
// A small simulated site for the model tests: flat ground, two turned boxes and a
// column, scanned by the hw simulator's scanner (Embree ray casting) from a few
// positions, coarse (0.5 degree steps) so that the tests stay fast.
#include <memory>
#include <vector>

#include "vantage/hw/scene.hpp"
#include "vantage/hw/sim_models.hpp"

namespace vantage::test {

inline std::shared_ptr<hw::Scene> box_scene() {
  hw::SceneMesh m;
  const auto ground = m.add_object({"ground", "g", false, hw::Material::ground});
  const auto a = m.add_object({"building", "a", true, hw::Material::facade});
  const auto b = m.add_object({"building", "b", true, hw::Material::concrete});
  const auto c = m.add_object({"column", "c", false, hw::Material::concrete});
  hw::add_ground(m, ground, {-14, -14}, {14, 14}, 2.0);
  hw::add_box(m, a, {3.2, 1.1, 1.5}, {2.0, 3.0, 3.0}, 0.3);
  hw::add_box(m, b, {-2.7, -3.1, 1.0}, {1.5, 1.8, 2.0}, -0.5);
  hw::add_cylinder(m, c, {-1.5, 3.0, 0}, 0.4, 2.5, 24);
  return std::make_shared<hw::Scene>(std::move(m));
}

inline Pose scanner_at(double x, double y, double z, double heading) {
  Pose p = Pose::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  p.linear() = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

inline std::vector<Pose> box_scene_poses() {
  return {scanner_at(0, 0, 1.0, 0.0), scanner_at(6.5, -2.0, 1.2, 1.0), scanner_at(-5.5, 1.0, 0.9, 2.0),
          scanner_at(1.0, 6.0, 1.1, -1.0), scanner_at(-1.0, -7.0, 1.0, 0.5)};
}

inline hw::ScanSettings coarse_scan(double noise = 0.01) {
  hw::ScanSettings s;
  s.h_resolution = s.v_resolution = 0.5 * 3.14159265358979323846 / 180;
  s.v_min = -50 * 3.14159265358979323846 / 180;
  s.v_max = 40 * 3.14159265358979323846 / 180;
  s.max_range = 15;
  s.range_noise = noise;
  s.intensity = false;
  return s;
}

}  // namespace vantage::test
