// The mission's outputs and summary.json. The mesh merges every scan at its final pose
// (registered, else the fused estimate) in a TSDF (mapping/tsdf.hpp) of MissionConfig::Model::mesh_voxel_m.
#include "mission_deliver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "mission_baseline.hpp"
#include "mission_batch.hpp"
#include "mission_ceiling.hpp"
#include "mission_left.hpp"
#include "mission_curve.hpp"
#include "mission_localize.hpp"
#include "mission_regions.hpp"
#include "mission_model.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/hw/pose_error.hpp"
#include "vantage/hw/surface_distance.hpp"
#include "vantage/jobs/mission_report.hpp"
#include "vantage/mapping/tsdf.hpp"
#include "vantage/storage/atomic_file.hpp"
#include "vantage/storage/point_io.hpp"

namespace vantage::jobs::mission {

using nlohmann::json;

namespace {

bool any_scanned(const MissionState& s) {
  return std::any_of(s.views.begin(), s.views.end(), [](const ViewRecord& v) { return v.status == "scanned"; });
}

json mesh_and_cloud(Context& ctx) {
  mapping::TsdfVolume tsdf({.voxel_size = ctx.request.config.model.mesh_voxel_m, .max_range = ctx.request.scan.max_range});
  for (const ScanInfo& s : ctx.store->scans()) {
    const Pose T = final_pose(s);
    ctx.store->for_each_chunk(s.id, [&](std::uint32_t, const PointCloud& chunk) {
      PointCloud world;
      world.x.reserve(chunk.size());
      world.y.reserve(chunk.size());
      world.z.reserve(chunk.size());
      for (std::size_t i = 0; i < chunk.size(); ++i) {
        const Eigen::Vector3d p = T * Eigen::Vector3d(chunk.x[i], chunk.y[i], chunk.z[i]);
        world.x.push_back(static_cast<float>(p.x()));
        world.y.push_back(static_cast<float>(p.y()));
        world.z.push_back(static_cast<float>(p.z()));
      }
      tsdf.integrate(world, T.translation(), [&] { return ctx.cancelled(); });
    });
  }
  const mapping::Mesh mesh = tsdf.extract_mesh();
  mapping::write_mesh_ply(ctx.paths.mesh, mesh);
  // Against the simulator's true surfaces, area-weighted over the triangles.
  const hw::SurfaceDistance truth(*ctx.scene);
  const hw::SurfaceError err = hw::mesh_surface_error(truth, mesh.vertices, mesh.triangles);
  // A mission that took no scan (every view unreachable or failed) still delivers its
  // summary and report, saying so; there is no cloud to write.
  const bool any = ctx.model->merged_cloud().size() > 0;
  if (any) write_points(ctx.paths.cloud, ctx.model->merged_cloud());
  return {{"mesh", "model.ply"}, {"points", any ? json("cloud.ply") : json(nullptr)}, {"vertices", mesh.vertices.size()},
          {"triangles", mesh.triangles.size()}, {"cloud_points", ctx.model->merged_cloud().size()},
          {"voxel_m", ctx.request.config.model.mesh_voxel_m}, {"error_mean_m", err.mean}, {"error_p95_m", err.p95}};
}

/// A stop requested during the delivery: the checkpoint stays at phase "model" (what
/// the pose graph wrote to the store is what it writes again), and --resume redoes the
/// delivery. run_mission takes the Cancelled Error for the stop.
void stop_if_cancelled(const Context& ctx) {
  if (ctx.cancelled()) throw Error(ErrorKind::Cancelled, "the delivery was stopped on request");
}

/// summary.json's "coverage": surface coverage, at the true poses and after stage 1, the
/// ceiling and each as a share of it, the curves and views_to; the baselines' shares of
/// the ceiling are added to `baseline`.
json coverage_json(const Context& ctx, const json& model, json& baseline) {
  const MissionState& s = ctx.state;
  const auto& cov = ctx.model->facade_coverage();
  json ceiling_method = nullptr;
  if (const auto c = ctx.store->checkpoint("mission_ceiling"))
    ceiling_method = checkpoint_json(*c, ctx.paths.store, "mission_ceiling");
  const double ceiling = ceiling_method.is_object() ? ceiling_method.value("ceiling", 0.0) : 0.0;
  json left = nullptr;
  if (ceiling_method.is_object() && ceiling_method.contains("left")) {
    left = ceiling_method["left"];
    ceiling_method.erase("left");
  }
  // A share of the ceiling; null where there is no ceiling (a site without facade).
  auto of_ceiling = [ceiling](const json& fraction) {
    return ceiling > 0 && fraction.is_number() ? json(fraction.get<double>() / ceiling) : json(nullptr);
  };
  if (baseline.is_object())
    for (auto& [name, b] : baseline.items())
      if (b.is_object() && b.contains("coverage")) {
        b["coverage_of_ceiling"] = of_ceiling(b["coverage"]);
        if (b.contains("coverage_true_poses")) b["coverage_true_poses_of_ceiling"] = of_ceiling(b["coverage_true_poses"]);
      }
  // The curves: this mission ("mission", whatever its method), its stage 1, and the
  // seed's method of --compare-baseline where it ran.
  const json curve = coverage_curve(s.views, ceiling);
  json curves = {{"mission", curve}};
  if (ctx.request.method == "vantage") {
    json stage1_curve = json::array();
    for (const json& p : curve)
      if (p.value("stage", 1) == 1) stage1_curve.push_back(p);
    curves["stage1_only"] = stage1_curve;
  }
  if (baseline.is_object() && baseline.contains("seed_method") && baseline["seed_method"].contains("curve")) {
    json seed = baseline["seed_method"]["curve"];
    for (json& p : seed) p["of_ceiling"] = of_ceiling(p.at("coverage"));
    baseline["seed_method"]["curve"] = seed;
    curves["seed_method"] = seed;
  }
  json to = json::object();
  for (const auto& [name, c] : curves.items()) to[name] = views_to(c, ceiling);
  json true_poses = ctx.model->coverage_at_truth() ? json(*ctx.model->coverage_at_truth()) : json(nullptr);
  if (true_poses.is_null() && model.is_object() && model.contains("coverage_true_poses"))
    true_poses = model["coverage_true_poses"];
  const json stage1 = s.stage1_coverage >= 0 ? json(s.stage1_coverage) : json(nullptr);
  return {{"surface", cov.covered_fraction()},
          {"surface_true_poses", true_poses},
          {"stage1", stage1},
          {"ceiling", ceiling_method.is_object() ? json(ceiling) : json(nullptr)},
          {"of_ceiling", of_ceiling(cov.covered_fraction())},
          {"true_poses_of_ceiling", of_ceiling(true_poses)},
          {"stage1_of_ceiling", of_ceiling(stage1)},
          {"ceiling_method", ceiling_method},
          {"left", left},
          {"curve", curves},
          {"views_to", to},
          {"patch_m", 0.25},
          {"tolerance_m", 0.05},
          {"facade_area_m2", cov.facade_area()}};
}

}  // namespace

void deliver(Context& ctx) {
  // One transaction from the pose graph's registrations to the final checkpoint: a
  // delivery cut short (stopped, killed, out of disk space) leaves the store as stage 2
  // left it, so the delivery done again reads what the first read and ends as an
  // uninterrupted run does. (Committed registrations made a second pose graph take a
  // scan the first had put on the map for one registered while driving.)
  ScanStore::Transaction delivery(*ctx.store);
  const auto t0 = std::chrono::steady_clock::now();
  ctx.progress(0, 0, 0, "registering all scans (pose graph)");
  const json batch = register_all_scans(ctx);
  ctx.state.add_time("batch registration", seconds_since(t0));
  stop_if_cancelled(ctx);
  const auto t1 = std::chrono::steady_clock::now();
  ctx.progress(0, 0, 0, "merging the model");
  ctx.model->voxels().save(ctx.paths.voxels);
  json model;
  ctx.engine.execute([&] { model = mesh_and_cloud(ctx); });
  model["batch_registration"] = batch;
  // Kept with the model: a finished mission read again (--resume) has no rebuilt models.
  if (const auto t = ctx.model->coverage_at_truth()) model["coverage_true_poses"] = *t;
  ctx.state.add_time("model", seconds_since(t1));
  json baseline = nullptr;
  if (ctx.request.compare_baseline) {
    const auto t2 = std::chrono::steady_clock::now();
    baseline = compare_baseline(ctx);
    ctx.state.add_time("baseline", seconds_since(t2));
    stop_if_cancelled(ctx);  // it returns early when stopped (the mesh's TSDF throws by itself)
  }
  const auto t3 = std::chrono::steady_clock::now();
  ctx.progress(0, 0, 0, "the coverage ceiling");
  const SiteCeiling ceiling = site_ceiling(ctx);
  json ceiling_json = ceiling.info;
  ceiling_json["ceiling"] = ceiling.ceiling;
  // Kept with the ceiling: a finished mission read again has no coverage to compare.
  PointCloud left;  // written after the final checkpoint: nothing is written before it
  ceiling_json["left"] = coverage_left(ctx.model->facade_coverage(), ceiling, left);
  ctx.state.add_time("ceiling", seconds_since(t3));
  stop_if_cancelled(ctx);
  ctx.state.phase = "done";
  {
    ScanStore::Transaction tx(*ctx.store);
    if (ctx.sim) ctx.state.sim = ctx.sim->state();
    ctx.state.filter = ctx.localizer->save();
    ctx.store->put_checkpoint(kCheckpointKey, to_json(ctx.state).dump());
    ctx.store->put_checkpoint("mission_model", model.dump());
    ctx.store->put_checkpoint("mission_baseline", baseline.dump());
    ctx.store->put_checkpoint("mission_ceiling", ceiling_json.dump());
    tx.commit();
  }
  delivery.commit();
  write_left(left, (std::filesystem::path(ctx.paths.out) / "left.ply").string());
  write_summary_and_report(ctx);
}

void write_summary_and_report(Context& ctx) {
  ctx.progress(0, 0, 0, "writing the summary and the report");
  const std::string summary = summary_json(ctx).dump(2);
  // summary.json last: when it is there, every output is.
  write_mission_report(ctx.paths.out, summary, ctx.map);
  write_file_atomically(ctx.paths.summary, summary + "\n");
}

json summary_json(const Context& ctx) {
  const MissionState& s = ctx.state;
  json views = json::array(), paths = json::array(), obstacles = json::array();
  int s1 = 0, s1_scanned = 0, s1_skipped = 0, s2 = 0, links = 0;
  double d1 = 0, d2 = 0;
  std::vector<hw::PoseError> errors;
  constexpr const char* kAxes[3] = {"dx_m", "dy_m", "dz_m"};
  std::vector<double> axis_errors[3];  // |registered - true| per axis, for the height target
  for (const auto& v : s.views) {
    views.push_back(view_json(v));
    if (v.index < 0) continue;
    (v.stage == 1 ? s1 : s2) += 1;
    links += v.link.is_object();
    (v.stage == 1 ? d1 : d2) += v.distance_m;
    if (v.stage == 1) (v.status == "scanned" ? s1_scanned : s1_skipped) += 1;
    // null, or NaN (a pose that was not finite): no error to count
    const double t = number_in(v.pose_error, "translation_m"), r = number_in(v.pose_error, "rotation_deg");
    if (std::isfinite(t) && std::isfinite(r)) errors.push_back({t, r * M_PI / 180});
    for (int k = 0; k < 3; ++k)
      if (const double d = number_in(v.pose_error, kAxes[k]); std::isfinite(d)) axis_errors[k].push_back(std::abs(d));
  }
  int regions_checked = 0, regions_correct = 0;
  for (const auto& v : s.views) {
    if (!v.region.is_object()) continue;  // null: the map has no regions
    const auto truth = v.region.find("true"), correct = v.region.find("correct");
    if (truth == v.region.end() || truth->is_null()) continue;  // outside every region
    ++regions_checked;
    regions_correct += correct != v.region.end() && correct->is_boolean() && correct->get<bool>();
  }
  for (const auto& p : s.paths) paths.push_back(path_json(p));
  for (const auto& o : s.obstacles) obstacles.push_back(obstacle_json(o));
  const hw::PoseErrorStats e = hw::summarize_pose_errors(errors);
  json model = nullptr, baseline = nullptr;
  if (const auto m = ctx.store->checkpoint("mission_model")) model = checkpoint_json(*m, ctx.paths.store, "mission_model");
  if (const auto b = ctx.store->checkpoint("mission_baseline"))
    baseline = checkpoint_json(*b, ctx.paths.store, "mission_baseline");
  const json coverage = coverage_json(ctx, model, baseline);
  double total = 0;
  for (const auto& [k, t] : s.times.items())
    if (t.is_number()) total += t.get<double>();
  json times = s.times;
  times["total"] = total;
  return {{"site", ctx.request.site},
          {"seed", ctx.request.seed},
          {"config", json::parse(ctx.request.config.to_json_text())},
          {"method", ctx.request.method},
          {"voxel_size", ctx.request.voxel_size},
          {"finished", s.phase == "done"},
          {"stop_reason", s.stop_reason},
          {"stages",
           {{"stage1", {{"views_planned", s.views_planned}, {"views_scanned", s1_scanned},
                        {"views_skipped", s1_skipped}, {"views", s1}, {"distance_m", d1},
                        {"time_s", s.times.value("stage1", 0.0)}}},
            {"stage2", {{"views", s2}, {"link_views", links}, {"distance_m", d2}, {"time_s", s.times.value("stage2", 0.0)}}}}},
          {"views", views},
          {"paths", paths},
          {"obstacles_added", obstacles},
          {"relocalizations", s.relocalizations},
          {"lone_scans", s.lone_scans},
          {"coverage", coverage},
          {"model", model},
          {"pose_errors",
           {{"scans", e.count}, {"mean_translation_m", e.mean_translation},
            {"p95_translation_m", e.p95_translation}, {"max_translation_m", e.max_translation},
            {"mean_rotation_deg", e.mean_rotation * 180 / M_PI},
            {"p95_abs_m", {{"x", hw::nearest_rank_percentile(axis_errors[0], 0.95)},
                           {"y", hw::nearest_rank_percentile(axis_errors[1], 0.95)},
                           {"z", hw::nearest_rank_percentile(axis_errors[2], 0.95)}}}}},
          {"regions",
           {{"checked", regions_checked}, {"correct", regions_correct},
            {"accuracy", regions_checked ? json(static_cast<double>(regions_correct) / regions_checked) : json(nullptr)},
            {"time_of_day_h", kMissionTimeOfDay}, {"reference_time_of_day_h", 12.0}}},
          {"distance_m", s.distance_m},
          {"time_s", times},
          {"faults", s.faults},
          {"outputs", {{"store", "site.vantage"}, {"voxels", "voxels.vdb"}, {"mesh", "model.ply"},
                       {"points", s.views.empty() || !any_scanned(s) ? json(nullptr) : json("cloud.ply")},
                       {"report", "report.html"}, {"summary", "summary.json"}, {"regions", "regions.db"}}},
          {"baseline", baseline}};
}

}  // namespace vantage::jobs::mission
