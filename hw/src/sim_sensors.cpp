// Models of the simulator's localization sensors (GPS, compass, WiFi), their
// validation, fault injection and the small types of sensors.hpp and robot.hpp.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "sim_random.hpp"
#include "vantage/hw/simulator.hpp"

namespace vantage::hw {

namespace {
void require(bool ok, const std::string& field, const std::string& why) {
  if (!ok) throw bad_input(field + " " + why);
}
}  // namespace

const char* to_string(DeviceFault f) noexcept {
  switch (f) {
    case DeviceFault::timeout: return "timeout";
    case DeviceFault::hardware: return "hardware error";
    case DeviceFault::not_ready: return "not ready";
  }
  return "?";
}

DeviceError::DeviceError(std::string device, DeviceFault fault, const std::string& detail)
    : Error(ErrorKind::Runtime, device + ": " + to_string(fault) + ": " + detail),
      device_(std::move(device)),
      fault_(fault) {}

const char* to_string(GpsQuality q) noexcept {
  return q == GpsQuality::differential ? "differential" : "standalone";
}

const char* to_string(FollowStatus s) noexcept {
  switch (s) {
    case FollowStatus::arrived: return "arrived";
    case FollowStatus::blocked: return "blocked";
    case FollowStatus::stopped: return "stopped";
  }
  return "?";
}

void FollowOptions::validate() const {
  require(speed > 0 && speed <= 10, "follow: speed", "must be in (0, 10] m/s");
}

void OdometryModel::validate() const {
  require(scale_sigma >= 0 && drift_sigma >= 0 && distance_noise >= 0 && heading_noise >= 0,
          "odometry model:", "sigmas must be >= 0");
  require(slip_rate >= 0 && slip_max >= 0, "odometry model: slip_rate/slip_max", "must be >= 0");
}
void GpsModel::validate() const {
  require(satellites > 0 && satellites <= 200, "gps model: satellites", "must be in [1, 200]");
  require(min_satellites >= 1, "gps model: min_satellites", "must be >= 1");
  require(sigma >= 0 && antenna_height >= 0, "gps model: sigma/antenna_height", "must be >= 0");
  require(elevation_mask >= 0 && elevation_mask < M_PI / 2, "gps model: elevation_mask", "must be in [0, 90) deg");
}
void CompassModel::validate() const {
  require(sigma >= 0 && bias_distance > 0, "compass model: sigma/bias_distance", "must be >= 0 / > 0");
}
void WifiModel::validate() const {
  require(exponent > 0 && wall_loss >= 0 && shadowing >= 0, "wifi model:", "exponent > 0, losses >= 0");
}
void CameraModel::validate() const {
  require(width >= 8 && height >= 2 && width <= 16384 && height <= 8192, "camera: width/height",
          "must be in [8, 16384] x [2, 8192] pixels");
  require(v_min < v_max && v_min >= -M_PI / 2 && v_max <= M_PI / 2, "camera: v_min/v_max",
          "must satisfy -90 <= v_min < v_max <= 90 deg");
  require(time_of_day >= 0 && time_of_day <= 24, "--time-of-day", "must be in [0, 24] hours");
  require(overcast >= 0 && overcast <= 1, "--overcast", "must be in [0, 1]");
}
void FaultModel::validate() const {
  require(scanner_fail_probability >= 0 && scanner_fail_probability <= 1, "scanner-fail",
          "must be a probability in [0, 1]");
  require(scanner_timeout_probability >= 0 && scanner_timeout_probability <= 1, "scanner-timeout",
          "must be a probability in [0, 1]");
  for (const auto& [a, b] : gps_off) require(a <= b, "gps-off", "windows must be START:END with START <= END");
}
bool FaultModel::gps_off_at(double t) const {
  return std::any_of(gps_off.begin(), gps_off.end(), [t](const auto& w) { return t >= w.first && t < w.second; });
}

FaultModel parse_faults(const std::string& spec) {
  FaultModel f;
  std::istringstream items(spec);
  std::string item;
  auto number = [&](const std::string& text, const std::string& what) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != text.size() || !std::isfinite(v)) throw bad_input("--inject: " + what + ": '" + text + "' is not a number");
    return v;
  };
  while (std::getline(items, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    const std::string key = item.substr(0, eq), value = eq == std::string::npos ? "" : item.substr(eq + 1);
    if (key == "scanner-fail") {
      f.scanner_fail_probability = number(value, key);
    } else if (key == "scanner-timeout") {
      f.scanner_timeout_probability = number(value, key);
    } else if (key == "gps-off") {
      if (value == "all") {
        f.gps_off.emplace_back(-1e300, 1e300);
        continue;
      }
      std::istringstream ws(value);
      std::string w;
      while (std::getline(ws, w, ';')) {
        const auto colon = w.find(':');
        if (colon == std::string::npos) throw bad_input("--inject: gps-off: '" + w + "' is not START:END (seconds) or 'all'");
        f.gps_off.emplace_back(number(w.substr(0, colon), key), number(w.substr(colon + 1), key));
      }
    } else {
      throw bad_input("--inject: unknown fault '" + key + "' (known: scanner-fail=P, scanner-timeout=P, gps-off=START:END[;...]|all)");
    }
  }
  f.validate();
  return f;
}

void SimConfig::validate() const {
  require(scanner_height >= 0 && robot_radius > 0 && body_height > clearance && safety >= 0,
          "simulator:", "scanner_height >= 0, robot_radius > 0, body_height > clearance, safety >= 0");
  require(control_dt > 0 && control_dt <= 10, "simulator: control_dt", "must be in (0, 10] s");
  require(pose_margin >= 0 && std::isfinite(pose_margin), "simulator: pose_margin", "must be a finite distance >= 0 m");
  odometry.validate();
  gps.validate();
  compass.validate();
  wifi.validate();
  camera.validate();
  faults.validate();
}

std::vector<Eigen::Vector3d> satellite_directions(const GpsModel& m, std::uint64_t seed) {
  std::vector<Eigen::Vector3d> dirs;
  const double s0 = std::sin(m.elevation_mask);
  for (int i = 0; i < m.satellites; ++i) {
    // Uniform over the sky above the mask: sin(elevation) uniform in [sin(mask), 1].
    const double az = 2 * M_PI * detail::uniform(seed, detail::gps_sky, 2 * i);
    const double se = s0 + (1 - s0) * detail::uniform(seed, detail::gps_sky, 2 * i + 1);
    const double ce = std::sqrt(std::max(0.0, 1 - se * se));
    dirs.emplace_back(ce * std::cos(az), ce * std::sin(az), se);
  }
  return dirs;
}

int visible_satellites(const Scene& scene, const Eigen::Vector3d& antenna,
                       const std::vector<Eigen::Vector3d>& dirs) {
  int n = 0;
  for (const Eigen::Vector3d& d : dirs) {
    Ray r;
    r.origin = antenna.cast<float>();
    r.direction = d.cast<float>();
    r.tnear = 0.01f;
    r.tfar = 1e5f;
    n += !scene.occluded(r);
  }
  return n;
}

std::optional<GpsFix> simulate_gps(const Scene& scene, const Eigen::Vector3d& antenna,
                                   const GpsModel& m, std::uint64_t seed, std::uint64_t reading,
                                   double time) {
  const auto dirs = satellite_directions(m, seed);
  const int visible = visible_satellites(scene, antenna, dirs);
  if (visible < m.min_satellites) return std::nullopt;
  // Fewer satellites, worse geometry: sigma grows like 1/sqrt(visible fraction).
  const double sigma = m.sigma * std::sqrt(static_cast<double>(m.satellites) / visible);
  GpsFix f;
  f.x = antenna.x() + sigma * detail::gaussian(seed, detail::gps_noise, 3 * reading);
  f.y = antenna.y() + sigma * detail::gaussian(seed, detail::gps_noise, 3 * reading + 1);
  f.z = antenna.z() + 2 * sigma * detail::gaussian(seed, detail::gps_noise, 3 * reading + 2);
  f.sigma = sigma;
  f.satellites = visible;
  f.quality = GpsQuality::differential;
  f.time = time;
  return f;
}

double compass_bias(const Scene& scene, const Eigen::Vector3d& p, const CompassModel& m) {
  double nearest = 1e300;
  std::uint32_t object = 0;
  for (int i = 0; i < 16; ++i) {
    const double a = 2 * M_PI * i / 16;
    Ray r;
    r.origin = p.cast<float>();
    r.direction = Eigen::Vector3f(std::cos(a), std::sin(a), 0);
    r.tfar = static_cast<float>(6 * m.bias_distance);
    const Hit h = scene.intersect(r);
    if (!h.hit()) continue;
    const Material mat = scene.mesh().objects[h.object].material;
    if (mat != Material::facade && mat != Material::vehicle) continue;  // steel, not wood or stone
    if (h.t < nearest) {
      nearest = h.t;
      object = h.object;
    }
  }
  if (nearest > 1e299) return 0;
  const double sign = (detail::mix(object) & 1) ? 1.0 : -1.0;
  return sign * m.bias_near * std::exp(-nearest / m.bias_distance);
}

std::vector<WifiObservation> simulate_wifi(const Scene& scene, const Eigen::Vector3d& p,
                                           const WifiModel& m, std::uint64_t seed) {
  std::vector<WifiObservation> out;
  const auto& aps = scene.mesh().access_points;
  for (std::size_t i = 0; i < aps.size(); ++i) {
    const double d = std::max(1.0, (aps[i].position - p).norm());
    const int walls = scene.count_crossings(p, aps[i].position);
    const double rssi = aps[i].power_dbm - 10 * m.exponent * std::log10(d) - walls * m.wall_loss +
                        m.shadowing * detail::gaussian(seed, detail::wifi_noise, i);
    if (rssi >= m.floor_dbm) out.push_back({aps[i].id, rssi});
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.rssi_dbm != b.rssi_dbm ? a.rssi_dbm > b.rssi_dbm : a.ap_id < b.ap_id;
  });
  return out;
}

}  // namespace vantage::hw
