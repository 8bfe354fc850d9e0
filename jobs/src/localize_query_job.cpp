// One region answer from one capture: RegionLocalizer (what a mission asks at a view)
// and `vantage localize query` at a pose of the simulated site (seed section 4.2.4).
#include "localize_job_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/localize_job.hpp"

namespace vantage::jobs {

using namespace localize_detail;
namespace loc = vantage::localization;

RegionLocalizer::RegionLocalizer(loc::LocalizationDb db, Settings settings)
    : db_(std::move(db)), settings_(std::move(settings)), wifi_(settings_.wifi) {
  db_.validate(db_.site);
  if (db_.samples.empty()) throw bad_input("the localization database has no samples");
  if (!settings_.learn_fusion) settings_.fusion.validate();
  std::vector<loc::ImageDescriptor> desc(db_.samples.size());
  std::vector<int> labels;
  std::vector<std::size_t> all;
  for (std::size_t i = 0; i < db_.samples.size(); ++i) {
    desc[i] = loc::describe_image(db_.image(i), settings_.image.histogram);
    labels.push_back(db_.samples[i].region);
    all.push_back(i);
  }
  const int R = static_cast<int>(db_.regions.size());
  wifi_.train(fingerprints(db_, all), R);
  fusion_.config = settings_.fusion;
  if (settings_.learn_fusion) fusion_ = cross_validate_fusion(db_, desc, settings_.image, settings_.wifi);
  images_ = std::make_unique<loc::ImageRegionClassifier>(settings_.image, std::move(desc), std::move(labels), R);
}

RegionLocalizer::Answer RegionLocalizer::localize(const hw::RgbImage& panorama,
                                                  const std::vector<hw::WifiObservation>& heard) const {
  if (panorama.width != db_.image_width || panorama.height != db_.image_height)
    throw bad_input("the panorama is " + std::to_string(panorama.width) + " x " + std::to_string(panorama.height) +
                    " pixels, the localization database's " + std::to_string(db_.image_width) + " x " +
                    std::to_string(db_.image_height));
  std::vector<float> rssi(db_.access_points.size(), static_cast<float>(loc::kMissingRssi));
  for (const hw::WifiObservation& o : heard)
    for (std::size_t i = 0; i < db_.access_points.size(); ++i)
      if (db_.access_points[i] == o.ap_id) rssi[i] = static_cast<float>(o.rssi_dbm);
  Answer a;
  a.image = images_->classify(loc::describe_image({panorama.width, panorama.height, panorama.pixels.data()},
                                                  settings_.image.histogram));
  a.wifi.probability = wifi_.match(rssi).region_probability;
  loc::finish_scores(a.wifi);
  a.combined = loc::fuse_regions(a.image.probability, a.wifi.probability, fusion_.config);
  a.region = a.combined.best;
  a.name = db_.regions[static_cast<std::size_t>(a.region)];
  a.probability = a.combined.confidence;
  return a;
}

LocalizeQueryResult localize_at(Engine& engine, const LocalizeQueryRequest& req, const RunOptions& options) {
  const Lighting light = parse_lighting(req.lighting);
  LocalizeQueryResult result;
  hw::SiteInput site;
  std::unique_ptr<SiteRegions> regions;
  std::unique_ptr<hw::Scene> scene;
  loc::LocalizationDb db;
  std::unique_ptr<RegionLocalizer> localizer;
  Capture shot;
  int width = 0, height = 0;  // the db's panorama size, read before the db moves
  JobGraph g;
  const JobId load = g.add("load site", ResourceClass::io, {}, [&](JobContext&) {
    site = hw::load_site(req.site_path);
    regions = std::make_unique<SiteRegions>(site.map);
    if (!regions->is_free({req.x, req.y}, 0))
      throw bad_input("--at " + std::to_string(req.x) + "," + std::to_string(req.y) + " is not in the free space",
                      {.file = site.map.source_path});
  });
  const JobId read = g.add("read db", ResourceClass::io, {}, [&](JobContext&) {
    db = loc::read_localization_db(req.db_path);
    if (db.samples.empty()) throw bad_input("the localization database has no samples", {.file = req.db_path});
    width = db.image_width;
    height = db.image_height;
  });
  const JobId prepare = g.add("references", ResourceClass::cpu, {load, read}, [&](JobContext&) {
    if (db.regions != regions->names)
      throw bad_input("the localization database was built for other regions than the site's", {.file = req.db_path});
    localizer = std::make_unique<RegionLocalizer>(std::move(db), req.settings);
  });
  const JobId cap = g.add("capture", ResourceClass::cpu, {load, read}, [&](JobContext&) {
    scene = std::make_unique<hw::Scene>(hw::build_scene_mesh(site.map, site.scene));
    hw::CameraModel camera;
    camera.width = width;
    camera.height = height;
    camera.time_of_day = light.time_of_day;
    camera.overcast = light.overcast;
    shot = capture(*scene, {{req.x, req.y}, req.heading, -1}, camera, hw::WifiModel{}, stream(req.seed, 23, 0));
  });
  g.add("localize", ResourceClass::cpu, {prepare, cap}, [&](JobContext&) {
    const auto& aps = scene->mesh().access_points;
    std::vector<hw::WifiObservation> heard;
    for (std::size_t i = 0; i < aps.size(); ++i)
      if (shot.rssi[i] > loc::kMissingRssi) heard.push_back({aps[i].id, shot.rssi[i]});
    hw::RgbImage img;
    img.width = width;
    img.height = height;
    img.pixels = std::move(shot.image);
    result.answer = localizer->localize(img, heard);
  });
  result.report = engine.run(g, options);
  result.report.rethrow_if_failed();
  result.regions = localizer->regions();
  result.true_region = regions->region_at({req.x, req.y});
  result.ok = true;
  return result;
}

}  // namespace vantage::jobs
