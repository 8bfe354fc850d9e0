// What the mission is compared with (issue: "stage 1 alone and the seed's method as
// written, in the same run"). Coverage is measured as for the mission itself: the share
// of the true facade area within 5 cm of an acquired point (hw/facade_coverage.hpp).
#include "mission_baseline.hpp"

#include <chrono>

#include "mission_curve.hpp"
#include "mission_model.hpp"
#include "vantage/hw/facade_coverage.hpp"
#include "vantage/planning/planning_scene.hpp"
#include "vantage/planning/roadmap.hpp"
#include "vantage/planning/tour.hpp"

namespace vantage::jobs::mission {

namespace {

nlohmann::json stage1_only(Context& ctx) {
  hw::FacadeCoverage coverage(*ctx.scene), at_truth(*ctx.scene);
  int views = 0;
  for (const ScanInfo& s : ctx.store->scans()) {
    if (s.meta.name.rfind("stage1-", 0) != 0) continue;
    const Pose T = final_pose(s);
    const PointCloud cloud = ctx.store->read_scan(s.id);
    coverage.add(cloud, T);
    if (const auto truth = ctx.model->truth(s.id)) at_truth.add(cloud, *truth);
    ++views;
  }
  double distance = 0;
  for (const auto& v : ctx.state.views)
    if (v.stage == 1) distance += v.distance_m;
  return {{"views", views}, {"coverage", coverage.covered_fraction()},
          {"coverage_true_poses", at_truth.covered_fraction()}, {"distance_m", distance},
          {"time_s", ctx.state.times.value("stage1", 0.0) + ctx.state.times.value("plan", 0.0)}};
}

nlohmann::json seed_method(Context& ctx) {
  const auto t0 = std::chrono::steady_clock::now();
  const SeedPlan plan = plan_seed_method(ctx.site.map, stage1_view_config(ctx.request), ctx.request);
  const std::vector<Point2>& views = plan.views;
  const planning::TourResult& tour = plan.tour;
  if (views.empty()) return {{"views", 0}, {"coverage", 0.0}, {"distance_m", 0.0}, {"time_s", seconds_since(t0)}};
  hw::FacadeCoverage coverage(*ctx.scene);
  hw::SimConfig sim_cfg = ctx.robot_cfg;
  sim_cfg.faults = {};
  std::size_t scanned = 0;
  std::vector<double> after, distance;
  double driven = 0;
  for (std::size_t k = 0; k < tour.order.size(); ++k) {
    const std::size_t i = tour.order[k];
    hw::Simulator sim(ctx.scene, sim_cfg, views[i].x(), views[i].y(), 0.0);
    const hw::ScanResult scan = sim.scanner().scan(ctx.request.scan);
    coverage.add(scan.cloud, sim.true_scanner_pose());
    ++scanned;
    if (k < tour.legs.size()) driven += tour.legs[k].length_m;
    after.push_back(coverage.covered_fraction());
    distance.push_back(driven);
    if (ctx.cancelled()) break;
  }
  return {{"views", scanned},
          {"coverage", coverage.covered_fraction()},
          {"distance_m", driven},  // along the tour's legs, as the curve
          {"nearest_neighbour_distance_m", tour.nearest_neighbour_length_m},
          {"samples", plan.samples},
          {"views_planned", views.size()},
          {"views_unreachable", tour.skipped.size()},
          {"coverage_true_poses", coverage.covered_fraction()},
          {"poses", "true (planned positions)"},
          {"curve", curve_of(after, distance, 0)},  // of_ceiling filled in by the summary
          {"time_s", seconds_since(t0)}};
}

}  // namespace

SeedPlan plan_seed_method(const SiteMap& map, planning::InitialViewConfig cfg, const MissionRequest& request) {
  seed_method_views(cfg, request);
  SeedPlan out;
  out.samples = cfg.samples;
  const double clearance = cfg.robot_radius;
  const planning::Roadmap roadmap = planning::Roadmap::build(map, {.robot_radius = clearance});
  const std::uint32_t component = roadmap.main_component();
  const planning::PlanningScene scene(map, clearance, request.scan.max_range,
                                      [&](const Point2& p) { return roadmap.reaches(p, component); });
  for (const auto& v : planning::plan_initial_views(scene, cfg).views) out.views.push_back(v.position);
  if (!out.views.empty()) out.tour = planning::plan_tour(roadmap, out.views.front(), out.views, {});
  return out;
}

nlohmann::json compare_baseline(Context& ctx) {
  nlohmann::json out;
  ctx.progress(0, 0, 0, "baseline: stage 1 alone");
  ctx.engine.execute([&] { out["stage1_only"] = stage1_only(ctx); });
  ctx.progress(0, 0, 0, "baseline: the seed's method");
  ctx.engine.execute([&] { out["seed_method"] = seed_method(ctx); });
  return out;
}

}  // namespace vantage::jobs::mission
