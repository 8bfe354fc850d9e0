// simulate_scan: the seed's 360-degree scanner as a spherical grid of Embree rays.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <memory>

#include "sim_random.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/hw/sim_models.hpp"

namespace vantage::hw {

namespace {

void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw bad_input(std::string("scan settings: ") + field + " " + why);
}

// Fraction of the laser returned at normal incidence, by material (intensity model).
float reflectivity(Material m) {
  switch (m) {
    case Material::ground: return 0.35f;
    case Material::facade: return 0.6f;
    case Material::roof: return 0.3f;
    case Material::concrete: return 0.7f;
    case Material::bark: return 0.25f;
    case Material::foliage: return 0.45f;
    case Material::vehicle: return 0.8f;
    case Material::mesh: return 0.5f;
  }
  return 0.5f;
}

enum : std::uint8_t { kPoint, kNone, kGrazing };

}  // namespace

void ScanSettings::validate() const {
  require(h_fov > 0 && h_fov <= 2 * M_PI + 1e-9, "h_fov", "must be in (0, 360] deg");
  require(v_min >= -M_PI / 2 && v_max <= M_PI / 2 && v_min <= v_max, "v_min/v_max",
          "must satisfy -90 <= v_min <= v_max <= 90 deg");
  require(h_resolution > 1e-5 && h_resolution <= h_fov, "h_resolution", "must be in (0, h_fov]");
  require(v_resolution > 1e-5, "v_resolution", "must be > 0");
  require(min_range >= 0 && max_range > min_range, "min_range/max_range",
          "must satisfy 0 <= min_range < max_range");
  require(std::isfinite(max_range), "max_range", "must be finite");
  require(range_noise >= 0, "range_noise", "must be >= 0");
  require(max_grazing > 0 && max_grazing <= M_PI / 2, "max_grazing", "must be in (0, 90] deg");
  require(ground_max_grazing > 0 && ground_max_grazing <= M_PI / 2, "ground_max_grazing", "must be in (0, 90] deg");
  require(duration >= 0, "duration", "must be >= 0");
  require(static_cast<double>(columns()) * rows() <= 2e8, "resolution", "gives more than 2e8 rays");
}

std::size_t ScanSettings::columns() const {
  return std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(h_fov / h_resolution)));
}
std::size_t ScanSettings::rows() const {
  return static_cast<std::size_t>(std::floor((v_max - v_min) / v_resolution + 1e-9)) + 1;
}

ScanResult simulate_scan(const Scene& scene, const Pose& T_world_scan, const ScanSettings& s,
                         std::uint64_t seed) {
  s.validate();
  const std::size_t cols = s.columns(), rows = s.rows(), n = cols * rows;
  // Written for every ray before they are read, so left uninitialised (no 9 MB memset).
  const std::unique_ptr<float[]> range(new float[n]);
  const std::unique_ptr<float[]> inten(new float[s.intensity ? n : 0]);
  const std::unique_ptr<std::uint8_t[]> status(new std::uint8_t[n]);
  const Eigen::Matrix3f R = T_world_scan.rotation().cast<float>();
  const Eigen::Vector3f origin = T_world_scan.translation().cast<float>();
  const float cos_graze = static_cast<float>(std::cos(s.max_grazing));
  const float cos_graze_ground = static_cast<float>(std::cos(s.ground_max_grazing));
  std::vector<std::uint8_t> is_ground(scene.mesh().objects.size());
  for (std::size_t o = 0; o < is_ground.size(); ++o) is_ground[o] = scene.mesh().objects[o].kind == "ground";
  std::vector<float> sin_el(rows), cos_el(rows), sin_az(cols), cos_az(cols);
  for (std::size_t r = 0; r < rows; ++r) {
    const double el = s.v_min + r * s.v_resolution;
    sin_el[r] = static_cast<float>(std::sin(el));
    cos_el[r] = static_cast<float>(std::cos(el));
  }
  for (std::size_t c = 0; c < cols; ++c) {
    const double az = -s.h_fov / 2 + c * s.h_resolution;
    sin_az[c] = static_cast<float>(std::sin(az));
    cos_az[c] = static_cast<float>(std::cos(az));
  }
  // Ray i = column * rows + row; packets of 16 consecutive rays share a column
  // (coherent directions), so a packet never spans more than two columns.
  const std::size_t packets = (n + 15) / 16;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, packets, 32), [&](const auto& br) {
    Ray rays[16];
    Hit hits[16];
    for (std::size_t p = br.begin(); p != br.end(); ++p) {
      const std::size_t first = p * 16;
      const int m = static_cast<int>(std::min<std::size_t>(16, n - first));
      for (int k = 0; k < m; ++k) {
        const std::size_t i = first + k, c = i / rows, r = i % rows;
        const Eigen::Vector3f d(cos_el[r] * cos_az[c], cos_el[r] * sin_az[c], sin_el[r]);
        rays[k].origin = origin;
        rays[k].direction = R * d;
        rays[k].tnear = static_cast<float>(s.min_range);
        rays[k].tfar = static_cast<float>(s.max_range);
      }
      scene.intersect16(rays, hits, m);
      for (int k = 0; k < m; ++k) {
        const std::size_t i = first + k;
        const Hit& h = hits[k];
        if (!h.hit()) {
          status[i] = kNone;
          continue;
        }
        const float cos_inc = -h.normal.dot(rays[k].direction);
        const bool ground = is_ground[h.object];
        if (cos_inc < (ground ? cos_graze_ground : cos_graze)) {
          status[i] = kGrazing;
          continue;
        }
        status[i] = kPoint;
        // Beyond the facades' limit the spot spreads along the ground: the range is that
        // much less certain (a facade's returns keep their noise, as before).
        const double sigma = ground && cos_inc < cos_graze ? s.range_noise * std::min(5.0, cos_graze / double(cos_inc)) : s.range_noise;
        range[i] = h.t + static_cast<float>(sigma * detail::gaussian(seed, detail::scan_noise, i));
        if (s.intensity) {
          inten[i] = reflectivity(scene.mesh().objects[h.object].material) * cos_inc;
        }
      }
    }
  });
  // Compaction in two parallel passes over columns: count, then write at the offsets.
  std::vector<std::size_t> start(cols + 1, 0), none(cols), grazing(cols);
  tbb::parallel_for(std::size_t{0}, cols, [&](std::size_t c) {
    std::size_t p = 0, a = 0, b = 0;
    for (std::size_t r = 0; r < rows; ++r) {
      const std::uint8_t st = status[c * rows + r];
      p += st == kPoint;
      a += st == kNone;
      b += st == kGrazing;
    }
    start[c + 1] = p;
    none[c] = a;
    grazing[c] = b;
  });
  ScanResult out;
  out.rays = n;
  for (std::size_t c = 0; c < cols; ++c) {
    start[c + 1] += start[c];
    out.no_return += none[c];
    out.grazing_dropped += grazing[c];
  }
  const std::size_t points = start[cols];
  PointCloud& cloud = out.cloud;
  cloud.x.resize(points);
  cloud.y.resize(points);
  cloud.z.resize(points);
  if (s.intensity) cloud.intensity.resize(points);
  out.timestamp.resize(points);
  tbb::parallel_for(std::size_t{0}, cols, [&](std::size_t c) {
    std::size_t o = start[c];
    const double t = s.duration * static_cast<double>(c) / static_cast<double>(cols);
    for (std::size_t r = 0; r < rows; ++r) {
      const std::size_t i = c * rows + r;
      if (status[i] != kPoint) continue;
      const float rg = range[i];
      cloud.x[o] = rg * cos_el[r] * cos_az[c];
      cloud.y[o] = rg * cos_el[r] * sin_az[c];
      cloud.z[o] = rg * sin_el[r];
      if (s.intensity) cloud.intensity[o] = inten[i];
      out.timestamp[o] = t;
      ++o;
    }
  });
  return out;
}

}  // namespace vantage::hw
