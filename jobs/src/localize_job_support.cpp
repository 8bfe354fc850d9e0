// Shared pieces of the localization jobs: regions, free space, seeded poses, captures.
#include "localize_job_support.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "vantage/engine/error.hpp"
#include "vantage/localization/localization_db.hpp"

namespace vantage::jobs::localize_detail {

namespace loc = vantage::localization;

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

}  // namespace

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

loc::FingerprintSet fingerprints(const loc::LocalizationDb& db, const std::vector<std::size_t>& rows) {
  loc::FingerprintSet set;
  set.access_points = db.access_points.size();
  for (std::size_t i : rows) {
    const loc::DbSample& s = db.samples[i];
    set.add(s.rssi, s.region, s.x, s.y);
  }
  return set;
}

// 5-fold cross-validation on the references (fold = index mod 5: the grid's
// neighbours fall in other folds, so a held-out reference is about one spacing from
// the nearest one left, as a random query is). Every third reference of a fold is
// scored: enough queries to choose two weights, at a third of the cost.
loc::FusionFit cross_validate_fusion(const loc::LocalizationDb& db, const std::vector<loc::ImageDescriptor>& desc,
                                     const loc::ImageClassifierConfig& image, const loc::WifiMatcherConfig& wifi_config,
                                     const std::function<bool()>& cancelled) {
  constexpr std::size_t kFolds = 5;
  const std::size_t n = db.samples.size();
  const int R = static_cast<int>(db.regions.size());
  std::vector<std::vector<double>> pi(n), pw(n);
  std::vector<int> truth(n, -1);
  for (std::size_t f = 0; f < kFolds; ++f) {
    std::vector<std::size_t> train, test;
    for (std::size_t i = 0; i < n; ++i) {
      if (i % kFolds != f) train.push_back(i);
      else if ((i / kFolds) % 3 == 0) test.push_back(i);
    }
    if (train.empty() || test.empty()) continue;
    std::vector<loc::ImageDescriptor> d;
    std::vector<int> labels;
    for (std::size_t i : train) {
      d.push_back(desc[i]);
      labels.push_back(db.samples[i].region);
    }
    const loc::ImageRegionClassifier images(image, std::move(d), std::move(labels), R);
    loc::WifiMatcher wifi(wifi_config);
    wifi.train(fingerprints(db, train), R);
    tbb::parallel_for(std::size_t{0}, test.size(), [&](std::size_t t) {
      if (cancelled && cancelled()) return;
      const std::size_t i = test[t];
      pi[i] = images.classify(desc[i]).probability;
      pw[i] = wifi.match(db.samples[i].rssi).region_probability;
      truth[i] = db.samples[i].region;
    });
    if (cancelled && cancelled()) return {};
  }
  std::vector<std::vector<double>> si, sw;
  std::vector<int> st;
  for (std::size_t i = 0; i < n; ++i)
    if (truth[i] >= 0) {
      si.push_back(std::move(pi[i]));
      sw.push_back(std::move(pw[i]));
      st.push_back(truth[i]);
    }
  return loc::learn_fusion_weights(si, sw, st);
}


}  // namespace vantage::jobs::localize_detail
