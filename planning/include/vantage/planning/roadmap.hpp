#pragma once
// The navigation roadmap (seed sections 4.2.1-4.2.3): a generalized Voronoi diagram of
// the free space's boundary, pruned so that every edge keeps the robot's clearance,
// built once per map and then queried for many shortest paths.
//
// Boundary: every ring of buildings, obstacles and keep-outs (keep-outs are not
// drivable, so for driving their outline is an obstacle) and of the site outline
// (generated or not: the robot stays on the site). All points are in the map's local
// metric frame (metres).
//
// Methods:
//  - segments: the exact Voronoi diagram of the boundary segments (Boost.Polygon,
//    coordinates snapped to millimetres), parabolic arcs cut into pieces of at most
//    `arc_step`.
//  - points: the seed's construction after Okabe, Boots and Sugihara (section 4.2.2,
//    Figs. 7-8): every boundary edge sampled at `spacing`, ordinary Voronoi of the points.
// Elimination, as the seed modifies it (section 4.2.2, Fig. 9): an edge with an end
// inside an obstacle or outside the site, or one that crosses or touches the boundary,
// goes; edges that run into recesses of concave buildings stay. Every edge whose
// clearance (distance to the true boundary) drops below the robot radius goes too, so
// the secondary edges that touch the input segments (clearance 0) always go.
//
// Thread-safety: a Roadmap is immutable after build(); every const method may be called
// from many threads at once (queries keep their search state on the stack).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vantage/storage/site_map.hpp"

namespace vantage::planning {

enum class RoadmapMethod { segments, points };
/// "segments" / "points", the spelling of the CLI's --method flag.
const char* to_string(RoadmapMethod method) noexcept;
/// Parses "segments" or "points"; BadInput naming the accepted values otherwise.
RoadmapMethod roadmap_method_from_string(const std::string& text);

struct RoadmapConfig {
  double robot_radius = 0.5;  ///< metres; edges and paths keep at least this clearance
  RoadmapMethod method = RoadmapMethod::segments;
  double spacing = 1.0;   ///< metres, boundary sampling for the points method
  double arc_step = 0.25; ///< metres, longest piece of a discretised parabolic arc
  /// BadInput naming the field: robot_radius, spacing and arc_step must be finite and > 0.
  void validate() const;
};

struct RoadmapEdge {
  std::uint32_t a = 0, b = 0;  ///< vertex indices; polyline runs from vertex a to vertex b
  double length = 0;           ///< metres along the polyline
  double min_clearance = 0;    ///< metres, smallest distance from the polyline to the boundary
  std::vector<Point2> polyline;  ///< vertices()[a] ... vertices()[b], at least two points
};

struct Path {
  std::vector<Point2> points;  ///< start ... goal
  double length_m = 0;
  double min_clearance_m = 0;  ///< smallest distance from the polyline to the boundary
};

class Roadmap {
 public:
  /// Builds the roadmap. BadInput when the config is invalid, the map has no site
  /// feature, or it is too large for millimetre integer coordinates.
  static Roadmap build(const SiteMap& map, const RoadmapConfig& config);

  Roadmap(Roadmap&&) noexcept;
  Roadmap& operator=(Roadmap&&) noexcept;
  Roadmap(const Roadmap&);
  Roadmap& operator=(const Roadmap&);
  ~Roadmap();

  const std::vector<Point2>& vertices() const noexcept { return vertices_; }
  const std::vector<RoadmapEdge>& edges() const noexcept { return edges_; }
  const RoadmapConfig& config() const noexcept { return config_; }
  /// Connected component of each vertex (0-based, numbered in vertex order).
  const std::vector<std::uint32_t>& components() const noexcept { return component_; }
  /// Number of boundary segments the diagram was built from (after splitting at crossings).
  std::size_t boundary_segments() const noexcept { return boundary_segments_; }

  /// Distance (metres) from p to the nearest boundary segment.
  double clearance(const Point2& p) const;
  /// Smallest distance (metres) from the segment p-q to the boundary.
  double clearance(const Point2& p, const Point2& q) const;
  /// Whether the segment p-q stays at least `radius` from the boundary.
  bool segment_clear(const Point2& p, const Point2& q, double radius) const;
  /// Whether p is in free space: inside the site, outside obstacles and keep-outs
  /// (clearance not checked).
  bool in_free_space(const Point2& p) const;

  /// Shortest path along the roadmap (section 4.2.3): each end joins the nearest roadmap
  /// vertex reachable by a straight segment that keeps the robot's clearance, then A*
  /// over the graph. `smooth` shortens it by greedy shortcuts that keep the clearance.
  /// Throws BadInput naming which end ("from"/"to") is bad when it is outside the site,
  /// inside an obstacle or keep-out, closer to the boundary than the robot radius, or in a
  /// part of free space the roadmap does not reach.
  Path shortest_path(const Point2& from, const Point2& to, bool smooth = false) const;

  /// Same graph search without the A* heuristic (plain Dijkstra, the seed's choice):
  /// the baseline of the benchmark. Same result length as shortest_path.
  Path shortest_path_dijkstra(const Point2& from, const Point2& to) const;

  /// How a point joins the roadmap (section 4.2.3): the first roadmap vertex, in
  /// ascending distance, reachable by a straight segment that keeps the robot's
  /// clearance. `vertex` is kNoVertex when none is.
  static constexpr std::uint32_t kNoVertex = ~std::uint32_t{0};
  struct Attachment {
    std::uint32_t vertex = kNoVertex;
    double length = 0;  ///< metres from the point to the vertex
  };
  /// Throws BadInput naming `end` when p is outside the site, inside an obstacle or
  /// keep-out, or closer to the boundary than the robot radius.
  Attachment attach(const char* end, const Point2& p) const;
  /// The component a robot on this site drives in: the one with the most edge length
  /// (the street network; courtyards and yards behind narrow gaps have small ones of their
  /// own or none). kNoVertex when the roadmap has no edge.
  std::uint32_t main_component() const;
  /// Whether a robot at p can drive onto `component`: p is free, keeps the clearance and
  /// joins a vertex of that component (attach()). Never throws for a bad p.
  bool reaches(const Point2& p, std::uint32_t component) const;
  /// Graph distances (metres) from a vertex to every vertex (Dijkstra; +inf when not
  /// connected). With attach(), the path length of shortest_path(a, b) without smoothing
  /// is attach(a).length + distances_from(attach(a).vertex)[attach(b).vertex] +
  /// attach(b).length: one search per source serves a whole row of a distance matrix.
  std::vector<double> distances_from(std::uint32_t vertex) const;

  struct Index;  ///< R-trees and region tests (private)

 private:
  Roadmap();
  Path search(const Point2& from, const Point2& to, bool smooth, bool heuristic) const;

  RoadmapConfig config_;
  std::vector<Point2> vertices_;
  std::vector<RoadmapEdge> edges_;
  std::vector<std::uint32_t> component_;
  std::vector<std::uint32_t> component_size_;
  std::vector<std::vector<std::uint32_t>> adjacency_;  ///< edge indices per vertex
  std::size_t boundary_segments_ = 0;
  std::shared_ptr<const Index> index_;  ///< shared by copies: it is immutable
};

}  // namespace vantage::planning
