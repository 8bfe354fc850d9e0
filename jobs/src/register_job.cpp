#include "vantage/jobs/register_job.hpp"

#include <algorithm>
#include <filesystem>

#include "vantage/engine/error.hpp"
#include "vantage/storage/point_io.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage::jobs {

AlignJobResult align_files(Engine& engine, const AlignRequest& req, const RunOptions& options) {
  req.config.validate();
  for (const std::string* f : {&req.source_path, &req.target_path})
    if (!std::filesystem::is_regular_file(*f)) throw bad_input("no such point file", {.file = *f});
  AlignJobResult result;
  PointCloud source, target;
  JobGraph g;
  const JobId rt = g.add("read target", ResourceClass::io, {}, [&](JobContext&) {
    target = read_points(req.target_path, {.drop_invalid = true}).cloud;
  });
  const JobId rs = g.add("read source", ResourceClass::io, {}, [&](JobContext&) {
    source = read_points(req.source_path, {.drop_invalid = true}).cloud;
  });
  g.add("align", ResourceClass::cpu, {rt, rs}, [&](JobContext& ctx) {
    ctx.throw_if_cancelled();
    result.source_points = source.size();
    result.target_points = target.size();
    registration::IcpConfig config = req.config;
    if (req.scale_to_data) {
      result.scale = registration::with_spacing(
          registration::scale_of_boxes({BoundingBox::of(target), BoundingBox::of(source)}), {&target, &source});
      config = registration::scaled(config, result.scale);
    }
    result.icp = registration::align(target, source, req.T_target_source_init, config);
  });
  result.report = engine.run(g, options);
  result.report.rethrow_if_failed();
  return result;
}

namespace {

// The request's configuration at the scans' scale, with what the caller set kept.
registration::BatchConfig scaled_to_scans(const RegisterRequest& req, const std::vector<registration::ScanInput>& scans,
                                          registration::DataScale& scale) {
  std::vector<BoundingBox> boxes;
  std::vector<const PointCloud*> clouds;
  for (const auto& s : scans) {
    boxes.push_back(BoundingBox::of(s.points));
    clouds.push_back(&s.points);
  }
  scale = registration::with_spacing(registration::scale_of_boxes(boxes), clouds);
  auto config = registration::scaled(req.config, scale);
  if (req.pair_distance_set) config.max_pair_distance = req.config.max_pair_distance;
  if (req.prior_sigma_set) config.graph.default_translation_sigma = req.config.graph.default_translation_sigma;
  return config;
}

}  // namespace

RegisterJobResult register_store(Engine& engine, const RegisterRequest& req, const RunOptions& options) {
  req.config.validate();
  if (!std::filesystem::is_regular_file(req.store_path)) throw bad_input("no such scan store", {.file = req.store_path});
  RegisterJobResult result;
  registration::BatchConfig config = req.config;
  std::vector<registration::ScanInput> scans;
  std::vector<registration::PreparedCloud> prepared;
  std::vector<registration::ScanPair> pairs;
  std::vector<registration::PairResult> pair_results;
  JobGraph g;
  const JobId read = g.add("read scans", ResourceClass::io, {}, [&](JobContext& ctx) {
    ScanStore store(req.store_path, {.read_only = true});
    const auto infos = store.scans();
    if (infos.empty()) throw bad_input("the store has no scans to register", {.file = req.store_path});
    std::uint64_t total = 0;
    for (const auto& info : infos) total += info.point_count;
    ctx.set_total(total);
    for (const auto& info : infos) {
      ctx.throw_if_cancelled();
      scans.push_back(registration::scan_input(store, info));
      ctx.add_done(info.point_count);
      result.ids.push_back(info.id);
    }
    if (req.scale_to_data) config = scaled_to_scans(req, scans, result.scale);
  });
  const JobId prep = g.add("prepare", ResourceClass::cpu, {read}, [&](JobContext& ctx) {
    std::vector<Pose> T;
    std::vector<BoundingBox> boxes;
    for (const auto& s : scans) {
      T.push_back(s.T_world_scan);
      boxes.push_back(BoundingBox::of(s.points));
    }
    pairs = registration::candidate_pairs(T, boxes, config);
    ctx.throw_if_cancelled();
    prepared = registration::prepare_scans(scans, config.icp);
  });
  const JobId icp = g.add("pairwise ICP", ResourceClass::cpu, {prep}, [&](JobContext& ctx) {
    ctx.set_total(pairs.size());
    std::vector<Pose> T;
    for (const auto& s : scans) T.push_back(s.T_world_scan);
    pair_results = registration::register_pairs(prepared, T, pairs, config.icp, [&ctx] {
      ctx.add_done(1);
      ctx.throw_if_cancelled();
    });
  });
  const JobId graph = g.add("pose graph", ResourceClass::cpu, {icp}, [&](JobContext& ctx) {
    result.batch = registration::solve_with_submaps(scans, prepared, std::move(pair_results), config,
                                                    [&ctx] { ctx.throw_if_cancelled(); });
    prepared.clear();  // the levels and trees are no longer needed
  });
  g.add("write poses", ResourceClass::io, {graph}, [&](JobContext& ctx) {
    ScanStore store(req.store_path);
    ScanStore::Transaction tx(store);
    for (std::size_t i = 0; i < result.ids.size(); ++i) {
      ctx.throw_if_cancelled();
      const auto& q = result.batch.quality[i];
      std::optional<Pose> pose;
      if (q.status == RegistrationStatus::registered) pose = result.batch.T_world_scan[i];
      store.set_registration(result.ids[i], pose, q);
    }
    tx.commit();
  });
  result.report = engine.run(g, options);
  result.report.rethrow_if_failed();
  return result;
}

IncrementalJobResult register_new_scans(Engine& engine, const IncrementalRequest& req, const RunOptions& options) {
  req.config.validate();
  if (!std::filesystem::is_regular_file(req.store_path)) throw bad_input("no such scan store", {.file = req.store_path});
  IncrementalJobResult result;
  JobGraph g;
  g.add("incremental", ResourceClass::cpu, {}, [&](JobContext& ctx) {
    ScanStore store(req.store_path);
    const auto infos = store.scans();
    registration::IncrementalConfig config = req.config;
    if (req.scale_to_data) {
      result.scale = registration::scale_of_store(store, infos);
      config = registration::scaled(config, result.scale);
    }
    registration::IncrementalRegistrar reg(config);
    std::vector<const ScanInfo*> unregistered;
    for (const auto& info : infos) {
      if (info.registration.status == RegistrationStatus::registered && info.T_world_scan_registered) {
        reg.add_registered(info.id, store.read_scan(info.id), *info.T_world_scan_registered);
        ++result.already;
      } else {
        unregistered.push_back(&info);
      }
    }
    ctx.set_total(unregistered.size());
    for (const ScanInfo* info : unregistered) {
      ctx.throw_if_cancelled();
      auto outcome = reg.add(info->id, store.read_scan(info->id), info->meta.T_world_scan);
      std::optional<Pose> pose;
      if (outcome.quality.status == RegistrationStatus::registered) pose = outcome.T_world_scan;
      store.set_registration(info->id, pose, outcome.quality);
      result.ids.push_back(info->id);
      result.outcomes.push_back(std::move(outcome));
      ctx.add_done(1);
    }
  });
  result.report = engine.run(g, options);
  result.report.rethrow_if_failed();
  return result;
}

}  // namespace vantage::jobs
