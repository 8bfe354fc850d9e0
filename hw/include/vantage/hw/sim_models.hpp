#pragma once
// The simulator's sensor models (every one a Config with defaults and validate()) and
// the functions that evaluate them against a Scene. Simulator (simulator.hpp) calls
// them at the robot's true pose; tests and the CLI call them directly. All are
// deterministic for their seed, whatever the thread count, and thread-safe.
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "vantage/hw/scene.hpp"
#include "vantage/hw/sensors.hpp"

namespace vantage::hw {

/// Wheel odometry error (per run, a scale error and a heading drift rate are drawn once;
/// per metre, white noise and random slips). Units: fractions, radians, metres.
struct OdometryModel {
  double scale_sigma = 0.01;          ///< sigma of the distance scale error (1 %)
  double drift_sigma = 0.001;         ///< sigma of the heading drift rate, rad per metre
  double distance_noise = 0.005;      ///< white distance noise, metres per sqrt(metre)
  double heading_noise = 0.001;       ///< white heading noise, radians per sqrt(metre)
  double slip_rate = 0.01;            ///< slip events per metre driven
  double slip_max = 0.3;              ///< a slip loses up to this many metres of true motion
  void validate() const;
};

/// Differential GPS. A satellite counts when the ray from the antenna towards it is free.
struct GpsModel {
  int satellites = 12;                  ///< satellites above the mask (seeded directions)
  double elevation_mask = 0.17453292519943295;  ///< 10 deg: below it none count
  int min_satellites = 5;               ///< fewer visible: no fix
  double sigma = 0.02;                  ///< horizontal noise with the whole sky, metres
  double antenna_height = 1.5;          ///< above the ground, metres
  void validate() const;
};

/// Digital compass: white noise plus a bias (steel frames) near buildings, decaying
/// exponentially with the distance to the nearest facade (found by 16 horizontal rays).
struct CompassModel {
  double sigma = 0.017453292519943295;       ///< 1 deg
  double bias_near = 0.17453292519943295;    ///< 10 deg at a facade
  double bias_distance = 5.0;                ///< e-folding distance, metres
  void validate() const;
};

/// WiFi (seed 4.2.4): RSSI = P(1 m) - 10 n log10(d) - walls * wall_loss + N(0, shadowing).
struct WifiModel {
  double exponent = 2.5;     ///< path-loss exponent n
  double wall_loss = 6.0;    ///< dB per surface crossed
  double shadowing = 4.0;    ///< dB sigma, log-normal shadowing
  double floor_dbm = -100;   ///< not detected below
  double antenna_height = 1.0;
  void validate() const;
};

/// Omnidirectional colour camera (seed 4.2.4, Fig. 11) rendered as a cylindrical panorama.
struct CameraModel {
  int width = 720, height = 180;
  double v_min = -0.5235987755982988, v_max = 0.7853981633974483;  ///< -30 to +45 deg
  double time_of_day = 12;  ///< hours, 0-24: sets the sun's elevation and azimuth
  double overcast = 0;      ///< 0 clear sky and shadows, 1 flat grey light
  double mount_height = 1.6;
  void validate() const;
};

/// Fault injection: `scanner-fail=P` fails each scan with probability P (DeviceError
/// hardware), `scanner-timeout=P` likewise with a timeout, `gps-off=A:B[;C:D]` gives no
/// fix in those robot-time windows (seconds), `gps-off=all` never a fix.
struct FaultModel {
  double scanner_fail_probability = 0;
  double scanner_timeout_probability = 0;
  std::vector<std::pair<double, double>> gps_off;
  void validate() const;
  bool gps_off_at(double t) const;
};
/// Parses "scanner-fail=0.1,gps-off=10:20;30:40"; BadInput naming the bad item.
FaultModel parse_faults(const std::string& spec);

/// One scan from the pose T_world_scan: the spherical ray grid of `settings`, cast in
/// parallel (tbb::parallel_for in the calling arena). Points come back in the scanner
/// frame, ordered column by column (azimuth), with per-point timestamps over the sweep.
/// Noise for ray i comes from hash(seed, i), so results do not depend on threads.
ScanResult simulate_scan(const Scene& scene, const Pose& T_world_scan,
                         const ScanSettings& settings, std::uint64_t seed);

/// Directions (unit, world frame) of the constellation for this seed, above the mask.
std::vector<Eigen::Vector3d> satellite_directions(const GpsModel& model, std::uint64_t seed);
/// Satellites with a free line of sight from `antenna`.
int visible_satellites(const Scene& scene, const Eigen::Vector3d& antenna,
                       const std::vector<Eigen::Vector3d>& directions);
/// A fix (noise of reading number `reading`) or none; the constellation comes from `seed`.
std::optional<GpsFix> simulate_gps(const Scene& scene, const Eigen::Vector3d& antenna,
                                   const GpsModel& model, std::uint64_t seed,
                                   std::uint64_t reading, double time);

/// Compass bias (radians) at a position: its sign is fixed by the nearest object.
double compass_bias(const Scene& scene, const Eigen::Vector3d& position, const CompassModel& model);

std::vector<WifiObservation> simulate_wifi(const Scene& scene, const Eigen::Vector3d& position,
                                           const WifiModel& model, std::uint64_t seed);

/// Panorama from T_world_camera (camera x = column 0 direction reversed, see OmniCamera).
RgbImage render_panorama(const Scene& scene, const Pose& T_world_camera, const CameraModel& model);
/// Writes an RGB PNG atomically (temp + rename); BadInput naming the path on failure.
void write_png(const std::string& path, const RgbImage& image);

}  // namespace vantage::hw
