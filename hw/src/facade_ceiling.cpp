// The facade coverage ceiling (facade_ceiling.hpp): grids of usable scanner positions,
// halved until converged, and per patch a search for one clear line of sight.
#include "vantage/hw/facade_ceiling.hpp"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "vantage/engine/error.hpp"

namespace vantage::hw {

void CeilingConfig::validate() const {
  auto fail = [](const char* field, const char* why) { throw bad_input(std::string("ceiling: ") + field + " " + why); };
  if (!(spacing >= 0.05 && spacing <= 100)) fail("spacing", "must be in [0.05, 100] m");
  if (!(converged >= 0 && converged <= 1)) fail("converged", "must be in [0, 1]");
  if (max_halvings < 0 || max_halvings > 6) fail("max_halvings", "must be in [0, 6]");
  if (!(scanner_height >= 0 && scanner_height <= 100)) fail("scanner_height", "must be in [0, 100] m");
  if (!(body_height >= 0 && body_height <= 10)) fail("body_height", "must be in [0, 10] m");
  if (!(body_radius >= 0 && body_radius <= 10)) fail("body_radius", "must be in [0, 10] m");
  if (!(sample_offset >= 0 && sample_offset <= 1)) fail("sample_offset", "must be in [0, 1] m");
}

namespace {

constexpr double kBucket = 8.0;  // metres: positions are looked up by buckets of this size

/// The usable positions of one level, bucketed on a fixed grid.
struct Buckets {
  Eigen::Vector2d origin{0, 0};
  std::int64_t nx = 0, ny = 0;
  std::vector<std::vector<std::uint32_t>> cells;  // indices into Search::positions

  std::int64_t index(double v, double o) const { return static_cast<std::int64_t>(std::floor((v - o) / kBucket)); }
};

struct Search {
  const Scene& scene;
  const ScanSettings& scan;
  const CeilingConfig& cfg;
  std::vector<Eigen::Vector3f> positions;  // scanner origins of every level
  std::vector<std::pair<int, int>> rings;  // bucket offsets within range, nearest first
  double min_r2 = 0, max_r2 = 0, sin_lo = 0, sin_hi = 0, cos_graze = 0;

  Search(const Scene& s, const ScanSettings& sc, const CeilingConfig& c) : scene(s), scan(sc), cfg(c) {
    min_r2 = sc.min_range * sc.min_range;
    max_r2 = sc.max_range * sc.max_range;
    sin_lo = std::sin(sc.v_min);
    sin_hi = std::sin(sc.v_max);
    cos_graze = std::cos(sc.max_grazing);
    const int reach = static_cast<int>(std::ceil(sc.max_range / kBucket)) + 1;
    for (int di = -reach; di <= reach; ++di)
      for (int dj = -reach; dj <= reach; ++dj)
        if (std::hypot(std::max(std::abs(di) - 1, 0), std::max(std::abs(dj) - 1, 0)) * kBucket <= sc.max_range)
          rings.emplace_back(di, dj);  // some point of the bucket may lie within range
    std::stable_sort(rings.begin(), rings.end(),
                     [](const auto& a, const auto& b) { return a.first * a.first + a.second * a.second <
                                                                b.first * b.first + b.second * b.second; });
  }

  /// Nothing of the scene within the body radius at body height (8 directions).
  bool body_free(double x, double y, double ground) const {
    if (cfg.body_radius <= 0) return true;
    for (int k = 0; k < 8; ++k) {
      Ray r;
      r.origin = Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), static_cast<float>(ground + cfg.body_height));
      const double a = k * M_PI / 4;
      r.direction = Eigen::Vector3f(static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a)), 0);
      r.tfar = static_cast<float>(cfg.body_radius);
      if (scene.occluded(r)) return false;
    }
    return true;
  }

  /// Whether the scanner at positions[i] captures the point c on a wall of normal n.
  bool sees(std::uint32_t i, const Eigen::Vector3f& c, const Eigen::Vector3f& n, std::uint64_t& rays) const {
    const Eigen::Vector3f& o = positions[i];
    const Eigen::Vector3f d = c - o;
    const double r2 = d.squaredNorm();
    if (r2 < min_r2 || r2 > max_r2 || r2 <= 0) return false;
    const double r = std::sqrt(r2);
    const double up = d.z() / r;
    if (up < sin_lo || up > sin_hi) return false;
    if (-d.dot(n) / r < cos_graze) return false;
    Ray ray;
    ray.origin = o;
    ray.direction = d;
    ray.tfar = 1.0f;
    ++rays;
    return !scene.occluded(ray);
  }

  /// Any position of `b` that sees c; `hint` (a position that saw a neighbouring patch)
  /// first, and it is set to the one found.
  bool any_sees(const Buckets& b, const Eigen::Vector3f& c, const Eigen::Vector3f& n, std::uint32_t& hint,
                std::uint64_t& rays) const {
    if (hint < positions.size() && sees(hint, c, n, rays)) return true;
    const std::int64_t bi = b.index(c.x(), b.origin.x()), bj = b.index(c.y(), b.origin.y());
    for (const auto& [di, dj] : rings) {
      const std::int64_t i = bi + di, j = bj + dj;
      if (i < 0 || j < 0 || i >= b.nx || j >= b.ny) continue;
      // A bucket wholly behind the wall sees nothing of it.
      const double x0 = b.origin.x() + i * kBucket, y0 = b.origin.y() + j * kBucket;
      const double front = std::max(n.x() * (x0 - c.x()), n.x() * (x0 + kBucket - c.x())) +
                           std::max(n.y() * (y0 - c.y()), n.y() * (y0 + kBucket - c.y()));
      if (front <= 0) continue;
      for (std::uint32_t p : b.cells[static_cast<std::size_t>(j * b.nx + i)])
        if (p != hint && sees(p, c, n, rays)) {
          hint = p;
          return true;
        }
    }
    return false;
  }
};

}  // namespace

CeilingResult facade_ceiling(const Scene& scene, const std::vector<FacadePatch>& patches, const Eigen::AlignedBox2d& bounds,
                             const std::function<bool(double, double)>& reachable, const ScanSettings& scan,
                             const CeilingConfig& config) {
  const auto t0 = std::chrono::steady_clock::now();
  config.validate();
  scan.validate();
  if (bounds.isEmpty() || !bounds.min().allFinite() || !bounds.max().allFinite())
    throw bad_input("ceiling: the area of scanner positions is empty");
  CeilingResult res;
  res.capturable.assign(patches.size(), 0);
  for (const FacadePatch& p : patches) res.facade_area += p.area;
  Search search(scene, scan, config);
  const double span = std::max(bounds.sizes().x(), bounds.sizes().y());
  double spacing = config.spacing;
  for (int level = 0; level <= config.max_halvings; ++level, spacing /= 2) {
    const auto tl = std::chrono::steady_clock::now();
    // The grid's points not on the level before (all of them on level 0), usable ones kept.
    const std::int64_t n = static_cast<std::int64_t>(std::floor(span / spacing)) + 1;
    if (n > 20000) throw bad_input("ceiling: the area is too large for a grid of " + std::to_string(spacing) + " m");
    const std::size_t first = search.positions.size();
    std::vector<std::vector<Eigen::Vector3f>> rows(static_cast<std::size_t>(n));
    tbb::parallel_for(std::int64_t{0}, n, [&](std::int64_t j) {
      const double y = bounds.min().y() + j * spacing;
      if (y > bounds.max().y()) return;
      for (std::int64_t i = 0; i < n; ++i) {
        const double x = bounds.min().x() + i * spacing;
        if (x > bounds.max().x()) break;
        if (level > 0 && i % 2 == 0 && j % 2 == 0) continue;  // a position of the coarser grid
        if (!reachable(x, y)) continue;
        const double g = scene.ground_height(x, y);
        if (!search.body_free(x, y, g)) continue;
        rows[static_cast<std::size_t>(j)].emplace_back(static_cast<float>(x), static_cast<float>(y),
                                                      static_cast<float>(g + config.scanner_height));
      }
    });
    for (const auto& r : rows) search.positions.insert(search.positions.end(), r.begin(), r.end());
    Buckets b;
    b.origin = bounds.min();
    b.nx = static_cast<std::int64_t>(std::floor(bounds.sizes().x() / kBucket)) + 1;
    b.ny = static_cast<std::int64_t>(std::floor(bounds.sizes().y() / kBucket)) + 1;
    b.cells.resize(static_cast<std::size_t>(b.nx * b.ny));
    for (std::size_t k = first; k < search.positions.size(); ++k) {
      const auto& p = search.positions[k];
      const std::int64_t i = std::clamp<std::int64_t>(b.index(p.x(), b.origin.x()), 0, b.nx - 1);
      const std::int64_t j = std::clamp<std::int64_t>(b.index(p.y(), b.origin.y()), 0, b.ny - 1);
      b.cells[static_cast<std::size_t>(j * b.nx + i)].push_back(static_cast<std::uint32_t>(k));
    }
    // Patches not yet capturable against the new positions; neighbours (consecutive
    // patches of a facet) share a hint.
    tbb::combinable<std::uint64_t> rays([] { return std::uint64_t{0}; });
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, patches.size(), 256), [&](const auto& r) {
      std::uint32_t hint = ~std::uint32_t{0};
      std::uint64_t& count = rays.local();
      for (std::size_t k = r.begin(); k < r.end(); ++k) {
        if (res.capturable[k]) continue;
        const FacadePatch& p = patches[k];
        const Eigen::Vector3f c = p.centre + p.normal * static_cast<float>(config.sample_offset);
        if (search.any_sees(b, c, p.normal, hint, count)) res.capturable[k] = 1;
      }
    });
    const double before = res.ceiling;
    res.capturable_area = 0;
    for (std::size_t k = 0; k < patches.size(); ++k)
      if (res.capturable[k]) res.capturable_area += patches[k].area;
    res.ceiling = res.facade_area > 0 ? res.capturable_area / res.facade_area : 0;
    res.levels.push_back({spacing, search.positions.size(), res.ceiling, rays.combine(std::plus<>()),
                          std::chrono::duration<double>(std::chrono::steady_clock::now() - tl).count()});
    if (level > 0 && res.ceiling - before < config.converged) {
      res.converged = true;
      break;
    }
  }
  res.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace vantage::hw
