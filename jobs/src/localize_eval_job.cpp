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
loc::FusionFit learn_weights(const loc::LocalizationDb& db, const std::vector<loc::ImageDescriptor>& desc,
                             const LocalizeEvalRequest& req, JobContext& ctx) {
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
    const loc::ImageRegionClassifier images(req.image, std::move(d), std::move(labels), R);
    loc::WifiMatcher wifi(req.wifi);
    wifi.train(fingerprints(db, train), R);
    tbb::parallel_for(std::size_t{0}, test.size(), [&](std::size_t t) {
      if (ctx.cancelled()) return;
      const std::size_t i = test[t];
      pi[i] = images.classify(desc[i]).probability;
      pw[i] = wifi.match(db.samples[i].rssi).region_probability;
      truth[i] = db.samples[i].region;
    });
    ctx.throw_if_cancelled();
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
  const JobId build = g.add("scene", ResourceClass::cpu, {load, read}, [&](JobContext&) {
    if (db.regions != regions->names)
      throw bad_input("the localization database was built for other regions than the site's (" +
                          std::to_string(db.regions.size()) + " vs " + std::to_string(regions->names.size()) +
                          "); rebuild it with 'vantage localize build-db'",
                      {.file = req.db_path});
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
  const JobId refs_job = g.add("references", ResourceClass::cpu, {read}, [&](JobContext&) {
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
    if (req.learn_fusion)
      result.fusion = learn_weights(db, refs, req, ctx);
    else
      result.fusion.config = req.fusion;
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
