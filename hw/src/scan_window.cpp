// crop_to_window (sensors.hpp): a full scan cut to the window a scan's settings ask for.
#include <algorithm>
#include <cmath>

#include "vantage/hw/sensors.hpp"

namespace vantage::hw {

ScanResult crop_to_window(ScanResult full, const ScanSettings& w) {
  w.validate();
  // Half a step of slack at each edge, so that a ray on it is in or out as the window's
  // grid has it: rows from v_min to v_max, columns from -h_fov/2 up to h_fov/2 exclusive.
  const double el_lo = w.v_min - 0.5 * w.v_resolution, el_hi = w.v_max + 0.5 * w.v_resolution;
  const double az_lo = -w.h_fov / 2 - 0.5 * w.h_resolution, az_hi = w.h_fov / 2 - 0.5 * w.h_resolution;
  const bool all_round = w.h_fov >= 2 * M_PI - 1e-9;
  PointCloud& c = full.cloud;
  const bool time = c.has_time(), normals = c.has_normals();
  const bool intensity = c.has_intensity() && w.intensity;
  std::uint64_t in_window = 0, beyond_range = 0;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double x = c.x[i], y = c.y[i], z = c.z[i];
    const double r = std::sqrt(x * x + y * y + z * z);
    if (!(r > 0)) continue;
    const double el = std::asin(std::clamp(z / r, -1.0, 1.0));
    if (el < el_lo || el > el_hi) continue;
    if (!all_round) {
      const double az = std::atan2(y, x);
      if (az < az_lo || az >= az_hi) continue;
    }
    ++in_window;
    if (r < w.min_range || r > w.max_range) {
      ++beyond_range;
      continue;
    }
    c.x[kept] = c.x[i], c.y[kept] = c.y[i], c.z[kept] = c.z[i];
    if (intensity) c.intensity[kept] = c.intensity[i];
    if (normals) c.nx[kept] = c.nx[i], c.ny[kept] = c.ny[i], c.nz[kept] = c.nz[i];
    if (time) c.time[kept] = c.time[i];
    if (i < full.timestamp.size()) full.timestamp[kept] = full.timestamp[i];
    ++kept;
  }
  c.x.resize(kept), c.y.resize(kept), c.z.resize(kept);
  if (intensity) c.intensity.resize(kept); else c.intensity.clear();
  if (normals) c.nx.resize(kept), c.ny.resize(kept), c.nz.resize(kept);
  if (time) c.time.resize(kept);
  full.timestamp.resize(std::min(full.timestamp.size(), kept));
  // A ray that saw nothing has no angle to place it in or out of the window: only the
  // returns within its angles are counted.
  full.rays = in_window;
  full.no_return = beyond_range;
  full.grazing_dropped = 0;
  return full;
}

}  // namespace vantage::hw
