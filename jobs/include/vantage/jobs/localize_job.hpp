#pragma once
// Topological localization on a simulated site (issue 6; seed section 4.2.4): the
// reference database the simulated robot collects over the site's named regions
// (`kind: region` polygons), and its evaluation: image histograms, WiFi fingerprints
// and both combined, under a lighting different from the reference.
//
// build_localization_db jobs: "load site" (io), "scene" (cpu), "sample poses" (cpu),
// "capture" (cpu: panoramas + WiFi, parallel over poses), "write db" (io).
// evaluate_localization jobs: "load site" and "read db" (io, in parallel), "scene",
// "queries" (capture at random free-space poses, headings and the test lighting),
// "references" (descriptors + WiFi matcher), "fusion weights" (5-fold cross-validation
// on the reference db), "classify" (parallel over queries).
//
// Poses: references on a jittered square grid of `spacing` metres over the free space
// (at least `clearance` metres from mapped obstacles, nothing of the scene within
// 0.6 m), random headings; queries uniformly in each region's free space. Everything
// is drawn from the seed and computed per pose, so results do not depend on threads.
#include <cstdint>
#include <string>
#include <vector>

#include "vantage/engine/engine.hpp"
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

}  // namespace vantage::jobs
