// Voronoi diagrams of the site boundary with Boost.Polygon (exact predicates on integer
// input): the generalized diagram of segments, and the seed's point approximation
// (section 4.2.2, after Okabe, Boots and Sugihara).
#include "roadmap_voronoi.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <boost/polygon/polygon.hpp>
#include <boost/polygon/segment_utils.hpp>
#include <boost/polygon/voronoi.hpp>

#include "geometry2.hpp"
#include "vantage/engine/error.hpp"

namespace bp = boost::polygon;

namespace vantage::planning {

namespace {

using IPoint = bp::point_data<std::int32_t>;
using ISegment = bp::segment_data<std::int32_t>;
using Diagram = bp::voronoi_diagram<double>;

constexpr double kScale = 1000.0;  // millimetres

// Snaps metres to integer millimetres relative to the boundary's lower-left corner.
struct Snap {
  Point2 origin;
  explicit Snap(const std::vector<Segment2>& boundary) {
    origin = Point2::Constant(std::numeric_limits<double>::infinity());
    Point2 hi = -origin;
    for (const Segment2& s : boundary) {
      origin = origin.cwiseMin(s.first).cwiseMin(s.second);
      hi = hi.cwiseMax(s.first).cwiseMax(s.second);
    }
    if (boundary.empty() || ((hi - origin) * kScale).maxCoeff() > 1.0e9)
      throw bad_input("site map spans more than 1,000 km (or is empty): too large for the roadmap's "
                      "millimetre coordinates");
  }
  IPoint to_int(const Point2& p) const {
    const Point2 q = (p - origin) * kScale;
    return IPoint(static_cast<std::int32_t>(std::llround(q.x())),
                  static_cast<std::int32_t>(std::llround(q.y())));
  }
  Point2 to_metres(double x, double y) const { return origin + Point2(x, y) / kScale; }
};

Point2 as_point(const IPoint& p) { return Point2(p.x(), p.y()); }

// The geometry of a cell's site, in millimetres.
struct Site {
  bool is_point = true;
  Point2 p, q;  // the point, or the segment p-q
  double dist(const Point2& x) const {
    return is_point ? (x - p).norm() : std::sqrt(point_segment_dist2(x, p, q));
  }
};

template <class Cell>
Site site_of(const Cell& cell, const std::vector<ISegment>& segments,
             const std::vector<IPoint>& points) {
  Site s;
  const std::size_t i = cell.source_index();
  switch (cell.source_category()) {
    case bp::SOURCE_CATEGORY_SINGLE_POINT: s.p = as_point(points[i]); break;
    case bp::SOURCE_CATEGORY_SEGMENT_START_POINT: s.p = as_point(bp::low(segments[i - points.size()])); break;
    case bp::SOURCE_CATEGORY_SEGMENT_END_POINT: s.p = as_point(bp::high(segments[i - points.size()])); break;
    default:
      s.is_point = false;
      s.p = as_point(bp::low(segments[i - points.size()]));
      s.q = as_point(bp::high(segments[i - points.size()]));
  }
  return s;
}

// Points of the parabola equidistant from `focus` and the line through the segment,
// between the projections of v0 and v1 onto it, at most `step` apart (all millimetres).
void parabola_points(const Site& point, const Site& segment, const Point2& v0, const Point2& v1,
                     double step, std::vector<Point2>& out) {
  const Point2 u = (segment.q - segment.p).normalized();
  const Point2 foot = segment.p + (point.p - segment.p).dot(u) * u;
  const double h = (point.p - foot).norm();
  out.push_back(v0);
  if (h > 1e-6) {
    const Point2 n = (point.p - foot) / h;
    const double x0 = (v0 - foot).dot(u), x1 = (v1 - foot).dot(u);
    auto at = [&](double x) { return Point2(foot + x * u + (x * x + h * h) / (2 * h) * n); };
    double len = 0;  // arc length, from 16 chords
    for (int k = 0; k < 16; ++k)
      len += (at(x0 + (x1 - x0) * (k + 1) / 16.0) - at(x0 + (x1 - x0) * k / 16.0)).norm();
    const int pieces = std::max(1, static_cast<int>(std::ceil(len / step)));
    for (int k = 1; k < pieces; ++k) out.push_back(at(x0 + (x1 - x0) * k / pieces));
  }
  out.push_back(v1);
}

VoronoiDiagram collect(const Diagram& vd, const Snap& snap, const std::vector<ISegment>& segments,
                       const std::vector<IPoint>& points, double arc_step, double min_clearance) {
  VoronoiDiagram out;
  out.sites = segments.size() + points.size();
  if (vd.vertices().empty()) return out;
  out.vertices.reserve(vd.vertices().size());
  for (const auto& v : vd.vertices()) out.vertices.push_back(snap.to_metres(v.x(), v.y()));
  const auto* first_vertex = &vd.vertices().front();
  const double min_mm = min_clearance * kScale, step_mm = arc_step * kScale;
  std::vector<Point2> pts;
  for (const auto& e : vd.edges()) {
    // Each edge once; secondary edges touch their own segment (clearance 0); infinite
    // edges leave the site's convex hull.
    if (&e > e.twin() || !e.is_primary() || !e.is_finite()) continue;
    const Site s0 = site_of(*e.cell(), segments, points);
    const Point2 v0(e.vertex0()->x(), e.vertex0()->y()), v1(e.vertex1()->x(), e.vertex1()->y());
    if (std::min(s0.dist(v0), s0.dist(v1)) < min_mm) continue;
    pts.clear();
    if (e.is_curved()) {
      const Site s1 = site_of(*e.twin()->cell(), segments, points);
      parabola_points(s0.is_point ? s0 : s1, s0.is_point ? s1 : s0, v0, v1, step_mm, pts);
    } else {
      pts = {v0, v1};
    }
    VoronoiEdge edge;
    edge.a = static_cast<std::uint32_t>(e.vertex0() - first_vertex);
    edge.b = static_cast<std::uint32_t>(e.vertex1() - first_vertex);
    edge.polyline.reserve(pts.size());
    edge.site_dist.reserve(pts.size());
    for (const Point2& p : pts) {
      edge.polyline.push_back(snap.to_metres(p.x(), p.y()));
      edge.site_dist.push_back(s0.dist(p) / kScale);
    }
    edge.polyline.front() = out.vertices[edge.a];
    edge.polyline.back() = out.vertices[edge.b];
    out.edges.push_back(std::move(edge));
  }
  return out;
}

}  // namespace

VoronoiDiagram segment_voronoi(const std::vector<Segment2>& boundary, double arc_step,
                               double min_clearance) {
  const Snap snap(boundary);
  std::vector<ISegment> snapped;
  snapped.reserve(boundary.size());
  for (const Segment2& s : boundary) {
    const IPoint a = snap.to_int(s.first), b = snap.to_int(s.second);
    if (a != b) snapped.emplace_back(a, b);
  }
  // Boost's segment Voronoi needs segments that meet only at endpoints: split crossings
  // (a keep-out across a building, a building across the site outline) and drop duplicates.
  std::vector<ISegment> split;
  bp::intersect_segments(split, snapped.begin(), snapped.end());
  auto key = [](const ISegment& s) {
    IPoint a = bp::low(s), b = bp::high(s);
    if (b < a) std::swap(a, b);
    return std::make_pair(std::make_pair(a.x(), a.y()), std::make_pair(b.x(), b.y()));
  };
  std::sort(split.begin(), split.end(),
            [&](const ISegment& x, const ISegment& y) { return key(x) < key(y); });
  split.erase(std::unique(split.begin(), split.end(),
                          [&](const ISegment& x, const ISegment& y) { return key(x) == key(y); }),
              split.end());
  split.erase(std::remove_if(split.begin(), split.end(),
                             [](const ISegment& s) { return bp::low(s) == bp::high(s); }),
              split.end());
  Diagram vd;
  bp::construct_voronoi(split.begin(), split.end(), &vd);
  return collect(vd, snap, split, {}, arc_step, min_clearance);
}

VoronoiDiagram point_voronoi(const std::vector<Segment2>& boundary, double spacing,
                             double min_clearance) {
  const Snap snap(boundary);
  std::vector<IPoint> points;
  for (const Segment2& s : boundary) {
    const double len = (s.second - s.first).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / spacing)));
    for (int k = 0; k <= n; ++k)
      points.push_back(snap.to_int(s.first + (s.second - s.first) * (static_cast<double>(k) / n)));
  }
  std::sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end()), points.end());
  Diagram vd;
  bp::construct_voronoi(points.begin(), points.end(), &vd);
  return collect(vd, snap, {}, points, 0, min_clearance);
}

}  // namespace vantage::planning
