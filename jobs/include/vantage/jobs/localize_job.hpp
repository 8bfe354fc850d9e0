#pragma once
// Topological localization on a simulated site (issue 6; seed section 4.2.4): the
// reference database the simulated robot collects over the site's named regions
// (`kind: region` polygons), and its evaluation: image histograms, WiFi fingerprints
// and both combined, under a lighting different from the reference.
//
// build_localization_db jobs: "load site" (io), "scene" (cpu), "sample poses" (cpu),
// "capture" (cpu: panoramas + WiFi, parallel over poses), "write db" (io).
// evaluate_localization jobs: "load site" and "read db" (io, in parallel), "check db"
// (regions and image size), then "scene" and "queries" (capture at random free-space
// poses and headings under the test lighting) beside "references" (descriptors + WiFi
// matcher) and "fusion weights" (5-fold cross-validation on the reference db), then
// "classify" (parallel over queries).
//
// Poses: references on a jittered square grid of `spacing` metres over the free space
// (at least `clearance` metres from mapped obstacles, nothing of the scene within
// 0.6 m), random headings; queries uniformly in each region's free space. Everything
// is drawn from the seed and computed per pose, so results do not depend on threads.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vantage/engine/engine.hpp"
#include "vantage/hw/sensors.hpp"
#include "vantage/localization/localization_db.hpp"
#include "vantage/localization/region_fusion.hpp"
#include "vantage/localization/wifi_fingerprint.hpp"

namespace vantage::jobs {

/// The camera's lighting: a named one or an hour of the day.
struct Lighting {
  std::string name;        ///< as given ("dawn", "16", "16,0.5")
  double time_of_day = 12; ///< hours, 0-24
  double overcast = 0;     ///< 0 clear to 1 overcast
};
/// "noon" (12 h, clear; the default reference), "morning" (9), "afternoon" (15),
/// "dawn" (6.25: low eastern sun, dim), "dusk" (17.75), "overcast" (12 h, fully
/// overcast), or "H" / "H,F" (hours in [0, 24], overcast fraction in [0, 1]).
/// BadInput naming the accepted forms otherwise.
Lighting parse_lighting(const std::string& text);

struct LocalizeDbRequest {
  std::string site_path;            ///< folder with site.geojson [+ scene.json], or a GeoJSON file
  std::string out_path;             ///< database file to write (atomically)
  std::uint64_t seed = 1;           ///< pose sampling and sensor noise
  double spacing = 4.0;             ///< reference grid spacing, metres
  double clearance = 1.0;           ///< metres from mapped obstacles
  int image_width = 128, image_height = 32;  ///< panorama size, pixels
  std::string lighting = "noon";    ///< reference lighting (parse_lighting)
  void validate() const;            ///< BadInput naming the field
};

struct LocalizeDbResult {
  bool ok = false;                  ///< true once the database was written
  std::vector<std::string> regions;
  std::vector<std::size_t> per_region;  ///< references per region
  std::size_t samples = 0, access_points = 0;
  RunReport report{};
};

LocalizeDbResult build_localization_db(Engine& engine, const LocalizeDbRequest& request,
                                       const RunOptions& options = {});

struct LocalizeEvalRequest {
  std::string site_path, db_path;
  std::string lighting = "dawn";    ///< query lighting (parse_lighting)
  int samples = 40;                 ///< queries per region
  std::uint64_t seed = 7;           ///< query poses and sensor noise
  localization::ImageClassifierConfig image{};
  localization::WifiMatcherConfig wifi{};
  bool learn_fusion = true;         ///< fusion weights by cross-validation on the db; else `fusion`
  localization::FusionConfig fusion{};
  void validate() const;
};

struct MethodAccuracy {
  double accuracy = 0;              ///< share of queries whose most probable region is right
  std::size_t correct = 0;
  double mean_confidence = 0;       ///< mean probability of the chosen region
  /// [true region][chosen region] counts.
  std::vector<std::vector<int>> confusion;
};

struct LocalizeEvalResult {
  bool ok = false;
  std::vector<std::string> regions;
  std::size_t queries = 0, references = 0;
  Lighting lighting{}, reference_lighting{};
  MethodAccuracy image, wifi, combined;
  localization::FusionFit fusion{};  ///< weights used (and their cross-validation scores)
  RunReport report{};
};

/// BadInput when the site or db cannot be read, or the db was built for other regions.
LocalizeEvalResult evaluate_localization(Engine& engine, const LocalizeEvalRequest& request,
                                         const RunOptions& options = {});


/// A reference database loaded and ready to localize single captures: what a mission
/// asks at each view ("which region, and how sure"). Construct it inside the engine's
/// arena (Engine::execute or a job): learning the fusion weights runs a parallel_for.
/// localize() is const and may be called from any number of threads.
struct RegionLocalizerSettings {
  localization::ImageClassifierConfig image{};
  localization::WifiMatcherConfig wifi{};
  bool learn_fusion = true;           ///< weights by cross-validation on the db; else `fusion`
  localization::FusionConfig fusion{};
};

class RegionLocalizer {
 public:
  using Settings = RegionLocalizerSettings;
  struct Answer {
    int region = -1;                    ///< index into regions(); -1 before any answer
    std::string name;                   ///< its name
    double probability = 0;             ///< fused probability of `region`
    localization::RegionScores image{}, wifi{}, combined{};
  };
  /// BadInput when the db is inconsistent or has no samples (read it with
  /// localization::read_localization_db, which names the file).
  explicit RegionLocalizer(localization::LocalizationDb db, Settings settings = {});
  /// The panorama must have the database's size (BadInput otherwise); observations of
  /// access points the database does not know are ignored.
  Answer localize(const hw::RgbImage& panorama, const std::vector<hw::WifiObservation>& wifi) const;
  const std::vector<std::string>& regions() const noexcept { return db_.regions; }
  const localization::LocalizationDb& db() const noexcept { return db_; }
  const localization::FusionFit& fusion() const noexcept { return fusion_; }

 private:
  localization::LocalizationDb db_;
  Settings settings_;
  std::unique_ptr<localization::ImageRegionClassifier> images_;
  localization::WifiMatcher wifi_;
  localization::FusionFit fusion_{};
};

/// One query at a pose of the site (`vantage localize query`).
struct LocalizeQueryRequest {
  std::string site_path, db_path;
  double x = 0, y = 0, heading = 0;   ///< metres, metres, radians (map frame)
  std::string lighting = "dawn";
  std::uint64_t seed = 7;             ///< WiFi noise
  RegionLocalizerSettings settings{};
};
struct LocalizeQueryResult {
  bool ok = false;
  RegionLocalizer::Answer answer{};
  int true_region = -1;               ///< from the site's polygons; -1 outside every region
  std::vector<std::string> regions;
  RunReport report{};
};
/// BadInput when the position is outside the free space, or the site or db is bad.
LocalizeQueryResult localize_at(Engine& engine, const LocalizeQueryRequest& request, const RunOptions& options = {});

}  // namespace vantage::jobs
