#include "vantage/jobs/tour_job.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>

#include "vantage/engine/error.hpp"
#include "vantage/storage/atomic_file.hpp"
#include "vantage/storage/site_projection.hpp"

namespace vantage::jobs {

TourJobResult plan_tour_job(Engine& engine, const TourRequest& request, const RunOptions& options) {
  request.roadmap.validate();
  request.tour.validate();
  request.read.validate();
  TourJobResult result;
  std::optional<planning::Roadmap> roadmap;
  std::vector<Point2> raw_views;
  JobGraph graph;
  const JobId read_map = graph.add("read map", ResourceClass::io, {}, [&](JobContext& ctx) {
    ctx.throw_if_cancelled();
    result.map = read_site_map(request.map_path, request.read);
  });
  const JobId read_views = graph.add("read views", ResourceClass::io, {}, [&](JobContext& ctx) {
    ctx.throw_if_cancelled();
    raw_views = planning::read_view_points(request.views_path);
  });
  const JobId build = graph.add("build roadmap", ResourceClass::cpu, {read_map}, [&](JobContext& ctx) {
    ctx.throw_if_cancelled();
    const auto t0 = std::chrono::steady_clock::now();
    roadmap = planning::Roadmap::build(result.map, request.roadmap);
    result.roadmap_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    result.roadmap_vertices = roadmap->vertices().size();
    result.roadmap_edges = roadmap->edges().size();
  });
  const JobId solve = graph.add("plan tour", ResourceClass::cpu, {build, read_views}, [&](JobContext& ctx) {
    ctx.throw_if_cancelled();
    const MapProjection projection(result.map.frame);
    for (std::size_t i = 0; i < raw_views.size(); ++i) {
      const Point2 p = projection.to_local(raw_views[i]);
      if (!p.allFinite())
        throw bad_input("view cannot be projected to the map's frame",
                        {.file = request.views_path, .feature = static_cast<std::int64_t>(i)});
      result.views.push_back(p);
    }
    result.start = request.start ? projection.to_local(*request.start) : result.views.front();
    if (!result.start.allFinite()) throw bad_input("--start cannot be projected to the map's frame");
    planning::TourConfig config = request.tour;
    config.tsp.cancel = options.cancel;
    result.tour = planning::plan_tour(*roadmap, result.start, result.views, config);
  });
  if (!request.geojson_path.empty() || !request.svg_path.empty() || !request.roadmap_svg_path.empty()) {
    graph.add("write tour", ResourceClass::io, {solve}, [&](JobContext& ctx) {
      ctx.throw_if_cancelled();
      std::vector<std::string> written;
      try {  // all outputs or none
        auto write = [&](const std::string& path, const std::string& text) {
          if (path.empty()) return;
          write_file_atomically(path, text);
          written.push_back(path);
        };
        const MapProjection projection(result.map.frame);
        write(request.geojson_path,
              planning::tour_geojson(result.tour, result.start, result.views, projection));
        if (!request.svg_path.empty())
          write(request.svg_path,
                planning::tour_svg(result.map, result.tour, result.start, result.views));
        if (!request.roadmap_svg_path.empty())
          write(request.roadmap_svg_path, planning::roadmap_svg(result.map, *roadmap));
      } catch (...) {
        std::error_code ec;
        for (const std::string& p : written) std::filesystem::remove(p, ec);
        throw;
      }
    });
  }
  result.report = engine.run(graph, options);
  result.report.rethrow_if_failed();
  return result;
}

TsplibJobResult solve_tsplib_job(Engine& engine, const TsplibRequest& request,
                                 const RunOptions& options) {
  request.tsp.validate();
  TsplibJobResult result;
  JobGraph graph;
  const JobId read = graph.add("read tsplib", ResourceClass::io, {}, [&](JobContext& ctx) {
    ctx.throw_if_cancelled();
    result.instance = planning::read_tsplib(request.path);
  });
  graph.add("solve tsp", ResourceClass::cpu, {read}, [&](JobContext& ctx) {
    ctx.throw_if_cancelled();
    planning::TspConfig config = request.tsp;
    config.cancel = options.cancel;
    result.tsp = planning::solve_tsp(result.instance.distances(), config);
  });
  result.report = engine.run(graph, options);
  result.report.rethrow_if_failed();
  return result;
}

}  // namespace vantage::jobs
