// The tour of views (tour.hpp): a path-length matrix over the roadmap, computed in
// parallel over node pairs, then the TSP solver (tsp.hpp), then the drivable path.
#include "vantage/planning/tour.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include "vantage/engine/error.hpp"

namespace vantage::planning {

namespace {

using Clock = std::chrono::steady_clock;

std::string where(std::size_t node, const Point2& start, const std::vector<Point2>& views) {
  const Point2& p = node == 0 ? start : views[node - 1];
  char buf[96];
  std::snprintf(buf, sizeof buf, " at (%.3f, %.3f)", p.x(), p.y());
  return (node == 0 ? std::string("the start") : "view " + std::to_string(node - 1)) + buf;
}

// The path between nodes u < v of the matrix (0: the start, k: views[k - 1]).
Path node_path(const Roadmap& roadmap, const Point2& start, const std::vector<Point2>& views,
               std::size_t u, std::size_t v, bool smooth) {
  return roadmap.shortest_path(u == 0 ? start : views[u - 1], views[v - 1], smooth);
}

}  // namespace

void TourConfig::validate() const {
  try {
    tsp.validate();
  } catch (const Error& e) {
    throw bad_input("tsp." + e.detail());
  }
}

std::string TourResult::brief_report() const {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "%zu views, tour %.1f m (nearest neighbour %.1f m), matrix %.3f s, solve %.3f s, "
                "total %.3f s",
                order.size(), length_m, nearest_neighbour_length_m, matrix_time_s, solve_time_s,
                time_s);
  return buf;
}

DistanceMatrix path_length_matrix(const Roadmap& roadmap, const Point2& start,
                                  const std::vector<Point2>& views, bool smooth, bool parallel) {
  const std::size_t n = views.size() + 1;
  // Before n^2 / 2 path lengths are computed, not after (DistanceMatrix's own check).
  if (n > DistanceMatrix::kMaxNodes)
    throw bad_input(std::to_string(views.size()) + " views are too many for a tour (at most " +
                    std::to_string(DistanceMatrix::kMaxNodes - 1) + ": its distance matrix is dense)");
  auto node = [&](std::size_t k) -> const Point2& { return k == 0 ? start : views[k - 1]; };
  // Failures are recorded per entry and the first in (row, column) order is reported,
  // so the error does not depend on which thread met one first.
  std::vector<std::optional<std::string>> failure(n);
  std::vector<std::vector<double>> row(n);  // row[u][v - u - 1] = length u -> v, v > u
  auto for_each_node = [&](auto&& fn) {
    if (parallel)
      tbb::parallel_for(std::size_t{0}, n, fn);
    else
      for (std::size_t k = 0; k < n; ++k) fn(k);
  };
  auto guarded = [&](std::size_t u, auto&& fn) {
    try {
      fn();
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::BadInput) throw;
      failure[u] = e.detail();
    }
  };
  if (smooth) {
    // Smoothed lengths depend on the whole polyline: one query per pair.
    for_each_node([&](std::size_t u) {
      guarded(u, [&] {
        for (std::size_t v = u + 1; v < n; ++v)
          row[u].push_back(node_path(roadmap, start, views, u, v, true).length_m);
      });
    });
  } else {
    // One Dijkstra per node serves its whole row (Roadmap::distances_from).
    std::vector<Roadmap::Attachment> att(n);
    for_each_node([&](std::size_t k) { guarded(k, [&] { att[k] = roadmap.attach("view", node(k)); }); });
    for (std::size_t k = 0; k < n; ++k)
      if (!failure[k] && att[k].vertex == Roadmap::kNoVertex)
        failure[k] = "no roadmap vertex can be joined by a straight segment that keeps the "
                     "robot radius";
    for_each_node([&](std::size_t u) {
      if (failure[u]) return;
      const std::vector<double> dist = roadmap.distances_from(att[u].vertex);
      for (std::size_t v = u + 1; v < n; ++v) {
        const double graph = failure[v] ? std::numeric_limits<double>::infinity()
                                         : dist[att[v].vertex];
        row[u].push_back(att[u].length + graph + att[v].length);
      }
    });
  }
  DistanceMatrix d(n);
  for (std::size_t u = 0; u < n; ++u) {
    if (failure[u]) throw bad_input(where(u, start, views) + ": " + *failure[u]);
    for (std::size_t v = u + 1; v < n; ++v) {
      if (!std::isfinite(row[u][v - u - 1]))
        throw bad_input("no drivable path from " + where(u, start, views) + " to " +
                        where(v, start, views) + ": the roadmap does not connect them");
      d.set(u, v, row[u][v - u - 1]);
    }
  }
  return d;
}

namespace {

// The views the start can drive to; the others go to `skipped` with the reason.
// Points inside obstacles or outside the site stay errors: they are bad input.
std::vector<std::size_t> reachable_views(const Roadmap& roadmap, const Point2& start,
                                         const std::vector<Point2>& views,
                                         std::vector<std::pair<std::size_t, std::string>>& skipped) {
  const Roadmap::Attachment s = roadmap.attach("the start", start);
  if (s.vertex == Roadmap::kNoVertex)
    throw bad_input(where(0, start, views) + ": no roadmap vertex can be joined by a straight "
                    "segment that keeps the robot radius");
  const std::uint32_t component = roadmap.components()[s.vertex];
  std::vector<Roadmap::Attachment> att(views.size());
  std::vector<std::exception_ptr> error(views.size());
  tbb::parallel_for(std::size_t{0}, views.size(), [&](std::size_t k) {
    try {
      att[k] = roadmap.attach(("view " + std::to_string(k)).c_str(), views[k]);
    } catch (...) {
      error[k] = std::current_exception();
    }
  });
  for (const auto& e : error)  // the first bad view in order, whatever the threads did
    if (e) std::rethrow_exception(e);
  std::vector<std::size_t> kept;
  for (std::size_t k = 0; k < views.size(); ++k) {
    if (att[k].vertex == Roadmap::kNoVertex)
      skipped.emplace_back(k, where(k + 1, start, views) +
                                  " cannot join the roadmap (no straight segment to it keeps the "
                                  "robot radius)");
    else if (roadmap.components()[att[k].vertex] != component)
      skipped.emplace_back(k, where(k + 1, start, views) +
                                  " is in a part of free space the roadmap does not connect to "
                                  "the start (e.g. an enclosed courtyard)");
    else
      kept.push_back(k);
  }
  if (kept.empty()) throw bad_input("no view can be reached from " + where(0, start, views));
  return kept;
}

}  // namespace

TourResult plan_tour(const Roadmap& roadmap, const Point2& start, const std::vector<Point2>& views,
                     const TourConfig& config) {
  config.validate();
  if (views.empty()) throw bad_input("the tour needs at least one view");
  const auto t0 = Clock::now();
  TourResult result;
  const std::vector<std::size_t> kept = reachable_views(roadmap, start, views, result.skipped);
  std::vector<Point2> stops_xy;
  for (std::size_t k : kept) stops_xy.push_back(views[k]);
  const DistanceMatrix d =
      path_length_matrix(roadmap, start, stops_xy, config.smooth, config.parallel);
  const auto t1 = Clock::now();
  TspConfig tsp = config.tsp;
  tsp.closed = config.closed;
  result.tsp = solve_tsp(d, tsp);
  result.nearest_neighbour_length_m = result.tsp.construction_length;
  const auto t2 = Clock::now();

  // Stops: 0 is the start, then the views in tour order (matrix node k = view k - 1).
  const std::vector<std::size_t>& nodes = result.tsp.order;
  for (std::size_t k = 1; k < nodes.size(); ++k) result.order.push_back(kept[nodes[k] - 1]);
  std::vector<std::size_t> stops = nodes;
  if (config.closed) stops.push_back(0);
  result.path.min_clearance_m = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < stops.size(); ++k) {
    const std::size_t u = stops[k], v = stops[k + 1];
    // The same query (lower node first) as the matrix entry, so lengths agree exactly.
    Path leg = node_path(roadmap, start, stops_xy, std::min(u, v), std::max(u, v), config.smooth);
    if (u > v) std::reverse(leg.points.begin(), leg.points.end());
    result.length_m += leg.length_m;
    result.path.min_clearance_m = std::min(result.path.min_clearance_m, leg.min_clearance_m);
    for (const Point2& p : leg.points)
      if (result.path.points.empty() || result.path.points.back() != p) result.path.points.push_back(p);
    result.legs.push_back(std::move(leg));
  }
  if (result.legs.empty()) {
    result.path.points = {start};
    result.path.min_clearance_m = roadmap.clearance(start);
  }
  result.path.length_m = result.length_m;
  result.matrix_time_s = std::chrono::duration<double>(t1 - t0).count();
  result.solve_time_s = std::chrono::duration<double>(t2 - t1).count();
  result.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  result.success = true;
  return result;
}

}  // namespace vantage::planning
