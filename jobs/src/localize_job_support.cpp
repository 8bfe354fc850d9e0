// Shared pieces of the localization jobs: regions, free space, seeded poses, captures.
#include "localize_job_support.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "vantage/engine/error.hpp"
#include "vantage/localization/localization_db.hpp"

namespace vantage::jobs::localize_detail {

std::uint64_t stream(std::uint64_t seed, std::uint64_t tag, std::uint64_t k) {
  const auto mix = [](std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  return mix(mix(seed ^ mix(tag)) ^ k);
}

namespace {

bool in_ring(const Ring2& ring, const Point2& p) {
  bool in = false;
  for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    const Point2 &a = ring[i], &b = ring[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

double ring_distance(const Ring2& ring, const Point2& p) {
  double best = 1e300;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const Point2& a = ring[i];
    const Point2 ab = ring[(i + 1) % ring.size()] - a;
    const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
    best = std::min(best, (a + t * ab - p).norm());
  }
  return best;
}

}  // namespace

bool in_polygon(const Polygon2& polygon, const Point2& p) {
  if (polygon.outer.size() < 3 || !in_ring(polygon.outer, p)) return false;
  for (const Ring2& h : polygon.holes)
    if (h.size() >= 3 && in_ring(h, p)) return false;
  return true;
}

SiteRegions::SiteRegions(const SiteMap& map) {
  std::set<std::string> seen;
  for (const MapFeature* f : map.of_kind(FeatureKind::region)) {
    std::string name = !f->name.empty() ? f->name : !f->id.empty() ? f->id : "region-" + std::to_string(f->source_index);
    if (!seen.insert(name).second)
      throw bad_input("two regions are named '" + name + "'",
                      {.file = map.source_path, .feature = f->source_index, .feature_id = f->id});
    names.push_back(std::move(name));
    polygons.push_back(f->polygon);
  }
  if (names.empty())
    throw bad_input("the site map has no regions (features with kind 'region') for topological localization",
                    {.file = map.source_path});
  free = free_space(map);
  lo = Point2(1e300, 1e300);
  hi = -lo;
  for (const Polygon2& p : free)
    for (const Point2& v : p.outer) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
  if (free.empty()) throw bad_input("the site map has no free space", {.file = map.source_path});
}

int SiteRegions::region_at(const Point2& p) const {
  for (std::size_t r = 0; r < polygons.size(); ++r)
    if (in_polygon(polygons[r], p)) return static_cast<int>(r);
  return -1;
}

bool SiteRegions::is_free(const Point2& p, double clearance) const {
  for (const Polygon2& f : free) {
    if (!in_polygon(f, p)) continue;
    if (ring_distance(f.outer, p) < clearance) return false;
    for (const Ring2& h : f.holes)
      if (ring_distance(h, p) < clearance) return false;
    return true;
  }
  return false;
}

bool scene_clear(const hw::Scene& scene, const Point2& p) {
  const double g = scene.ground_height(p.x(), p.y());
  for (double z : {0.3, 1.0, 1.6}) {
    for (int k = 0; k < 8; ++k) {
      hw::Ray ray;
      ray.origin = Eigen::Vector3f(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(g + z));
      ray.direction = Eigen::Vector3f(static_cast<float>(std::cos(k * M_PI / 4)), static_cast<float>(std::sin(k * M_PI / 4)), 0);
      ray.tfar = 0.6f;
      if (scene.occluded(ray)) return false;
    }
  }
  return true;
}

std::vector<SitePose> grid_poses(const SiteRegions& regions, const hw::Scene& scene, double spacing, double clearance,
                                 std::uint64_t seed) {
  std::vector<SitePose> out;
  const int nx = static_cast<int>(std::ceil((regions.hi.x() - regions.lo.x()) / spacing));
  const int ny = static_cast<int>(std::ceil((regions.hi.y() - regions.lo.y()) / spacing));
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      // Each cell has its own stream, so the grid does not depend on visiting order.
      std::mt19937_64 rng(stream(seed, 11, static_cast<std::uint64_t>(j) * 100003u + static_cast<std::uint64_t>(i)));
      std::uniform_real_distribution<double> u(0, 1);
      // Jitter within the middle 80 % of the cell keeps references spread evenly.
      const Point2 p = regions.lo + Point2((i + 0.1 + 0.8 * u(rng)) * spacing, (j + 0.1 + 0.8 * u(rng)) * spacing);
      const double heading = 2 * M_PI * u(rng);
      const int r = regions.region_at(p);
      if (r < 0 || !regions.is_free(p, clearance) || !scene_clear(scene, p)) continue;
      out.push_back({p, heading, r});
    }
  }
  return out;
}

std::vector<SitePose> region_poses(const SiteRegions& regions, const hw::Scene& scene, int per_region,
                                   double clearance, std::uint64_t seed) {
  std::vector<SitePose> out;
  for (std::size_t r = 0; r < regions.polygons.size(); ++r) {
    Point2 lo(1e300, 1e300), hi = -lo;
    for (const Point2& v : regions.polygons[r].outer) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    std::mt19937_64 rng(stream(seed, 12, r));
    std::uniform_real_distribution<double> ux(lo.x(), hi.x()), uy(lo.y(), hi.y()), uh(0, 2 * M_PI);
    int found = 0;
    for (int tries = 0; found < per_region && tries < 2000 * std::max(per_region, 1); ++tries) {
      const Point2 p(ux(rng), uy(rng));
      const double heading = uh(rng);
      if (regions.region_at(p) != static_cast<int>(r) || !regions.is_free(p, clearance) || !scene_clear(scene, p))
        continue;
      out.push_back({p, heading, static_cast<int>(r)});
      ++found;
    }
  }
  return out;
}

Capture capture(const hw::Scene& scene, const SitePose& pose, const hw::CameraModel& camera, const hw::WifiModel& wifi,
                std::uint64_t wifi_seed) {
  const double g = scene.ground_height(pose.at.x(), pose.at.y());
  Pose T = Pose::Identity();
  T.translation() = Eigen::Vector3d(pose.at.x(), pose.at.y(), g + camera.mount_height);
  T.linear() = Eigen::AngleAxisd(pose.heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Capture c;
  c.image = hw::render_panorama(scene, T, camera).pixels;
  const auto& aps = scene.mesh().access_points;
  c.rssi.assign(aps.size(), static_cast<float>(localization::kMissingRssi));
  const auto heard = hw::simulate_wifi(scene, {pose.at.x(), pose.at.y(), g + wifi.antenna_height}, wifi, wifi_seed);
  for (const hw::WifiObservation& o : heard) {
    for (std::size_t i = 0; i < aps.size(); ++i)
      if (aps[i].id == o.ap_id) c.rssi[i] = static_cast<float>(o.rssi_dbm);
  }
  return c;
}

std::vector<std::string> access_point_ids(const hw::Scene& scene) {
  std::vector<std::string> ids;
  for (const hw::AccessPoint& a : scene.mesh().access_points) ids.push_back(a.id);
  return ids;
}

}  // namespace vantage::jobs::localize_detail
