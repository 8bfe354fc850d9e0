// Simulator: true motion along a path, odometry drift, and the sensor devices.
#include "vantage/hw/simulator.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>

#include "sim_random.hpp"

namespace vantage::hw {

using detail::gaussian;
using detail::uniform;

/// The robot's clock runs on a nanosecond grid: a time is a whole number of nanoseconds,
/// so that one sent as a ROS stamp (seconds and nanoseconds) comes back to the bit and a
/// node over ROS reads the same sensor values as the simulator in process
/// (ros/sim_node.hpp).
static double on_ns_grid(double t) { return static_cast<double>(std::llround(t * 1e9)) / 1e9; }

struct Simulator::Impl {
  std::shared_ptr<const Scene> scene;
  SimConfig cfg;
  double x = 0, y = 0, heading = 0, time = 0;
  // Odometry: its pose, and this run's scale error and drift rate (drawn once).
  OdometryReading odo;
  double scale = 0, drift = 0;
  std::uint64_t odo_steps = 0, scans = 0, gps_reads = 0, compass_reads = 0, wifi_reads = 0;
  std::vector<TruePoseSample> trajectory;
  std::vector<ScanTruth> scan_truth;
  std::unique_ptr<Scanner> scanner_dev;
  std::unique_ptr<Odometry> odometry_dev;
  std::unique_ptr<Gps> gps_dev;
  std::unique_ptr<Compass> compass_dev;
  std::unique_ptr<OmniCamera> camera_dev;
  std::unique_ptr<WifiScanner> wifi_dev;

  Pose robot_pose() const {
    Pose p = Pose::Identity();
    p.translation() = Eigen::Vector3d(x, y, scene->ground_height(x, y));
    p.linear() = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return p;
  }
  Pose scanner_pose() const {
    Pose p = robot_pose();
    p.translation().z() += cfg.scanner_height;
    return p;
  }
  void record() { trajectory.push_back({time, robot_pose()}); }

  // The odometry sees `cmd` metres of wheel travel and a heading change `dtheta`.
  void odometry_step(double cmd, double dtheta) {
    const std::uint64_t k = odo_steps++;
    const double sq = std::sqrt(std::max(cmd, 0.0));
    const double ds = cmd * (1 + scale) + cfg.odometry.distance_noise * sq * gaussian(cfg.seed, detail::odo_step, 2 * k);
    const double dh = dtheta + drift * cmd + cfg.odometry.heading_noise * sq * gaussian(cfg.seed, detail::odo_step, 2 * k + 1);
    const double mid = odo.heading + dh / 2;
    odo.x += ds * std::cos(mid);
    odo.y += ds * std::sin(mid);
    odo.heading += dh;
    odo.distance += ds;
  }

  // Free distance ahead (metres from the robot's centre) before the first obstacle
  // within `reach`; sets `what` and `where` when something is found.
  double free_ahead(double reach, std::uint32_t& what, Point2& where) const {
    const Eigen::Vector2d f(std::cos(heading), std::sin(heading)), l(-f.y(), f.x());
    const double g0 = scene->ground_height(x, y);
    const double slope = (scene->ground_height(x + f.x() * reach, y + f.y() * reach) - g0) / reach;
    double best = reach;
    const double heights[] = {cfg.clearance + 0.05, 0.5 * cfg.body_height, cfg.body_height};
    for (double hz : heights) {
      for (int j = -2; j <= 2; ++j) {
        const Eigen::Vector2d o = Eigen::Vector2d(x, y) + l * (cfg.robot_radius * j / 2.0);
        Ray r;
        r.origin = Eigen::Vector3f(o.x(), o.y(), g0 + hz);
        r.direction = Eigen::Vector3f(f.x(), f.y(), slope).normalized();
        r.tfar = static_cast<float>(reach);
        const Hit h = scene->intersect(r);
        if (!h.hit() || scene->mesh().objects[h.object].kind == "ground") continue;
        const double along = h.t * r.direction.head<2>().norm();
        if (along < best) {
          best = along;
          what = h.object;
          where = o + f * along;
        }
      }
    }
    return best;
  }
};

namespace {

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }
constexpr std::uint32_t kNothing = ~0u;

class SimScanner final : public Scanner {
 public:
  explicit SimScanner(Simulator::Impl& s) : s_(s) {}
  ScanResult scan(const ScanSettings& settings) override {
    settings.validate();
    const std::uint64_t k = s_.scans++;
    if (uniform(s_.cfg.seed, detail::scan_fail, k) <= s_.cfg.faults.scanner_fail_probability) {
      throw DeviceError("scanner", DeviceFault::hardware, "scan " + std::to_string(k) +
                        " failed (injected fault, probability " +
                        std::to_string(s_.cfg.faults.scanner_fail_probability) + ")");
    }
    if (uniform(s_.cfg.seed, detail::scan_fail, k | (1ull << 63)) <= s_.cfg.faults.scanner_timeout_probability) {
      s_.time = on_ns_grid(s_.time + settings.duration);  // the robot waited a whole sweep for nothing
      throw DeviceError("scanner", DeviceFault::timeout, "scan " + std::to_string(k) +
                        " timed out (injected fault, probability " +
                        std::to_string(s_.cfg.faults.scanner_timeout_probability) + ")");
    }
    ScanResult r = simulate_scan(*s_.scene, s_.scanner_pose(), settings,
                                 detail::hash(s_.cfg.seed, detail::scan_noise, k));
    r.start_time = s_.time;
    s_.scan_truth.push_back({s_.time, s_.scanner_pose()});
    s_.time = on_ns_grid(s_.time + settings.duration);
    return r;
  }
  double mount_height() const override { return s_.cfg.scanner_height; }

 private:
  Simulator::Impl& s_;
};

/// The noise of a GPS fix, a compass reading or a WiFi scan is a function of the seed and
/// of the robot time it is taken at (the bits of that time), not of how many were read
/// before: two reads at one moment agree, as a real sensor's would, and a node that
/// publishes readings at its own rate (`vantage sim ros`) gives a reader the same values as
/// reading the simulator in process does.
std::uint64_t noise_index(double time) { return std::bit_cast<std::uint64_t>(time + 0.0); }

class SimOdometry final : public Odometry {
 public:
  explicit SimOdometry(Simulator::Impl& s) : s_(s) {}
  OdometryReading read() override {
    OdometryReading r = s_.odo;
    r.heading = wrap(r.heading);
    r.time = s_.time;
    return r;
  }
  void reset(double x, double y, double heading) override {
    s_.odo = {x, y, heading, 0, s_.time};
  }

 private:
  Simulator::Impl& s_;
};

class SimGps final : public Gps {
 public:
  explicit SimGps(Simulator::Impl& s) : s_(s) {}
  std::optional<GpsFix> read() override {
    ++s_.gps_reads;
    const std::uint64_t k = noise_index(s_.time);
    if (s_.cfg.faults.gps_off_at(s_.time)) return std::nullopt;
    const Eigen::Vector3d antenna(s_.x, s_.y, s_.scene->ground_height(s_.x, s_.y) + s_.cfg.gps.antenna_height);
    return simulate_gps(*s_.scene, antenna, s_.cfg.gps, s_.cfg.seed, k, s_.time);
  }
  double antenna_height() const override { return s_.cfg.gps.antenna_height; }

 private:
  Simulator::Impl& s_;
};

class SimCompass final : public Compass {
 public:
  explicit SimCompass(Simulator::Impl& s) : s_(s) {}
  CompassReading read() override {
    ++s_.compass_reads;
    const std::uint64_t k = noise_index(s_.time);
    const Eigen::Vector3d p(s_.x, s_.y, s_.scene->ground_height(s_.x, s_.y) + 1.0);
    const double bias = compass_bias(*s_.scene, p, s_.cfg.compass);
    const double noise = s_.cfg.compass.sigma * gaussian(s_.cfg.seed, detail::compass_noise, k);
    return {wrap(s_.heading + bias + noise), s_.cfg.compass.sigma, s_.time};
  }

 private:
  Simulator::Impl& s_;
};

class SimCamera final : public OmniCamera {
 public:
  explicit SimCamera(Simulator::Impl& s) : s_(s) {}
  RgbImage capture() override {
    Pose p = s_.robot_pose();
    p.translation().z() += s_.cfg.camera.mount_height;
    return render_panorama(*s_.scene, p, s_.cfg.camera);
  }

 private:
  Simulator::Impl& s_;
};

class SimWifi final : public WifiScanner {
 public:
  explicit SimWifi(Simulator::Impl& s) : s_(s) {}
  std::vector<WifiObservation> scan() override {
    ++s_.wifi_reads;
    const std::uint64_t k = noise_index(s_.time);
    const Eigen::Vector3d p(s_.x, s_.y, s_.scene->ground_height(s_.x, s_.y) + s_.cfg.wifi.antenna_height);
    return simulate_wifi(*s_.scene, p, s_.cfg.wifi, detail::hash(s_.cfg.seed, detail::wifi_noise, k));
  }

 private:
  Simulator::Impl& s_;
};

}  // namespace

Simulator::Simulator(std::shared_ptr<const Scene> scene, SimConfig config, double x, double y,
                     double heading)
    : impl_(std::make_unique<Impl>()) {
  config.validate();
  impl_->scene = std::move(scene);
  impl_->cfg = std::move(config);
  impl_->scanner_dev = std::make_unique<SimScanner>(*impl_);
  impl_->odometry_dev = std::make_unique<SimOdometry>(*impl_);
  impl_->gps_dev = std::make_unique<SimGps>(*impl_);
  impl_->compass_dev = std::make_unique<SimCompass>(*impl_);
  impl_->camera_dev = std::make_unique<SimCamera>(*impl_);
  impl_->wifi_dev = std::make_unique<SimWifi>(*impl_);
  impl_->x = x;
  impl_->y = y;
  impl_->heading = heading;
  impl_->odo = {x, y, heading, 0, 0};
  impl_->scale = impl_->cfg.odometry.scale_sigma * gaussian(impl_->cfg.seed, detail::odo_run, 0);
  impl_->drift = impl_->cfg.odometry.drift_sigma * gaussian(impl_->cfg.seed, detail::odo_run, 1);
  impl_->record();
}

Simulator::~Simulator() = default;

FollowResult Simulator::follow(const std::vector<Point2>& path, const FollowOptions& options) {
  if (path.size() < 2) throw bad_input("follow: a path needs at least 2 points");
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (!path[i].allFinite()) throw bad_input("follow: path point " + std::to_string(i) + " is not finite");
  }
  options.validate();
  stop_requested_ = false;
  Impl& s = *impl_;
  std::vector<Point2> pts{Point2(s.x, s.y)};
  for (const Point2& p : path) {
    if ((p - pts.back()).norm() > 1e-6) pts.push_back(p);
  }
  double total = 0;
  for (std::size_t i = 1; i < pts.size(); ++i) total += (pts[i] - pts[i - 1]).norm();
  FollowResult res;
  const double t0 = s.time, step = options.speed * s.cfg.control_dt;
  for (std::size_t seg = 1; seg < pts.size(); ++seg) {
    const Point2 d = pts[seg] - Point2(s.x, s.y);
    if (d.norm() < 1e-9) continue;
    // Turn in place towards the next vertex (1 rad/s); the odometry sees the turn.
    const double turn = wrap(std::atan2(d.y(), d.x()) - s.heading);
    s.heading = wrap(s.heading + turn);
    s.odometry_step(0, turn);
    s.time = on_ns_grid(s.time + std::abs(turn));
    while (true) {
      if (stop_requested_ || (options.on_progress && !options.on_progress(res.distance, total))) {
        res.status = FollowStatus::stopped;
        res.reason = "stopped on request";
        res.stopped_at = {s.x, s.y};
        res.duration = s.time - t0;
        return res;
      }
      const double left = (pts[seg] - Point2(s.x, s.y)).norm();
      if (left < 1e-9) break;
      const double want = std::min(step, left);
      std::uint32_t obj = kNothing;
      Point2 where(0, 0);
      const double reach = s.cfg.robot_radius + s.cfg.safety + want;
      const double free = s.free_ahead(reach, obj, where) - s.cfg.robot_radius - s.cfg.safety;
      const double go = std::clamp(free, 0.0, want);
      // A slip loses true motion the wheels (and so the odometry) still count.
      double lost = 0;
      const std::uint64_t k = s.odo_steps;
      if (uniform(s.cfg.seed, detail::odo_step, (k << 1) | (1ull << 62)) < s.cfg.odometry.slip_rate * go) {
        lost = std::min(go, s.cfg.odometry.slip_max * uniform(s.cfg.seed, detail::odo_step, k | (1ull << 63)));
      }
      s.odometry_step(go, 0);
      s.x += std::cos(s.heading) * (go - lost);
      s.y += std::sin(s.heading) * (go - lost);
      res.distance += go - lost;
      s.time = on_ns_grid(s.time + go / options.speed);
      s.record();
      if (obj != kNothing && free < want) {
        res.status = FollowStatus::blocked;
        res.stopped_at = {s.x, s.y};
        res.obstacle_at = where;
        res.obstacle = s.scene->mesh().objects[obj].label();
        char buf[160];
        std::snprintf(buf, sizeof buf, " ahead at (%.2f, %.2f), %.2f m from the robot's centre",
                      where.x(), where.y(), (where - res.stopped_at).norm());
        res.reason = "blocked by " + res.obstacle + buf;
        res.duration = s.time - t0;
        return res;
      }
    }
  }
  res.status = FollowStatus::arrived;
  res.stopped_at = {s.x, s.y};
  res.duration = s.time - t0;
  return res;
}

double Simulator::time() const { return impl_->time; }
Scanner& Simulator::scanner() { return *impl_->scanner_dev; }
Odometry& Simulator::odometry() { return *impl_->odometry_dev; }
Gps& Simulator::gps() { return *impl_->gps_dev; }
Compass& Simulator::compass() { return *impl_->compass_dev; }
OmniCamera& Simulator::camera() { return *impl_->camera_dev; }
WifiScanner& Simulator::wifi() { return *impl_->wifi_dev; }
Pose Simulator::true_pose() const { return impl_->robot_pose(); }
Pose Simulator::true_scanner_pose() const { return impl_->scanner_pose(); }
const std::vector<TruePoseSample>& Simulator::trajectory() const { return impl_->trajectory; }
const std::vector<ScanTruth>& Simulator::scan_truth() const { return impl_->scan_truth; }
const Scene& Simulator::scene() const { return *impl_->scene; }
const SimConfig& Simulator::config() const { return impl_->cfg; }

void Simulator::teleport(double x, double y, double heading) {
  impl_->x = x;
  impl_->y = y;
  impl_->heading = heading;
  impl_->record();
}

SimState Simulator::state() const {
  const Impl& s = *impl_;
  return {s.x, s.y, s.heading, s.time, s.odo, s.odo_steps, s.scans, s.gps_reads,
          s.compass_reads, s.wifi_reads, s.scan_truth};
}

void Simulator::restore(const SimState& st) {
  Impl& s = *impl_;
  s.x = st.x;
  s.y = st.y;
  s.heading = st.heading;
  s.time = st.time;
  s.odo = st.odometry;
  s.odo_steps = st.odo_steps;
  s.scans = st.scans;
  s.gps_reads = st.gps_reads;
  s.compass_reads = st.compass_reads;
  s.wifi_reads = st.wifi_reads;
  s.scan_truth = st.scan_truth;
  s.record();
}

void Simulator::set_faults(const FaultModel& faults) {
  faults.validate();
  impl_->cfg.faults = faults;
}

}  // namespace vantage::hw
