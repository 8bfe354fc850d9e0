#pragma once
// What the localization jobs share (private to jobs/): the site's regions and free
// space, seeded pose sampling, and one capture of the simulated robot's camera and
// WiFi at a pose (hw::render_panorama and hw::simulate_wifi called directly, as
// hw::Simulator does at that pose).
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "vantage/hw/scene.hpp"
#include "vantage/hw/sim_models.hpp"
#include "vantage/hw/site_scene.hpp"
#include "vantage/localization/localization_db.hpp"
#include "vantage/localization/region_fusion.hpp"
#include "vantage/localization/wifi_fingerprint.hpp"
#include "vantage/storage/polygon2.hpp"

namespace vantage::jobs::localize_detail {

/// splitmix64 of (seed, tag, k): independent streams for every pose and sensor.
std::uint64_t stream(std::uint64_t seed, std::uint64_t tag, std::uint64_t k);

/// The site's named regions and its free space.
struct SiteRegions {
  std::vector<std::string> names;      ///< region names (id when unnamed), map order
  std::vector<Polygon2> polygons;
  std::vector<Polygon2> free;          ///< free_space(map)
  Point2 lo{0, 0}, hi{0, 0};           ///< bounding box of the free space
  /// BadInput naming the map when it has no region or two share a name.
  explicit SiteRegions(const SiteMap& map);
  /// First region containing p, or -1.
  int region_at(const Point2& p) const;
  /// In the free space and at least `clearance` metres from its boundary.
  bool is_free(const Point2& p, double clearance) const;
};

/// Nothing of the scene (trees, vehicles, walls the map does not show) within 0.6 m
/// of the robot's body at p.
bool scene_clear(const hw::Scene& scene, const Point2& p);

struct SitePose {
  Point2 at{0, 0};
  double heading = 0;
  int region = -1;
};
/// A jittered square grid of `spacing` over the free space, random headings.
std::vector<SitePose> grid_poses(const SiteRegions& regions, const hw::Scene& scene, double spacing,
                                 double clearance, std::uint64_t seed);
/// `per_region` uniform poses in each region's free space (fewer where a region has
/// too little free space to find them), random headings.
std::vector<SitePose> region_poses(const SiteRegions& regions, const hw::Scene& scene, int per_region,
                                   double clearance, std::uint64_t seed);

struct Capture {
  std::vector<std::uint8_t> image;  ///< camera width * height * 3
  std::vector<float> rssi;          ///< per access point of the scene, dBm; kMissingRssi if not heard
};
Capture capture(const hw::Scene& scene, const SitePose& pose, const hw::CameraModel& camera,
                const hw::WifiModel& wifi, std::uint64_t wifi_seed);

/// Access point ids of the scene, in its order.
std::vector<std::string> access_point_ids(const hw::Scene& scene);

/// The db's fingerprints of `rows` (region and position labels) for a WifiMatcher.
localization::FingerprintSet fingerprints(const localization::LocalizationDb& db, const std::vector<std::size_t>& rows);

/// Fusion weights by 5-fold cross-validation on the references (see the .cpp);
/// `descriptors` are the db's images described with `image.histogram`. Returns a
/// default fit when `cancelled` fires.
localization::FusionFit cross_validate_fusion(const localization::LocalizationDb& db,
                                              const std::vector<localization::ImageDescriptor>& descriptors,
                                              const localization::ImageClassifierConfig& image,
                                              const localization::WifiMatcherConfig& wifi,
                                              const std::function<bool()>& cancelled = {});

}  // namespace vantage::jobs::localize_detail
