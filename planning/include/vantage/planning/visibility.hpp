#pragma once
// Exact visibility from a point among the scene's blocking segments, by the rotational
// ray sweep the seed uses (section 4.1, its reference [18]): events at segment endpoints
// sorted by angle, a depth-ordered status of the segments the sweep ray crosses, and in
// each angular interval between events the nearest segment is the visible one. The
// visibility polygon's boundary edges are what a scanner could see; its intermediate
// edges (free space) are dropped, and the rest is clipped by the scanner constraints.
//
// Thread-safe: every function only reads the scene.
#include <cstdint>
#include <vector>

#include "vantage/planning/constraints.hpp"
#include "vantage/planning/interval_set.hpp"
#include "vantage/planning/planning_scene.hpp"

namespace vantage::planning {

/// The visibility polygon of `origin` as angular intervals: interval i spans the
/// directions from dirs[i] to dirs[i+1] (counter-clockwise, starting and ending at +x)
/// and sees segment top[i] (an index into scene.segments(), or -1 for nothing in range).
struct VisibilityFan {
  Point2 origin = Point2::Zero();
  std::vector<double> keys;  ///< pseudo-angles of the interval bounds, 0 ... 4
  std::vector<Point2> dirs;  ///< direction vectors of the interval bounds
  std::vector<std::int32_t> top;
};

/// How candidate segments are found: the R-tree (segments near the origin), or every
/// segment of the scene (the brute-force baseline of the benchmark).
enum class SegmentSearch { rtree, all };

/// The sweep, over the segments that come within `range` of `origin`.
VisibilityFan visibility_fan(const PlanningScene& scene, const Point2& origin, double range,
                             SegmentSearch search = SegmentSearch::rtree);

/// Distance from the fan's origin to the visible segment along `dir` (infinity when
/// nothing is in range that way).
double ray_distance(const PlanningScene& scene, const VisibilityFan& fan, const Point2& dir);

/// The visible parts of the boundary edges, unclipped, sorted by edge and merged.
std::vector<EdgePiece> visible_pieces(const PlanningScene& scene, const VisibilityFan& fan);

/// What a scanner at p images: visible_pieces clipped by every scanner constraint.
std::vector<EdgePiece> scanned_boundary(const PlanningScene& scene, const Point2& p,
                                        const ScannerModel& model,
                                        SegmentSearch search = SegmentSearch::rtree);

}  // namespace vantage::planning
