#include "vantage/jobs/plan_views_job.hpp"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>

#include "vantage/engine/error.hpp"
#include "vantage/storage/atomic_file.hpp"
#include "vantage/planning/plan_output.hpp"
#include "vantage/planning/planning_scene.hpp"
#include "vantage/planning/roadmap.hpp"
#include "vantage/storage/site_projection.hpp"

namespace vantage::jobs {

PlanViewsResult plan_views(Engine& engine, const PlanViewsRequest& request,
                           const RunOptions& options) {
  request.planner.validate();
  SiteMapReadOptions read = request.read;
  if (request.site_margin_from_range) read.site_margin = request.planner.scanner.max_range;
  read.validate();

  PlanViewsResult result;
  JobGraph graph;
  const JobId read_job = graph.add("read map", ResourceClass::io, {}, [&](JobContext& ctx) {
    ctx.throw_if_cancelled();
    result.map = read_site_map(request.map_path, read);
    // One geometry with the mission's: footprints closer than the robot's width are one
    // block, their shared walls and the slivers between them no boundary to cover.
    dissolve_footprints(result.map, 2 * request.planner.robot_radius);
  });
  const JobId plan_job =
      graph.add("plan views", ResourceClass::cpu, {read_job}, [&](JobContext& ctx) {
        planning::PlanHooks hooks;
        hooks.cancelled = [&ctx] { return ctx.cancelled(); };
        hooks.add_done = [&ctx](std::uint64_t n) { ctx.add_done(n); };
        hooks.set_total = [&ctx](std::uint64_t n) { ctx.set_total(n); };
        if (!request.reachable_only) {
          result.plan = planning::plan_initial_views(result.map, request.planner, hooks);
          return;
        }
        const planning::Roadmap roadmap = planning::Roadmap::build(result.map, {.robot_radius = request.planner.robot_radius});
        const std::uint32_t component = roadmap.main_component();
        const planning::PlanningScene scene(
            result.map, request.planner.robot_radius, request.planner.scanner.max_range, [&](const Point2& p) {
              return component == planning::Roadmap::kNoVertex || roadmap.reaches(p, component);
            });
        result.plan = planning::plan_initial_views(scene, request.planner, hooks);
      });
  if (!request.views_path.empty() || !request.svg_path.empty()) {
    graph.add("write views", ResourceClass::io, {plan_job}, [&](JobContext& ctx) {
      ctx.throw_if_cancelled();
      if (!request.views_path.empty()) {
        const MapProjection projection(result.map.frame);
        write_file_atomically(request.views_path, planning::views_geojson(result.plan, projection));
      }
      if (!request.svg_path.empty()) {
        try {
          write_file_atomically(request.svg_path, planning::plan_svg(result.map, result.plan));
        } catch (...) {  // all outputs or none
          std::error_code ec;
          if (!request.views_path.empty()) std::filesystem::remove(request.views_path, ec);
          throw;
        }
      }
    });
  }
  result.report = engine.run(graph, options);
  result.report.rethrow_if_failed();
  return result;
}

}  // namespace vantage::jobs
