// Building the planning scene: boundary extraction, edge splitting and the R-trees
// (Boost.Geometry stays in the .cpp files and visibility's callers see plain indices).
#include "vantage/planning/planning_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <boost/iterator/function_output_iterator.hpp>

#include "geometry2.hpp"
#include "rtree2.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::planning {

namespace {

BBox box_around(const Point2& p, double r) {
  return BBox(BPoint(p.x() - r, p.y() - r), BPoint(p.x() + r, p.y() + r));
}

double signed_area(const Ring2& ring) {
  double a = 0;
  for (std::size_t i = 0, n = ring.size(); i < n; ++i) a += cross(ring[i], ring[(i + 1) % n]);
  return 0.5 * a;
}

struct PolygonRef {
  const Polygon2* poly;
  BBox box;
};

BBox ring_box(const Ring2& ring) {
  BBox b = box_of(ring.front(), ring.front());
  for (const Point2& p : ring) bg::expand(b, BPoint(p.x(), p.y()));
  return b;
}

// Where segment i must be split so that no other edge crosses or touches its interior.
std::vector<double> split_params(const BoundaryEdge& e, const std::vector<BoundaryEdge>& all,
                                 const std::vector<std::uint32_t>& near, std::uint32_t self) {
  std::vector<double> ts;
  const Point2 d1 = e.b - e.a;
  const double tol_t = 1e-9 / e.length;
  auto keep = [&](double t) {
    if (t > tol_t && t < 1 - tol_t) ts.push_back(t);
  };
  for (std::uint32_t j : near) {
    if (j == self) continue;
    const BoundaryEdge& o = all[j];
    const Point2 d2 = o.b - o.a;
    const double den = cross(d1, d2);
    const Point2 w = o.a - e.a;
    if (std::abs(den) > 1e-12 * e.length * o.length) {
      const double t = cross(w, d2) / den, u = cross(w, d1) / den;
      const double tol_u = 1e-9 / o.length;
      if (u >= -tol_u && u <= 1 + tol_u) keep(t);
    } else if (std::abs(cross(w, d1)) / e.length < 1e-9) {  // collinear overlap
      keep(w.dot(d1) / (e.length * e.length));
      keep((o.b - e.a).dot(d1) / (e.length * e.length));
    }
  }
  std::sort(ts.begin(), ts.end());
  return ts;
}

/// split_params of every edge against the others near it (an R-tree over the edges).
std::vector<std::vector<double>> split_points(const std::vector<BoundaryEdge>& edges) {
  std::vector<Value> boxes;
  boxes.reserve(edges.size());
  for (std::uint32_t i = 0; i < edges.size(); ++i) boxes.emplace_back(box_of(edges[i].a, edges[i].b), i);
  const Tree tree(boxes.begin(), boxes.end());
  std::vector<std::vector<double>> out(edges.size());
  std::vector<std::uint32_t> near;
  for (std::uint32_t i = 0; i < edges.size(); ++i) {
    near.clear();
    tree.query(bgi::intersects(boxes[i].first),
               boost::make_function_output_iterator([&](const Value& v) { near.push_back(v.second); }));
    out[i] = split_params(edges[i], edges, near, i);
  }
  return out;
}

/// Metres: two boundary edges closer than this along their common line are one wall.
constexpr double kCoincident = 1e-3;

/// The edges without the pieces an earlier edge already covers facing the same way (free
/// space on the same side): walls drawn as an obstacle ring around the site polygon, or
/// two features sharing an edge, are one wall to cover, not two of which one is hidden
/// behind the other for ever (issue 15, 6(a)). Opposite-facing copies (a building that
/// touches the site's edge) both stay: neither faces the free space the other does.
std::vector<BoundaryEdge> without_coincident_copies(std::vector<BoundaryEdge> edges) {
  std::vector<Value> boxes;
  boxes.reserve(edges.size());
  for (std::uint32_t i = 0; i < edges.size(); ++i) {
    boxes.emplace_back(box_of(edges[i].a, edges[i].b, kCoincident), i);
  }
  const Tree tree(boxes.begin(), boxes.end());
  std::vector<BoundaryEdge> out;
  out.reserve(edges.size());
  std::vector<std::pair<double, double>> taken;  // metres along edge i an earlier edge covers
  for (std::uint32_t i = 0; i < edges.size(); ++i) {
    const BoundaryEdge& e = edges[i];
    taken.clear();
    tree.query(bgi::intersects(boxes[i].first), boost::make_function_output_iterator([&](const Value& v) {
                 const BoundaryEdge& o = edges[v.second];
                 if (v.second >= i || o.dir.dot(e.dir) <= 0) return;
                 const auto off = [&](const Point2& p) { return std::abs(cross(e.dir, p - e.a)); };
                 if (off(o.a) > kCoincident || off(o.b) > kCoincident) return;
                 const double s0 = std::max(0.0, e.dir.dot(o.a - e.a)), s1 = std::min(e.length, e.dir.dot(o.b - e.a));
                 if (s1 - s0 > kCoincident) taken.emplace_back(s0, s1);
               }));
    if (taken.empty()) {
      out.push_back(e);
      continue;
    }
    std::sort(taken.begin(), taken.end());
    double from = 0;  // what is left: [0, length] less the union of `taken`
    auto keep = [&](double s0, double s1) {
      if (s1 - s0 <= kCoincident) return;
      BoundaryEdge piece = e;
      piece.a = e.a + s0 * e.dir;
      piece.b = e.a + s1 * e.dir;
      piece.length = s1 - s0;
      out.push_back(piece);
    };
    for (const auto& [s0, s1] : taken) {
      keep(from, s0);
      from = std::max(from, s1);
    }
    keep(from, e.length);
  }
  return out;
}

/// A building or obstacle polygon that rays cannot enter, and the feature it comes from.
struct Solid {
  const Polygon2* polygon;
  std::int32_t feature;
};

/// The edges less their pieces buried in another building or obstacle: the side of the
/// piece that should face free space lies inside a solid, so no scanner can image it.
/// Overlapping footprints are then one solid, and a wall two touching buildings share
/// (each edge facing into the other) dissolves (issue 15, 6(b)). Edges are split where
/// other edges cross or touch them; the pieces left of one edge are merged again.
std::vector<BoundaryEdge> without_buried_pieces(const std::vector<BoundaryEdge>& edges,
                                                const std::vector<Solid>& solids) {
  if (solids.empty()) return edges;
  std::vector<Value> boxes;
  for (std::uint32_t i = 0; i < solids.size(); ++i) boxes.emplace_back(ring_box(solids[i].polygon->outer), i);
  const Tree solid_tree(boxes.begin(), boxes.end());
  const std::vector<std::vector<double>> splits = split_points(edges);
  auto buried = [&](const BoundaryEdge& e, const Point2& on) {
    const Point2 probe = on + kCoincident * e.normal;
    bool in = false;
    solid_tree.query(bgi::intersects(BPoint(probe.x(), probe.y())) && bgi::satisfies([&](const Value& v) {
                       const Solid& s = solids[v.second];
                       return !in && s.feature != e.feature && inside(*s.polygon, probe);
                     }),
                     boost::make_function_output_iterator([&](const Value&) { in = true; }));
    return in;
  };
  std::vector<BoundaryEdge> out;
  out.reserve(edges.size());
  for (std::uint32_t i = 0; i < edges.size(); ++i) {
    const BoundaryEdge& e = edges[i];
    std::vector<double> ts = splits[i];
    ts.push_back(1);
    double prev = 0, kept_from = -1;  // kept_from >= 0: a run of kept pieces from there
    auto close_run = [&](double to) {
      if (kept_from < 0) return;
      BoundaryEdge piece = e;
      piece.a = e.a + kept_from * (e.b - e.a);
      piece.b = e.a + to * (e.b - e.a);
      piece.length = (to - kept_from) * e.length;
      if (piece.length > 1e-9) out.push_back(piece);
      kept_from = -1;
    };
    for (double t : ts) {
      if ((t - prev) * e.length <= 1e-9) continue;
      if (buried(e, e.a + 0.5 * (prev + t) * (e.b - e.a))) {
        close_run(prev);
      } else if (kept_from < 0) {
        kept_from = prev;
      }
      prev = t;
    }
    close_run(1);
  }
  return out;
}

}  // namespace

struct PlanningScene::Index {
  Tree blocking;   // BlockingSegment boxes
  Tree clearance;  // obstacle, keep-out and site edges
  std::vector<std::pair<Point2, Point2>> clearance_segments;
  Tree regions;  // obstacle and keep-out polygons
  std::vector<const Polygon2*> region_polygons;
  std::vector<Polygon2> sites;  // normalized site polygons (may be generated)
  std::vector<Polygon2> owned;  // normalized obstacle and keep-out polygons
};

PlanningScene::PlanningScene(const SiteMap& map, double robot_radius, double site_margin)
    : robot_radius_(robot_radius), index_(std::make_unique<Index>()) {
  Index& ix = *index_;
  // Normalize orientation (outer CCW, holes CW) rather than trust the input.
  auto normalized = [](const Polygon2& p) {
    Polygon2 q = p;
    if (signed_area(q.outer) < 0) std::reverse(q.outer.begin(), q.outer.end());
    for (Ring2& h : q.holes)
      if (signed_area(h) > 0) std::reverse(h.begin(), h.end());
    return q;
  };
  auto add_ring_edges = [&](const Ring2& ring, std::int32_t feature, bool reverse, bool wall) {
    const std::size_t n = ring.size();
    for (std::size_t i = 0; i < n; ++i) {
      Point2 a = ring[i], b = ring[(i + 1) % n];
      if (reverse) std::swap(a, b);
      const double len = (b - a).norm();
      if (!(len > 1e-9)) continue;
      BoundaryEdge e;
      e.a = a;
      e.b = b;
      e.length = len;
      e.dir = (b - a) / len;
      e.normal = Point2(-e.dir.y(), e.dir.x());
      e.feature = feature;
      e.site_wall = wall;
      edges_.push_back(e);
    }
  };
  auto add_clearance = [&](const Polygon2& p) {
    auto ring = [&](const Ring2& r) {
      for (std::size_t i = 0, n = r.size(); i < n; ++i)
        ix.clearance_segments.emplace_back(r[i], r[(i + 1) % n]);
    };
    ring(p.outer);
    for (const Ring2& h : p.holes) ring(h);
  };

  bool any_feature = false;
  Point2 lo = Point2::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  ix.owned.reserve(map.features.size());
  std::vector<std::size_t> owned_feature;  // the feature of each of ix.owned
  for (std::size_t f = 0; f < map.features.size(); ++f) {
    const MapFeature& mf = map.features[f];
    if (mf.polygon.outer.size() < 3) continue;
    for (const Point2& p : mf.polygon.outer) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    any_feature = true;
    const auto fi = static_cast<std::int32_t>(f);
    switch (mf.kind) {
      case FeatureKind::site: {
        ix.sites.push_back(normalized(mf.polygon));
        const bool wall = !mf.generated && mf.id != "auto-site";
        if (wall) {
          add_ring_edges(ix.sites.back().outer, fi, false, true);
          for (const Ring2& h : ix.sites.back().holes) add_ring_edges(h, fi, false, true);
        }
        add_clearance(ix.sites.back());
        break;
      }
      case FeatureKind::building:
      case FeatureKind::obstacle:
      case FeatureKind::keepout: {
        ix.owned.push_back(normalized(mf.polygon));
        owned_feature.push_back(f);
        const Polygon2& q = ix.owned.back();
        if (mf.kind != FeatureKind::keepout) {
          add_ring_edges(q.outer, fi, true, false);
          for (const Ring2& h : q.holes) add_ring_edges(h, fi, true, false);
        }
        add_clearance(q);
        ix.region_polygons.push_back(&q);
        break;
      }
      case FeatureKind::region:
        break;
    }
  }
  if (edges_.empty())
    throw bad_input("site map has no buildings, obstacles or site outline: nothing to cover",
                    ErrorLocation{map.source_path});
  if (ix.sites.empty() && any_feature) {  // the seed's default: bounding box grown by range
    const Point2 m = Point2::Constant(site_margin);
    Polygon2 box;
    box.outer = {lo - m, Point2(hi.x() + m.x(), lo.y() - m.y()), hi + m,
                 Point2(lo.x() - m.x(), hi.y() + m.y())};
    ix.sites.push_back(box);
    add_clearance(ix.sites.back());
  }
  site_min_ = Point2::Constant(std::numeric_limits<double>::infinity());
  site_max_ = -site_min_;
  for (const Polygon2& s : ix.sites)
    for (const Point2& p : s.outer) {
      site_min_ = site_min_.cwiseMin(p);
      site_max_ = site_max_.cwiseMax(p);
    }
  std::vector<Solid> solids;
  for (const Polygon2& q : ix.owned) {
    const auto f = static_cast<std::int32_t>(owned_feature[&q - ix.owned.data()]);
    if (map.features[static_cast<std::size_t>(f)].kind != FeatureKind::keepout) solids.push_back({&q, f});
  }
  edges_ = without_buried_pieces(without_coincident_copies(std::move(edges_)), solids);
  for (const BoundaryEdge& e : edges_) boundary_length_ += e.length;

  // Split edges where others cross or touch them.
  const std::vector<std::vector<double>> splits = split_points(edges_);
  for (std::uint32_t i = 0; i < edges_.size(); ++i) {
    const BoundaryEdge& e = edges_[i];
    double prev = 0;
    for (double t : splits[i]) {
      if ((t - prev) * e.length > 1e-9)
        segments_.push_back(
            {e.a + prev * (e.b - e.a), e.a + t * (e.b - e.a), i, prev * e.length, t * e.length});
      prev = t;
    }
    segments_.push_back({e.a + prev * (e.b - e.a), e.b, i, prev * e.length, e.length});
  }

  std::vector<Value> values;
  values.reserve(segments_.size());
  for (std::uint32_t i = 0; i < segments_.size(); ++i)
    values.emplace_back(box_of(segments_[i].a, segments_[i].b), i);
  ix.blocking = Tree(values.begin(), values.end());
  values.clear();
  for (std::uint32_t i = 0; i < ix.clearance_segments.size(); ++i)
    values.emplace_back(box_of(ix.clearance_segments[i].first, ix.clearance_segments[i].second), i);
  ix.clearance = Tree(values.begin(), values.end());
  values.clear();
  for (std::uint32_t i = 0; i < ix.region_polygons.size(); ++i)
    values.emplace_back(ring_box(ix.region_polygons[i]->outer), i);
  ix.regions = Tree(values.begin(), values.end());
}

PlanningScene::PlanningScene(const SiteMap& map, double robot_radius, double site_margin,
                             std::function<bool(const Point2&)> reachable)
    : PlanningScene(map, robot_radius, site_margin) {
  reachable_ = std::move(reachable);
}

PlanningScene::~PlanningScene() = default;
PlanningScene::PlanningScene(PlanningScene&&) noexcept = default;
PlanningScene& PlanningScene::operator=(PlanningScene&&) noexcept = default;

bool PlanningScene::is_free(const Point2& p) const {
  const Index& ix = *index_;
  bool in_site = false;
  for (const Polygon2& s : ix.sites) in_site = in_site || inside(s, p);
  if (!in_site) return false;
  bool blocked = false;
  ix.regions.query(bgi::intersects(BPoint(p.x(), p.y())) && bgi::satisfies([&](const Value& v) {
                     return !blocked && inside(*ix.region_polygons[v.second], p);
                   }),
                   boost::make_function_output_iterator([&](const Value&) { blocked = true; }));
  if (blocked || robot_radius_ <= 0) return !blocked;
  const double r2 = robot_radius_ * robot_radius_;
  ix.clearance.query(
      bgi::intersects(box_around(p, robot_radius_)) && bgi::satisfies([&](const Value& v) {
        const auto& s = ix.clearance_segments[v.second];
        return !blocked && point_segment_dist2(p, s.first, s.second) < r2;
      }),
      boost::make_function_output_iterator([&](const Value&) { blocked = true; }));
  return !blocked && (!reachable_ || reachable_(p));
}

bool PlanningScene::line_of_sight(const Point2& p, const Point2& q) const {
  const Point2 d = q - p;
  const Point2 end = q - 1e-7 * d / std::max(d.norm(), 1e-12);
  auto crosses = [&](const BlockingSegment& s) {
    const double d1 = cross(end - p, s.a - p), d2 = cross(end - p, s.b - p);
    const double d3 = cross(s.b - s.a, p - s.a), d4 = cross(s.b - s.a, end - s.a);
    return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
  };
  bool blocked = false;
  index_->blocking.query(
      bgi::intersects(box_of(p, end)) &&
          bgi::satisfies([&](const Value& v) { return !blocked && crosses(segments_[v.second]); }),
      boost::make_function_output_iterator([&](const Value&) { blocked = true; }));
  return !blocked;
}

void PlanningScene::segments_near(const Point2& p, double radius,
                                  std::vector<std::uint32_t>& out) const {
  out.clear();
  index_->blocking.query(
      bgi::intersects(box_around(p, radius)),
      boost::make_function_output_iterator([&](const Value& v) { out.push_back(v.second); }));
}

}  // namespace vantage::planning
