// vantage localize eval: region accuracy of the image method, the WiFi method and both
// combined, on queries at random poses under a lighting other than the reference's
// (issue 6, "Interface and evaluation"; seed section 4.2.4, 89 % combined on 13 regions).
#include <tbb/parallel_for.h>

#include "localize_job_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/localize_job.hpp"
#include "vantage/localization/localization_db.hpp"

namespace vantage::jobs {

using namespace localize_detail;
namespace loc = vantage::localization;

void LocalizeEvalRequest::validate() const {
  if (site_path.empty()) throw bad_input("eval needs a site");
  if (db_path.empty()) throw bad_input("eval needs a localization database (--db)");
  if (samples < 1 || samples > 100000) throw bad_input("samples must be in [1, 100000] queries per region");
  parse_lighting(lighting);
  image.validate();
  wifi.validate();
  if (!learn_fusion) fusion.validate();
}

namespace {

struct Scored {
  std::vector<double> image, wifi;
};


void score(MethodAccuracy& m, int truth, const std::vector<double>& p) {
  loc::RegionScores s;
  s.probability = p;
  loc::finish_scores(s);
  m.correct += s.best == truth;
  m.mean_confidence += s.confidence;
  ++m.confusion[static_cast<std::size_t>(truth)][static_cast<std::size_t>(s.best)];
}

}  // namespace

LocalizeEvalResult evaluate_localization(Engine& engine, const LocalizeEvalRequest& req, const RunOptions& options) {
  req.validate();
  LocalizeEvalResult result;
  result.lighting = parse_lighting(req.lighting);
  hw::SiteInput site;
  std::unique_ptr<SiteRegions> regions;
  std::unique_ptr<hw::Scene> scene;
  loc::LocalizationDb db;
  std::vector<SitePose> queries;
  std::vector<Capture> shots;
  std::vector<loc::ImageDescriptor> refs;
  std::unique_ptr<loc::ImageRegionClassifier> images;
  loc::WifiMatcher wifi(req.wifi);
  std::vector<Scored> scored;
  JobGraph g;
  const JobId load = g.add("load site", ResourceClass::io, {}, [&](JobContext&) {
    site = hw::load_site(req.site_path);
    regions = std::make_unique<SiteRegions>(site.map);
  });
  const JobId read = g.add("read db", ResourceClass::io, {}, [&](JobContext&) {
    db = loc::read_localization_db(req.db_path);
    if (db.samples.empty()) throw bad_input("the localization database has no samples", {.file = req.db_path});
  });
  const JobId check = g.add("check db", ResourceClass::cpu, {load, read}, [&](JobContext&) {
    if (db.regions != regions->names)
      throw bad_input("the localization database was built for other regions than the site's (" +
                          std::to_string(db.regions.size()) + " vs " + std::to_string(regions->names.size()) +
                          "); rebuild it with 'vantage localize build-db'",
                      {.file = req.db_path});
    const auto& h = req.image.histogram;
    if (db.image_width < h.sectors || db.image_height < h.bands)
      throw bad_input("the database's " + std::to_string(db.image_width) + " x " + std::to_string(db.image_height) +
                          " panoramas are smaller than the histogram's " + std::to_string(h.sectors) + " sectors x " +
                          std::to_string(h.bands) + " bands",
                      {.file = req.db_path});
  });
  const JobId build = g.add("scene", ResourceClass::cpu, {check}, [&](JobContext&) {
    scene = std::make_unique<hw::Scene>(hw::build_scene_mesh(site.map, site.scene));
    if (access_point_ids(*scene) != db.access_points)
      throw bad_input("the localization database was built for other access points than the site's scene",
                      {.file = req.db_path});
  });
  const JobId query = g.add("queries", ResourceClass::cpu, {build}, [&](JobContext& ctx) {
    queries = region_poses(*regions, *scene, req.samples, 1.0, req.seed);
    hw::CameraModel camera;
    camera.width = db.image_width;
    camera.height = db.image_height;
    camera.time_of_day = result.lighting.time_of_day;
    camera.overcast = result.lighting.overcast;
    camera.validate();
    shots.resize(queries.size());
    tbb::parallel_for(std::size_t{0}, queries.size(), [&](std::size_t i) {
      if (!ctx.cancelled()) shots[i] = capture(*scene, queries[i], camera, hw::WifiModel{}, stream(req.seed, 22, i));
    });
    ctx.throw_if_cancelled();
  });
  const JobId refs_job = g.add("references", ResourceClass::cpu, {check}, [&](JobContext&) {
    refs.resize(db.samples.size());
    tbb::parallel_for(std::size_t{0}, db.samples.size(),
                      [&](std::size_t i) { refs[i] = loc::describe_image(db.image(i), req.image.histogram); });
    std::vector<int> labels;
    std::vector<std::size_t> all;
    for (std::size_t i = 0; i < db.samples.size(); ++i) {
      labels.push_back(db.samples[i].region);
      all.push_back(i);
    }
    images = std::make_unique<loc::ImageRegionClassifier>(req.image, refs, std::move(labels),
                                                          static_cast<int>(db.regions.size()));
    wifi.train(fingerprints(db, all), static_cast<int>(db.regions.size()));
  });
  const JobId weights = g.add("fusion weights", ResourceClass::cpu, {refs_job}, [&](JobContext& ctx) {
    if (req.learn_fusion) {
      result.fusion = cross_validate_fusion(db, refs, req.image, req.wifi, [&ctx] { return ctx.cancelled(); });
      ctx.throw_if_cancelled();
    } else {
      result.fusion.config = req.fusion;
    }
  });
  g.add("classify", ResourceClass::cpu, {query, refs_job, weights}, [&](JobContext& ctx) {
    scored.resize(queries.size());
    tbb::parallel_for(std::size_t{0}, queries.size(), [&](std::size_t i) {
      if (ctx.cancelled()) return;
      const loc::ImageDescriptor d =
          loc::describe_image({db.image_width, db.image_height, shots[i].image.data()}, req.image.histogram);
      scored[i].image = images->classify(d).probability;
      scored[i].wifi = wifi.match(shots[i].rssi).region_probability;
    });
    ctx.throw_if_cancelled();
  });
  result.report = engine.run(g, options);
  result.report.rethrow_if_failed();

  const std::size_t R = db.regions.size();
  result.regions = db.regions;
  result.references = db.samples.size();
  result.queries = queries.size();
  result.reference_lighting = {"reference", db.time_of_day, db.overcast};
  for (MethodAccuracy* m : {&result.image, &result.wifi, &result.combined})
    m->confusion.assign(R, std::vector<int>(R, 0));
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const int truth = queries[i].region;
    score(result.image, truth, scored[i].image);
    score(result.wifi, truth, scored[i].wifi);
    score(result.combined, truth, loc::fuse_regions(scored[i].image, scored[i].wifi, result.fusion.config).probability);
  }
  for (MethodAccuracy* m : {&result.image, &result.wifi, &result.combined}) {
    if (queries.empty()) continue;
    m->accuracy = static_cast<double>(m->correct) / queries.size();
    m->mean_confidence /= queries.size();
  }
  result.ok = true;
  return result;
}

}  // namespace vantage::jobs
