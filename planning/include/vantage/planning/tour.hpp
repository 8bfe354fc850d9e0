#pragma once
// The tour of views (seed section 4.2.3; issue 4 "Tour"): the robot's start and every
// view become the nodes of a TSP whose distances are drivable path lengths along the
// roadmap (roadmap.hpp); the solver (tsp.hpp) orders the views, and the tour's full
// drivable path is the concatenation of the roadmap paths between consecutive stops.
// All points are in the map's local metric frame (metres).
//
// Thread-safety: plan_tour() and path_length_matrix() may run concurrently; their
// parallel loops (tbb::parallel_for over view pairs, the solver's restarts) run in
// the caller's task arena (the engine's when called from a job). The result does not
// depend on the thread count.
#include <cstddef>
#include <string>
#include <vector>

#include "vantage/planning/roadmap.hpp"
#include "vantage/planning/tsp.hpp"
#include "vantage/storage/site_map.hpp"
#include "vantage/storage/site_projection.hpp"

namespace vantage::planning {

struct TourConfig {
  bool closed = false;   ///< return to the start at the end
  bool smooth = false;   ///< shortcut the roadmap paths (Roadmap::shortest_path)
  bool parallel = true;  ///< false: the distance matrix on one thread (the baseline)
  TspConfig tsp;         ///< its `closed` is set from the field above

  /// Throws a BadInput Error naming the field (the solver's fields as "tsp.<name>").
  void validate() const;
};

/// Path lengths between node 0 (the start) and nodes 1..n (views[0..n-1]), in metres;
/// symmetric: the path from the lower to the higher node gives both entries. BadInput
/// naming the view (index and position) when a view cannot be reached from the start,
/// or the first pair of views (lowest indices) without a path.
DistanceMatrix path_length_matrix(const Roadmap& roadmap, const Point2& start,
                                  const std::vector<Point2>& views, bool smooth = false,
                                  bool parallel = true);

struct TourResult {
  bool success = false;             ///< false until planned
  std::vector<std::size_t> order;   ///< view indices in visiting order
  /// Views left out because no drivable path joins them to the start (an enclosed
  /// courtyard, a pocket narrower than the robot): index into the views and why.
  std::vector<std::pair<std::size_t, std::string>> skipped;
  /// legs[k] drives from stop k to stop k + 1, where stop 0 is the start and stop
  /// k >= 1 is views[order[k - 1]]; closed tours add the leg back to the start.
  std::vector<Path> legs;
  Path path;                 ///< the legs joined: the full drivable path
  double length_m = 0;       ///< sum of the legs' lengths (== path.length_m)
  double nearest_neighbour_length_m = 0;  ///< the construction's tour, for comparison
  TspResult tsp;             ///< the solver's diagnostics
  double matrix_time_s = 0, solve_time_s = 0, time_s = 0;

  /// One line: views, length, nearest-neighbour length, times.
  std::string brief_report() const;
};

/// Orders `views` into a tour from `start` and builds its drivable path. Views the
/// roadmap does not connect to the start are skipped (TourResult::skipped); a view or
/// start inside an obstacle, outside the site or too close to the boundary is BadInput
/// naming it, as is a tour with no reachable view.
TourResult plan_tour(const Roadmap& roadmap, const Point2& start, const std::vector<Point2>& views,
                     const TourConfig& config);

/// Point features of a GeoJSON FeatureCollection (what `vantage plan-views` writes), in
/// file order, in the file's coordinates (convert with MapProjection::to_local).
/// Features of other geometry types are skipped. BadInput naming the file and feature
/// when it is not valid JSON, not a FeatureCollection, has a malformed Point, or has
/// no Point at all.
std::vector<Point2> read_view_points(const std::string& path);

/// The tour as GeoJSON in the input's CRS: one Point feature per view in tour order
/// with properties {order (0-based), view (index in the input), leg_length_m}, then one
/// LineString feature of the full path with {length_m, closed}.
std::string tour_geojson(const TourResult& tour, const Point2& start,
                         const std::vector<Point2>& views, const MapProjection& projection);

/// The map, the drivable path and the views numbered in tour order (seed Fig. 6).
std::string tour_svg(const SiteMap& map, const TourResult& tour, const Point2& start,
                     const std::vector<Point2>& views);

/// The map and the roadmap's edges coloured by clearance (seed Figs. 9-10).
std::string roadmap_svg(const SiteMap& map, const Roadmap& roadmap);

}  // namespace vantage::planning
