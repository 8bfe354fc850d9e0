#pragma once
// The roadmap's geometry index (private header): the true boundary segments (buildings,
// obstacles, keep-outs, site outline) in an R-tree for clearance queries, the obstacle
// and keep-out polygons in an R-tree for region tests, and the roadmap vertices in an
// R-tree for the nearest-vertex search of seed section 4.2.3. Boost.Geometry stays in
// roadmap_index.cpp. Immutable after construction; const methods are thread-safe.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "vantage/planning/roadmap.hpp"

namespace vantage::planning {

using Segment2 = std::pair<Point2, Point2>;

/// Distance between two closed segments.
double segment_segment_dist(const Point2& a, const Point2& b, const Point2& c, const Point2& d);

enum class Region { free, outside_site, obstacle, keepout };

struct Roadmap::Index {
  explicit Index(const SiteMap& map);
  ~Index();

  const std::vector<Segment2>& segments() const noexcept { return segments_; }

  double clearance(const Point2& p) const;
  /// Exact smallest distance from p-q to the boundary, given an upper bound `ub` on it
  /// (e.g. the clearance of one end): only segments within ub are looked at.
  double clearance(const Point2& p, const Point2& q, double ub) const;
  bool segment_clear(const Point2& p, const Point2& q, double radius) const;
  /// Where p lies; for obstacle and keep-out, `feature` gets the SiteMap feature index.
  Region classify(const Point2& p, std::int64_t* feature = nullptr) const;

  /// Indexes the roadmap's vertices for nearest_vertices (called once, by build).
  void set_vertices(const std::vector<Point2>& vertices);
  /// Visits vertex indices in ascending distance from p until `visit` returns true.
  void nearest_vertices(const Point2& p, const std::function<bool(std::uint32_t)>& visit) const;

  std::string feature_name(std::int64_t feature) const;

 private:
  struct Trees;
  std::vector<Segment2> segments_;
  std::vector<const Polygon2*> regions_;
  std::vector<std::int64_t> region_feature_;
  std::vector<bool> region_keepout_;
  std::vector<Polygon2> sites_;
  std::vector<Polygon2> owned_;
  std::vector<std::string> feature_names_;
  std::unique_ptr<Trees> trees_;
};

}  // namespace vantage::planning
