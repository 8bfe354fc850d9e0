// Building the roadmap: Voronoi diagram of the boundary, then the seed's elimination
// (section 4.2.2, Fig. 9) and the clearance filter, then the graph.
#include "vantage/planning/roadmap.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <tbb/parallel_for.h>

#include "roadmap_index.hpp"
#include "roadmap_voronoi.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::planning {

namespace {

// Slack on the generating-site distances, which are measured on the millimetre-snapped
// input: the true boundary is at most 0.71 mm away from it.
constexpr double kSnapSlack = 2e-3;

void check_positive(double value, const char* field) {
  if (!(std::isfinite(value) && value > 0))
    throw bad_input(std::string("roadmap config: ") + field + " must be a finite number > 0 (metres), got " +
                    std::to_string(value));
}

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

}  // namespace

const char* to_string(RoadmapMethod method) noexcept {
  return method == RoadmapMethod::segments ? "segments" : "points";
}

RoadmapMethod roadmap_method_from_string(const std::string& text) {
  if (text == "segments") return RoadmapMethod::segments;
  if (text == "points") return RoadmapMethod::points;
  throw bad_input("roadmap method '" + text + "': expected segments or points");
}

void RoadmapConfig::validate() const {
  check_positive(robot_radius, "robot_radius");
  check_positive(spacing, "spacing");
  check_positive(arc_step, "arc_step");
}

Roadmap::Roadmap() = default;
Roadmap::Roadmap(Roadmap&&) noexcept = default;
Roadmap& Roadmap::operator=(Roadmap&&) noexcept = default;
Roadmap::Roadmap(const Roadmap&) = default;
Roadmap& Roadmap::operator=(const Roadmap&) = default;
Roadmap::~Roadmap() = default;

Roadmap Roadmap::build(const SiteMap& map, const RoadmapConfig& config) {
  config.validate();
  Roadmap rm;
  rm.config_ = config;
  auto index = std::make_shared<Index>(map);
  const double r = config.robot_radius;
  const VoronoiDiagram vd = config.method == RoadmapMethod::segments
                                ? segment_voronoi(index->segments(), config.arc_step, r - kSnapSlack)
                                : point_voronoi(index->segments(), config.spacing, r - kSnapSlack);
  rm.boundary_segments_ = vd.sites;

  // Elimination, per edge in parallel (results land in per-edge slots: deterministic).
  // Exact clearance against the true boundary: an edge that crosses or touches the
  // boundary has clearance 0 and goes. One that keeps clearance > 0 lies wholly in one
  // region, so testing one of its points for being inside an obstacle or outside the
  // site is the seed's endpoint test.
  const std::size_t n = vd.edges.size();
  std::vector<double> clearance(n, -1);
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
    const VoronoiEdge& e = vd.edges[i];
    double c = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k + 1 < e.polyline.size() && c >= r; ++k) {
      const double ub = std::min(e.site_dist[k], e.site_dist[k + 1]) + kSnapSlack;
      c = std::min(c, index->clearance(e.polyline[k], e.polyline[k + 1], ub));
    }
    if (c < r || index->classify(e.polyline[e.polyline.size() / 2]) != Region::free) return;
    clearance[i] = c;
  });

  std::vector<std::int64_t> remap(vd.vertices.size(), -1);
  auto vertex = [&](std::uint32_t v) {
    if (remap[v] < 0) {
      remap[v] = static_cast<std::int64_t>(rm.vertices_.size());
      rm.vertices_.push_back(vd.vertices[v]);
    }
    return static_cast<std::uint32_t>(remap[v]);
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (clearance[i] < 0) continue;
    const VoronoiEdge& e = vd.edges[i];
    RoadmapEdge out;
    out.a = vertex(e.a);
    out.b = vertex(e.b);
    out.polyline = e.polyline;
    for (std::size_t k = 0; k + 1 < e.polyline.size(); ++k)
      out.length += (e.polyline[k + 1] - e.polyline[k]).norm();
    out.min_clearance = clearance[i];
    rm.edges_.push_back(std::move(out));
  }

  // Graph: adjacency and connected components (union-find, numbered in vertex order).
  const auto nv = static_cast<std::uint32_t>(rm.vertices_.size());
  rm.adjacency_.assign(nv, {});
  std::vector<std::uint32_t> parent(nv);
  std::iota(parent.begin(), parent.end(), 0u);
  for (std::uint32_t i = 0; i < rm.edges_.size(); ++i) {
    const RoadmapEdge& e = rm.edges_[i];
    rm.adjacency_[e.a].push_back(i);
    if (e.b != e.a) rm.adjacency_[e.b].push_back(i);
    parent[find_root(parent, e.a)] = find_root(parent, e.b);
  }
  rm.component_.assign(nv, 0);
  std::vector<std::int64_t> label(nv, -1);
  for (std::uint32_t v = 0; v < nv; ++v) {
    const std::uint32_t root = find_root(parent, v);
    if (label[root] < 0) {
      label[root] = static_cast<std::int64_t>(rm.component_size_.size());
      rm.component_size_.push_back(0);
    }
    rm.component_[v] = static_cast<std::uint32_t>(label[root]);
    ++rm.component_size_[rm.component_[v]];
  }
  index->set_vertices(rm.vertices_);
  rm.index_ = std::move(index);
  return rm;
}

double Roadmap::clearance(const Point2& p) const { return index_->clearance(p); }

double Roadmap::clearance(const Point2& p, const Point2& q) const {
  return index_->clearance(p, q, index_->clearance(p));
}

bool Roadmap::segment_clear(const Point2& p, const Point2& q, double radius) const {
  return index_->segment_clear(p, q, radius);
}

bool Roadmap::in_free_space(const Point2& p) const {
  return index_->classify(p) == Region::free;
}

}  // namespace vantage::planning
