// The path job: read map, build roadmap, query, write GeoJSON and SVG (see path_job.hpp).
#include "vantage/jobs/path_job.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <utility>

#include "vantage/engine/error.hpp"
#include "vantage/storage/atomic_file.hpp"
#include "vantage/storage/site_projection.hpp"

namespace vantage::jobs {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

}  // namespace

PathResult plan_path(Engine& engine, const PathRequest& request, const RunOptions& options) {
  request.read.validate();
  request.roadmap.validate();
  PathResult result;
  std::shared_ptr<planning::Roadmap> roadmap;
  JobGraph graph;
  const JobId read = graph.add("read map", ResourceClass::io, {}, [&](JobContext& ctx) {
    ctx.throw_if_cancelled();
    result.map = read_site_map(request.map_path, request.read);
  });
  const JobId build = graph.add("build roadmap", ResourceClass::cpu, {read}, [&](JobContext& ctx) {
    ctx.throw_if_cancelled();
    const auto t0 = std::chrono::steady_clock::now();
    roadmap = std::make_shared<planning::Roadmap>(planning::Roadmap::build(result.map, request.roadmap));
    result.build_s = seconds_since(t0);
  });
  const JobId query = graph.add("shortest path", ResourceClass::cpu, {build}, [&](JobContext& ctx) {
    ctx.throw_if_cancelled();
    const MapProjection projection(result.map.frame);
    const Point2 from = projection.to_local(request.from), to = projection.to_local(request.to);
    const auto t0 = std::chrono::steady_clock::now();
    result.path = roadmap->shortest_path(from, to, request.smooth);
    result.query_s = seconds_since(t0);
    for (const Point2& p : result.path.points) result.input_points.push_back(projection.to_input(p));
  });
  if (!request.geojson_path.empty() || !request.svg_path.empty())
    graph.add("write path", ResourceClass::io, {query}, [&](JobContext& ctx) {
      ctx.throw_if_cancelled();
      if (!request.geojson_path.empty())
        write_file_atomically(request.geojson_path, path_geojson(result.input_points, result.path));
      if (!request.svg_path.empty())
        write_file_atomically(request.svg_path, path_svg(result.map, *roadmap, &result.path));
    });
  result.report = engine.run(graph, options);
  result.report.rethrow_if_failed();
  result.roadmap = std::move(roadmap);
  return result;
}

std::string path_geojson(const std::vector<Point2>& input_points, const planning::Path& path) {
  std::ostringstream s;
  s << "{\"type\": \"FeatureCollection\", \"features\": [{\"type\": \"Feature\", "
       "\"properties\": {\"kind\": \"path\", \"length_m\": "
    << fmt(path.length_m) << ", \"min_clearance_m\": " << fmt(path.min_clearance_m)
    << "}, \"geometry\": {\"type\": \"LineString\", \"coordinates\": [";
  for (std::size_t i = 0; i < input_points.size(); ++i)
    s << (i ? ", " : "") << "[" << fmt(input_points[i].x()) << ", " << fmt(input_points[i].y())
      << "]";
  s << "]}}]}\n";
  return s.str();
}

std::string path_svg(const SiteMap& map, const planning::Roadmap& roadmap,
                     const planning::Path* path) {
  Point2 lo = Point2::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const MapFeature& f : map.features)
    for (const Point2& p : f.polygon.outer) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  if (!lo.allFinite()) lo = hi = Point2::Zero();
  const double w = std::max(hi.x() - lo.x(), 1.0), h = std::max(hi.y() - lo.y(), 1.0);
  const double scale = 1000.0 / std::max(w, h);  // the longer side is 1000 px
  auto px = [&](const Point2& p) {
    return fmt((p.x() - lo.x()) * scale) + "," + fmt((hi.y() - p.y()) * scale);
  };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << fmt(w * scale) << "\" height=\""
    << fmt(h * scale) << "\" viewBox=\"0 0 " << fmt(w * scale) << " " << fmt(h * scale) << "\">\n";
  s << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  auto ring_path = [&](const Ring2& ring) {
    std::string d;
    for (std::size_t i = 0; i < ring.size(); ++i) d += (i ? " L" : "M") + px(ring[i]);
    return d + " Z";
  };
  for (const MapFeature& f : map.features) {
    if (f.kind == FeatureKind::region || f.polygon.outer.size() < 3) continue;
    const char* style = f.kind == FeatureKind::site      ? "fill=\"none\" stroke=\"black\""
                        : f.kind == FeatureKind::keepout ? "fill=\"#cfe8cf\" stroke=\"#6a6\""
                                                         : "fill=\"#bbb\" stroke=\"black\"";
    std::string d = ring_path(f.polygon.outer);
    for (const Ring2& hole : f.polygon.holes) {
      d += ' ';
      d += ring_path(hole);
    }
    s << "<path d=\"" << d << "\" fill-rule=\"evenodd\" " << style << " stroke-width=\"1\"/>\n";
  }
  s << "<g fill=\"none\" stroke=\"#3a6fd8\" stroke-width=\"0.7\">\n";
  for (const planning::RoadmapEdge& e : roadmap.edges()) {
    s << "<polyline points=\"";
    for (std::size_t i = 0; i < e.polyline.size(); ++i) s << (i ? " " : "") << px(e.polyline[i]);
    s << "\"/>\n";
  }
  s << "</g>\n";
  if (path && !path->points.empty()) {
    s << "<polyline fill=\"none\" stroke=\"#d62728\" stroke-width=\"3\" points=\"";
    for (std::size_t i = 0; i < path->points.size(); ++i) s << (i ? " " : "") << px(path->points[i]);
    s << "\"/>\n";
    for (const auto& [p, fill] : {std::pair{path->points.front(), "#2ca02c"},
                                  std::pair{path->points.back(), "#d62728"}})
      s << "<circle cx=\"" << fmt((p.x() - lo.x()) * scale) << "\" cy=\""
        << fmt((hi.y() - p.y()) * scale) << "\" r=\"5\" fill=\"" << fill << "\"/>\n";
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace vantage::jobs
