// The tour of views (tour.hpp): a path-length matrix over the roadmap, computed in
// parallel over node pairs, then the TSP solver (tsp.hpp), then the drivable path.
#include "vantage/planning/tour.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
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
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  pairs.reserve(n * (n - 1) / 2);
  for (std::size_t u = 0; u < n; ++u)
    for (std::size_t v = u + 1; v < n; ++v)
      pairs.emplace_back(static_cast<std::uint32_t>(u), static_cast<std::uint32_t>(v));
  std::vector<double> length(pairs.size(), 0.0);
  // Failures are recorded per pair and the first in pair order is reported, so the
  // error does not depend on which thread met one first.
  std::vector<std::optional<std::string>> failure(pairs.size());
  auto solve_pair = [&](std::size_t k) {
    try {
      length[k] = node_path(roadmap, start, views, pairs[k].first, pairs[k].second, smooth).length_m;
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::BadInput) throw;
      failure[k] = e.detail();
    }
  };
  if (parallel)
    tbb::parallel_for(std::size_t{0}, pairs.size(), solve_pair);
  else
    for (std::size_t k = 0; k < pairs.size(); ++k) solve_pair(k);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (!failure[k]) continue;
    const auto [u, v] = pairs[k];
    throw bad_input("no drivable path from " + where(u, start, views) + " to " +
                    where(v, start, views) + ": " + *failure[k]);
  }
  DistanceMatrix d(n);
  for (std::size_t k = 0; k < pairs.size(); ++k) d.set(pairs[k].first, pairs[k].second, length[k]);
  return d;
}

TourResult plan_tour(const Roadmap& roadmap, const Point2& start, const std::vector<Point2>& views,
                     const TourConfig& config) {
  config.validate();
  if (views.empty()) throw bad_input("the tour needs at least one view");
  const auto t0 = Clock::now();
  TourResult result;
  const DistanceMatrix d = path_length_matrix(roadmap, start, views, config.smooth, config.parallel);
  const auto t1 = Clock::now();
  TspConfig tsp = config.tsp;
  tsp.closed = config.closed;
  result.tsp = solve_tsp(d, tsp);
  result.nearest_neighbour_length_m = result.tsp.construction_length;
  const auto t2 = Clock::now();

  // Stops: 0 is the start, then the views in tour order (matrix node k = view k - 1).
  const std::vector<std::size_t>& nodes = result.tsp.order;
  for (std::size_t k = 1; k < nodes.size(); ++k) result.order.push_back(nodes[k] - 1);
  std::vector<std::size_t> stops = nodes;
  if (config.closed) stops.push_back(0);
  result.path.min_clearance_m = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < stops.size(); ++k) {
    const std::size_t u = stops[k], v = stops[k + 1];
    // The same query (lower node first) as the matrix entry, so lengths agree exactly.
    Path leg = node_path(roadmap, start, views, std::min(u, v), std::max(u, v), config.smooth);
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
