#pragma once
// The robot's sensors as interfaces (seed sections 3, 4.2.4, 4.3): a 360-degree laser
// scanner, wheel odometry, differential GPS, a digital compass, an omnidirectional
// colour camera and WiFi. The simulator (simulator.hpp) implements every one; a driver
// for a real robot implements the same classes in a file of its own and nothing else
// changes.
//
// Frames: the world frame is the site map's local frame (x east, y north, z up,
// metres). The robot frame has x forward, z up; its heading is the angle from world x
// to robot x, counter-clockwise, radians. The scanner frame is the robot frame moved
// up by the scanner's mounting height.
//
// Failure: every device call may fail. A call that fails throws DeviceError (a
// vantage::Error of kind Runtime, so the CLI exits 1) saying which device and why;
// "no GPS fix" is not a failure but an empty optional. Thread-safety: a device object
// is used by one thread at a time (the engine runs at most one `device` job).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vantage/engine/error.hpp"
#include "vantage/storage/point_cloud.hpp"
#include "vantage/storage/pose.hpp"

namespace vantage::hw {

enum class DeviceFault { timeout, hardware, not_ready };
const char* to_string(DeviceFault fault) noexcept;

/// A device call failed. what() reads "scanner: timeout: <detail>".
class DeviceError : public Error {
 public:
  DeviceError(std::string device, DeviceFault fault, const std::string& detail);
  const std::string& device() const noexcept { return device_; }
  DeviceFault fault() const noexcept { return fault_; }

 private:
  std::string device_;
  DeviceFault fault_;
};

// ---- laser scanner ----------------------------------------------------------------

/// One scan's acquisition settings. Angles in radians. The grid is spherical: columns
/// in azimuth (about scanner z, 0 = scanner x), rows in elevation (0 = horizontal).
struct ScanSettings {
  double h_fov = 2 * 3.14159265358979323846;  ///< horizontal field of view (360 deg)
  double v_min = -0.7853981633974483;         ///< lowest elevation (-45 deg)
  double v_max = 1.0471975511965976;          ///< highest elevation (+60 deg)
  double h_resolution = 0.0034906585039886592;  ///< column step (0.2 deg)
  double v_resolution = 0.0034906585039886592;  ///< row step (0.2 deg)
  double min_range = 0.5;                     ///< metres; nearer returns are dropped
  double max_range = 100.0;                   ///< metres
  double range_noise = 0.005;                 ///< Gaussian sigma of the range, metres
  double max_grazing = 1.2217304763960306;    ///< no return beyond 70 deg from normal
  /// The ground returns far beyond the facades' limit, as a real terrestrial scanner's
  /// does (issue 15: with the ground seen only within 2.7 m, a scan's height was
  /// unobservable): no ground return beyond this angle from its normal (88 deg: out to
  /// about 29 m from a scanner 1 m up, so that scans 40 m apart share ground). Its range
  /// noise grows as 1 / cos of the angle, up to five times range_noise. Set it to
  /// max_grazing for the old behaviour.
  double ground_max_grazing = 1.53588974175501;
  bool intensity = true;                      ///< fill PointCloud::intensity
  double duration = 10.0;                     ///< seconds for one sweep in azimuth

  /// BadInput naming the field that is out of range.
  void validate() const;
  std::size_t columns() const;
  std::size_t rows() const;
};

struct ScanResult {
  PointCloud cloud;               ///< scanner frame, metres
  std::vector<double> timestamp;  ///< seconds since start_time, one per point
  double start_time = 0;          ///< robot clock at the start of the sweep
  std::uint64_t rays = 0;         ///< rays cast (grid size)
  std::uint64_t no_return = 0;    ///< rays with nothing within range
  std::uint64_t grazing_dropped = 0;  ///< hits beyond the maximum grazing angle
};

/// The part of a full scan that a scan with `window`'s settings would have measured: the
/// points within its elevations, its azimuths (h_fov centred on the scanner's x axis) and
/// its range limits, with their timestamps, and no intensity when the window asks for none.
/// A robot whose scanner cannot be given settings is scanned once in full and cropped
/// (RosRobot over a Trigger service); the full scan's angular step stays. `rays` becomes
/// the returns within the window's angles (a ray that saw nothing has no angle to place),
/// `no_return` those of them beyond its range limits.
ScanResult crop_to_window(ScanResult full, const ScanSettings& window);

class Scanner {
 public:
  virtual ~Scanner() = default;
  /// Acquires one scan with the robot standing still. Throws BadInput for bad
  /// settings and DeviceError when the scanner fails.
  virtual ScanResult scan(const ScanSettings& settings) = 0;
  /// Mounting height of the scanner origin above the robot origin, metres.
  virtual double mount_height() const = 0;
};

// ---- odometry, GPS, compass -----------------------------------------------------------

/// Dead-reckoned pose in the odometry frame (starts at the robot's pose when the
/// odometry was reset), drifting with distance.
struct OdometryReading {
  double x = 0, y = 0, heading = 0;  ///< metres, metres, radians
  double distance = 0;               ///< path length measured since reset, metres
  double time = 0;                   ///< robot clock, seconds
};

class Odometry {
 public:
  virtual ~Odometry() = default;
  virtual OdometryReading read() = 0;
  /// Restarts integration at the given pose.
  virtual void reset(double x, double y, double heading) = 0;
};

enum class GpsQuality { standalone, differential };
const char* to_string(GpsQuality q) noexcept;

struct GpsFix {
  double x = 0, y = 0, z = 0;  ///< antenna position in the world frame, metres
  double sigma = 0;            ///< expected horizontal error (1 sigma), metres; vertical: twice it
  int satellites = 0;          ///< satellites used
  GpsQuality quality = GpsQuality::differential;
  double time = 0;
};

class Gps {
 public:
  virtual ~Gps() = default;
  /// The current fix, or nullopt when too few satellites are visible (no fix).
  virtual std::optional<GpsFix> read() = 0;
  /// The antenna's height above the ground under the robot, metres (fixes are of the
  /// antenna: the ground's height is a fix's z less this).
  virtual double antenna_height() const = 0;
};

struct CompassReading {
  double heading = 0;  ///< radians, world frame convention (0 = east, ccw)
  double sigma = 0;    ///< stated accuracy, radians (the bias near steel is not in it)
  double time = 0;
};

class Compass {
 public:
  virtual ~Compass() = default;
  virtual CompassReading read() = 0;
};

// ---- camera and WiFi ---------------------------------------------------------------------

/// 8-bit RGB image, rows top to bottom, pixels interleaved r, g, b.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;
};

/// A panorama: columns span 360 deg of azimuth (column 0 looks along robot -x and
/// azimuth grows to the right, like a view from above), rows elevation top to bottom.
class OmniCamera {
 public:
  virtual ~OmniCamera() = default;
  virtual RgbImage capture() = 0;
};

struct WifiObservation {
  std::string ap_id;
  double rssi_dbm = 0;
};

class WifiScanner {
 public:
  virtual ~WifiScanner() = default;
  /// Access points heard now, strongest first (none below the detection floor).
  virtual std::vector<WifiObservation> scan() = 0;
};

}  // namespace vantage::hw
