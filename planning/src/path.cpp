// Paths on the roadmap (seed section 4.2.3): join start and goal to the nearest roadmap
// vertex reachable by a straight segment that keeps the robot's clearance, search the
// graph (A* with the straight-line distance, admissible since every edge is at least
// as long as its chord; the seed uses Dijkstra), then optionally shorten the result by
// greedy shortcuts that keep the clearance.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <queue>

#include "roadmap_index.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/planning/roadmap.hpp"

namespace vantage::planning {

namespace {

std::string where(const char* end, const Point2& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s point (%.3f, %.3f)", end, p.x(), p.y());
  return buf;
}

double polyline_length(const std::vector<Point2>& pts) {
  double len = 0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) len += (pts[i + 1] - pts[i]).norm();
  return len;
}

// Greedy shortcutting ("string pulling"): from each kept point go as far along the path
// as a straight segment with clearance >= radius reaches. Repeated while it shortens.
std::vector<Point2> shortcut(const Roadmap::Index& ix, std::vector<Point2> pts, double radius) {
  for (int pass = 0; pass < 4 && pts.size() > 2; ++pass) {
    std::vector<Point2> out{pts.front()};
    for (std::size_t i = 0; i + 1 < pts.size();) {
      std::size_t j = i + 1;
      while (j + 1 < pts.size() && ix.segment_clear(pts[i], pts[j + 1], radius)) ++j;
      out.push_back(pts[j]);
      i = j;
    }
    const bool shorter = out.size() < pts.size();
    pts = std::move(out);
    if (!shorter) break;
  }
  return pts;
}

}  // namespace

Path Roadmap::shortest_path(const Point2& from, const Point2& to, bool smooth) const {
  return search(from, to, smooth, true);
}

Path Roadmap::shortest_path_dijkstra(const Point2& from, const Point2& to) const {
  return search(from, to, false, false);
}

Roadmap::Attachment Roadmap::attach(const char* end, const Point2& p) const {
  const Index& ix = *index_;
  const double r = config_.robot_radius;
  // The checks of one end, in the order a user would fix them.
  if (!p.allFinite()) throw bad_input(std::string(end) + " point is not a finite coordinate");
  std::int64_t feature = -1;
  switch (ix.classify(p, &feature)) {
    case Region::outside_site: throw bad_input(where(end, p) + " is outside the site");
    case Region::obstacle:
    case Region::keepout: throw bad_input(where(end, p) + " is inside " + ix.feature_name(feature));
    case Region::free: break;
  }
  const double c = ix.clearance(p);
  if (c < r) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  " is %.3f m from an obstacle or the site outline, closer than the robot "
                  "radius %.3f m",
                  c, r);
    throw bad_input(where(end, p) + buf);
  }
  Attachment a;
  ix.nearest_vertices(p, [&](std::uint32_t v) {
    if (!ix.segment_clear(p, vertices_[v], r)) return false;
    a.vertex = v;
    a.length = (vertices_[v] - p).norm();
    return true;
  });
  return a;
}

std::uint32_t Roadmap::main_component() const {
  std::vector<double> length(component_size_.size(), 0.0);
  for (const RoadmapEdge& e : edges_) length[component_[e.a]] += e.length;
  if (length.empty() || edges_.empty()) return kNoVertex;
  return static_cast<std::uint32_t>(std::max_element(length.begin(), length.end()) - length.begin());
}

bool Roadmap::reaches(const Point2& p, std::uint32_t component) const {
  const Index& ix = *index_;
  const double r = config_.robot_radius;
  if (!p.allFinite() || ix.classify(p, nullptr) != Region::free || ix.clearance(p) < r) return false;
  // attach() without its errors, and giving up after the nearest vertices: a point that
  // joins none of the nearest 64 by a clear straight line is not where the robot goes.
  constexpr int kTries = 64;
  int tried = 0;
  bool joined = false;
  ix.nearest_vertices(p, [&](std::uint32_t v) {
    if (ix.segment_clear(p, vertices_[v], r)) {
      joined = component_[v] == component;
      return true;
    }
    return ++tried >= kTries;
  });
  return joined;
}

std::vector<double> Roadmap::distances_from(std::uint32_t vertex) const {
  std::vector<double> dist(vertices_.size(), std::numeric_limits<double>::infinity());
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  dist.at(vertex) = 0;
  open.emplace(0.0, vertex);
  while (!open.empty()) {
    const auto [d, v] = open.top();
    open.pop();
    if (d > dist[v]) continue;  // stale entry
    for (std::uint32_t ei : adjacency_[v]) {
      const RoadmapEdge& e = edges_[ei];
      const std::uint32_t w = e.a == v ? e.b : e.a;
      if (d + e.length < dist[w]) {
        dist[w] = d + e.length;
        open.emplace(dist[w], w);
      }
    }
  }
  return dist;
}

Path Roadmap::search(const Point2& from, const Point2& to, bool smooth, bool heuristic) const {
  const Index& ix = *index_;
  const double r = config_.robot_radius;
  auto attach_vertex = [&](const char* end, const Point2& p) {
    const Attachment a = attach(end, p);
    if (a.vertex == kNoVertex)
      throw bad_input(where(end, p) +
                      " is in a part of free space the roadmap does not reach: no roadmap vertex "
                      "can be joined by a straight segment that keeps the robot radius");
    return a.vertex;
  };
  const std::uint32_t s = attach_vertex("from", from), g = attach_vertex("to", to);
  if (component_[s] != component_[g]) {
    // Blame the end in the smaller part (e.g. an enclosed courtyard).
    const bool from_smaller = component_size_[component_[s]] < component_size_[component_[g]];
    const char* bad = from_smaller ? "from" : "to";
    throw bad_input(where(bad, from_smaller ? from : to) +
                    " is in a part of free space the roadmap does not connect to the " +
                    (from_smaller ? where("to", to) : where("from", from)) +
                    " (e.g. an enclosed courtyard)");
  }

  // A* (heuristic) or Dijkstra over the vertices; search state local to this call.
  const std::size_t nv = vertices_.size();
  std::vector<double> dist(nv, std::numeric_limits<double>::infinity());
  std::vector<std::int64_t> via(nv, -1);  // edge that reached the vertex
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  const Point2 goal = vertices_[g];
  auto h = [&](std::uint32_t v) { return heuristic ? (vertices_[v] - goal).norm() : 0.0; };
  dist[s] = 0;
  open.emplace(h(s), s);
  while (!open.empty()) {
    const auto [f, v] = open.top();
    open.pop();
    if (v == g) break;
    if (f - h(v) > dist[v] + 1e-12) continue;  // stale entry
    for (std::uint32_t ei : adjacency_[v]) {
      const RoadmapEdge& e = edges_[ei];
      const std::uint32_t w = e.a == v ? e.b : e.a;
      const double d = dist[v] + e.length;
      if (d < dist[w]) {
        dist[w] = d;
        via[w] = ei;
        open.emplace(d + h(w), w);
      }
    }
  }

  // Walk back from the goal vertex, then join the ends.
  std::vector<std::uint32_t> chain;
  for (std::uint32_t v = g; v != s;) {
    const RoadmapEdge& e = edges_[static_cast<std::size_t>(via[v])];
    chain.push_back(static_cast<std::uint32_t>(via[v]));
    v = e.a == v ? e.b : e.a;
  }
  Path path;
  path.points.push_back(from);
  double min_c = ix.clearance(from, vertices_[s], ix.clearance(from));
  auto append = [&](const Point2& p) {
    if ((p - path.points.back()).norm() > 1e-9) path.points.push_back(p);
  };
  std::uint32_t at = s;
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    const RoadmapEdge& e = edges_[*it];
    if (e.a == at) {
      for (const Point2& p : e.polyline) append(p);
      at = e.b;
    } else {
      for (auto q = e.polyline.rbegin(); q != e.polyline.rend(); ++q) append(*q);
      at = e.a;
    }
    min_c = std::min(min_c, e.min_clearance);
  }
  append(vertices_[g]);
  min_c = std::min(min_c, ix.clearance(vertices_[g], to, ix.clearance(to)));
  append(to);
  if (path.points.size() == 1) path.points.push_back(to);

  if (smooth) {
    path.points = shortcut(ix, std::move(path.points), r);
    min_c = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i + 1 < path.points.size(); ++i)
      min_c = std::min(min_c, ix.clearance(path.points[i], path.points[i + 1],
                                           ix.clearance(path.points[i])));
  }
  path.length_m = polyline_length(path.points);
  path.min_clearance_m = min_c;
  return path;
}

}  // namespace vantage::planning
