#pragma once
// The 2-D planning scene built once from a SiteMap (seed section 4.1): the obstacle
// boundary to be covered, the segments that block sight, and the free space the robot
// may stand in. Points and edges are in the map's local metric frame (metres).
//
// Boundary: every ring edge of buildings and obstacles (holes included) and, when the
// map has an explicit `site` feature, the site outline (the seed's hallway walls are the
// site boundary and are covered in its Fig. 5). A generated site box (no `site` feature,
// or the reader's MapFeature::generated one, id "auto-site") is neither boundary nor
// a wall. Keep-outs do not block
// sight and are not boundary. A wall drawn twice facing the same way (an obstacle ring
// around the site polygon, two features sharing an edge) counts once, and the pieces of
// edges buried in another building or obstacle (overlapping footprints, the shared wall
// of touching buildings) are no boundary: the boundary is that of the solids' union.
//
// Free space: inside the site, outside obstacles and keep-outs, and at least the robot
// radius from every obstacle, keep-out and site edge (a clearance test on an R-tree,
// equivalent to shrinking the free space by the radius), and, when the scene is given a
// reachability test, where the robot can drive from its start (Roadmap::reaches): a
// courtyard closed on all sides or a yard behind a gap narrower than the robot is free
// but not reachable, so no view or next-best-view candidate is ever placed there.
//
// Thread-safety: immutable after construction; every const method may be called from
// many threads at once.
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "vantage/storage/site_map.hpp"

namespace vantage::planning {

/// One edge of the boundary, oriented so that free space lies on its left.
struct BoundaryEdge {
  Point2 a, b;
  Point2 dir;     ///< unit vector a -> b
  Point2 normal;  ///< unit left normal: points into free space
  double length = 0;
  std::int32_t feature = -1;  ///< index into SiteMap::features
  bool site_wall = false;     ///< part of the site outline
};

/// A piece of a boundary edge that blocks sight. Edges are split where they cross or
/// touch another edge, so that segments meet only at endpoints (the rotational sweep
/// needs a fixed depth order between its events).
struct BlockingSegment {
  Point2 a, b;
  std::uint32_t edge = 0;   ///< the BoundaryEdge it is part of
  double s_a = 0, s_b = 0;  ///< metres along that edge of a and b (s_a < s_b)
};

class PlanningScene {
 public:
  /// Throws a BadInput Error when the map has nothing to plan for (no obstacle and no
  /// explicit site). `site_margin` grows the bounding box of all features into the site
  /// when the map has no `site` feature (the seed's scanner range).
  PlanningScene(const SiteMap& map, double robot_radius, double site_margin);
  /// The same, with free space restricted to the points where `reachable` holds (it must
  /// be safe to call from many threads at once).
  PlanningScene(const SiteMap& map, double robot_radius, double site_margin,
                std::function<bool(const Point2&)> reachable);
  ~PlanningScene();
  PlanningScene(PlanningScene&&) noexcept;
  PlanningScene& operator=(PlanningScene&&) noexcept;

  const std::vector<BoundaryEdge>& edges() const noexcept { return edges_; }
  const std::vector<BlockingSegment>& segments() const noexcept { return segments_; }
  double boundary_length() const noexcept { return boundary_length_; }
  double robot_radius() const noexcept { return robot_radius_; }
  /// Corners of the site's bounding box (where uniform samples are drawn).
  const Point2& site_min() const noexcept { return site_min_; }
  const Point2& site_max() const noexcept { return site_max_; }

  /// True when a robot centred at p fits in free space (and can get there, with a
  /// reachability test).
  bool is_free(const Point2& p) const;
  /// Whether the open segment p-q crosses no blocking segment (q may lie on one: the
  /// test stops a hair short of it).
  bool line_of_sight(const Point2& p, const Point2& q) const;
  /// Indices of the blocking segments that may come within `radius` of p (an R-tree
  /// box query: a superset; callers test the exact distance). Replaces `out`.
  void segments_near(const Point2& p, double radius, std::vector<std::uint32_t>& out) const;

 private:
  struct Index;
  std::vector<BoundaryEdge> edges_;
  std::vector<BlockingSegment> segments_;
  double boundary_length_ = 0;
  double robot_radius_ = 0;
  Point2 site_min_ = Point2::Zero(), site_max_ = Point2::Zero();
  std::unique_ptr<Index> index_;
  std::function<bool(const Point2&)> reachable_;
};

}  // namespace vantage::planning
