#pragma once
// Drives the simulated robot along a tour of the bundled quad site (examples/quad) and
// runs the pose filter on its odometry (every control step), GPS and compass (at
// `period` seconds), recording the truth, the fused estimate and the raw odometry at
// every sensor epoch. The jobs/ layer does the same conversion from hw readings.
#include <cmath>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "vantage/hw/simulator.hpp"
#include "vantage/hw/site_scene.hpp"
#include "vantage/localization/pose_filter.hpp"

namespace vantage::localization::test {

inline std::shared_ptr<const hw::Scene> quad_scene() {
  static const std::shared_ptr<const hw::Scene> scene = [] {
    const hw::SiteInput site = hw::load_site(std::string(VANTAGE_SOURCE_DIR) + "/examples/quad");
    return std::make_shared<const hw::Scene>(hw::build_scene_mesh(site.map, site.scene));
  }();
  return scene;
}

/// A loop around the central blocks along the streets (x = 54 and 146, y = 53 and 149;
/// x = 146 passes the trees standing in the street at x = 150), 376 m, counter-clockwise.
inline std::vector<Point2> quad_loop() { return {{146, 53}, {146, 149}, {54, 149}, {54, 53}}; }

inline double yaw(const Pose& T) { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); }

struct TourSample {
  double time = 0;
  PlanarPose truth{};
  PoseEstimate fused{};
  PlanarPose odometry{};  ///< the raw odometry, which started at the true pose
  bool gps = false;       ///< a fix was available at this epoch
  GpsMeasurement fix{};   ///< that fix (as the filter saw it), when gps
};

struct TourSpec {
  std::uint64_t seed = 1;
  hw::FaultModel faults{};
  Point2 start{54, 53};
  double start_heading = 0;
  std::vector<Point2> path = quad_loop();
  double speed = 1.0;
  double period = 1.0;  ///< seconds between GPS / compass readings
  bool compass = true;
  PoseFilterConfig filter{};
  /// Changes a fix before the filter sees it (multipath), by epoch time.
  std::function<void(double, GpsMeasurement&)> tamper{};
  /// Called at each epoch after the updates (e.g. to inject a registration result).
  std::function<void(hw::Simulator&, PoseFilter&)> at_epoch{};
};

struct TourRun {
  std::vector<TourSample> samples;
  PoseEstimate final{};
  double distance = 0;  ///< metres driven (truth)
};

inline PlanarPose true_planar(const hw::Simulator& sim) {
  const Pose T = sim.true_pose();
  return {T.translation().x(), T.translation().y(), yaw(T)};
}

inline TourRun drive_tour(const TourSpec& spec) {
  hw::SimConfig cfg;
  cfg.seed = spec.seed;
  cfg.faults = spec.faults;
  hw::Simulator sim(quad_scene(), cfg, spec.start.x(), spec.start.y(), spec.start_heading);
  // Start as a mission would: position from the first fix (where the canyon gives none,
  // the pose where the robot was put down, known to 0.5 m), heading from the compass.
  auto fix = sim.gps().read();
  if (!fix) fix = hw::GpsFix{.x = spec.start.x(), .y = spec.start.y(), .z = 0, .sigma = 0.5};
  const auto compass = sim.compass().read();
  const double hs2 = compass.sigma * compass.sigma + spec.filter.compass_bias_sigma * spec.filter.compass_bias_sigma;
  PoseFilter filter(spec.filter, {fix->x, fix->y, compass.heading},
                    Eigen::Vector3d(fix->sigma * fix->sigma, fix->sigma * fix->sigma, hs2).asDiagonal(), sim.time());
  TourRun run;
  double next = sim.time() + spec.period;
  auto odometry = [&] {
    const hw::OdometryReading o = sim.odometry().read();
    filter.add_odometry({o.x, o.y, o.heading, o.time});
    return PlanarPose{o.x, o.y, o.heading};
  };
  auto epoch = [&](const PlanarPose& odo) {
    TourSample s;
    s.time = sim.time();
    if (auto f = sim.gps().read()) {
      GpsMeasurement m{f->x, f->y, f->sigma, f->time};
      if (spec.tamper) spec.tamper(s.time, m);
      filter.update_gps(m);
      s.gps = true;
      s.fix = m;
    }
    if (spec.compass) {
      const hw::CompassReading c = sim.compass().read();
      filter.update_compass({c.heading, c.sigma, c.time});
    }
    if (spec.at_epoch) spec.at_epoch(sim, filter);
    s.truth = true_planar(sim);
    s.fused = filter.estimate();
    s.odometry = odo;
    run.samples.push_back(s);
  };
  odometry();
  hw::FollowOptions opt;
  opt.speed = spec.speed;
  opt.on_progress = [&](double, double) {
    const PlanarPose odo = odometry();
    if (sim.time() >= next) {
      epoch(odo);
      next += spec.period;
    }
    return true;
  };
  for (std::size_t i = 0; i < spec.path.size(); ++i) {
    const PlanarPose here = true_planar(sim);
    const auto res = sim.follow({Point2(here.x, here.y), spec.path[i]}, opt);
    run.distance += res.distance;
    if (res.status != hw::FollowStatus::arrived) {
      throw std::runtime_error("drive_tour: leg " + std::to_string(i) + ": " + res.reason);
    }
  }
  epoch(odometry());
  run.final = filter.estimate();
  return run;
}

/// The simulator caps a slip at one control step's travel (speed * control_dt), so its
/// loss is min(step, slip_max U), U uniform; the filter models a loss uniform on
/// [0, slip_max]. The slip_max with the same mean square: sqrt(3 E[min(a, m U)^2]).
inline double effective_slip_max(const hw::OdometryModel& m, double speed, double control_dt) {
  const double a = speed * control_dt, s = m.slip_max;
  if (s <= a) return s;
  const double mean_square = a * a * a / (3 * s) + a * a * (1 - a / s);
  return std::sqrt(3 * mean_square);
}

inline double position_error(const PlanarPose& a, const PlanarPose& b) { return std::hypot(a.x - b.x, a.y - b.y); }

}  // namespace vantage::localization::test
