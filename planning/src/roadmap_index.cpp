// The roadmap's R-trees (Boost.Geometry) for clearance, region and nearest-vertex
// queries; see roadmap_index.hpp.
#include "roadmap_index.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

#include <boost/iterator/function_output_iterator.hpp>

#include "geometry2.hpp"
#include "rtree2.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::planning {

namespace {

using PointValue = std::pair<BPoint, std::uint32_t>;
using PointTree = bgi::rtree<PointValue, bgi::quadratic<16>>;

bool segments_cross(const Point2& a, const Point2& b, const Point2& c, const Point2& d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

}  // namespace

double segment_segment_dist(const Point2& a, const Point2& b, const Point2& c, const Point2& d) {
  if (segments_cross(a, b, c, d)) return 0;
  const double m = std::min(std::min(point_segment_dist2(a, c, d), point_segment_dist2(b, c, d)),
                            std::min(point_segment_dist2(c, a, b), point_segment_dist2(d, a, b)));
  return std::sqrt(m);
}

struct Roadmap::Index::Trees {
  Tree segments;
  Tree regions;
  PointTree vertices;
};

Roadmap::Index::Index(const SiteMap& map) : trees_(std::make_unique<Trees>()) {
  auto add_rings = [&](const Polygon2& p) {
    auto ring = [&](const Ring2& r) {
      for (std::size_t i = 0, n = r.size(); i < n; ++i)
        if ((r[(i + 1) % n] - r[i]).norm() > 1e-9) segments_.emplace_back(r[i], r[(i + 1) % n]);
    };
    ring(p.outer);
    for (const Ring2& h : p.holes) ring(h);
  };
  owned_.reserve(map.features.size());
  for (std::size_t f = 0; f < map.features.size(); ++f) {
    const MapFeature& mf = map.features[f];
    feature_names_.push_back(to_string(mf.kind) +
                             (mf.id.empty() ? std::string() : " '" + mf.id + "'") + " (feature " +
                             std::to_string(mf.source_index) + ")");
    if (mf.polygon.outer.size() < 3 || mf.kind == FeatureKind::region) continue;
    add_rings(mf.polygon);
    if (mf.kind == FeatureKind::site) {
      sites_.push_back(mf.polygon);
      continue;
    }
    owned_.push_back(mf.polygon);
    regions_.push_back(&owned_.back());
    region_feature_.push_back(static_cast<std::int64_t>(f));
    region_keepout_.push_back(mf.kind == FeatureKind::keepout);
  }
  if (sites_.empty())
    throw bad_input("site map has no site feature: the roadmap needs the site outline",
                    ErrorLocation{map.source_path});
  std::vector<Value> values;
  values.reserve(segments_.size());
  for (std::uint32_t i = 0; i < segments_.size(); ++i)
    values.emplace_back(box_of(segments_[i].first, segments_[i].second), i);
  trees_->segments = Tree(values.begin(), values.end());
  values.clear();
  for (std::uint32_t i = 0; i < regions_.size(); ++i) {
    BBox b = box_of(regions_[i]->outer.front(), regions_[i]->outer.front());
    for (const Point2& p : regions_[i]->outer) bg::expand(b, BPoint(p.x(), p.y()));
    values.emplace_back(b, i);
  }
  trees_->regions = Tree(values.begin(), values.end());
}

Roadmap::Index::~Index() = default;

double Roadmap::Index::clearance(const Point2& p) const {
  // The k nearest boxes, k growing: a box's distance is a lower bound of its segment's,
  // so the answer is final once it is no farther than the farthest box returned.
  const BPoint q(p.x(), p.y());
  std::vector<Value> near;
  for (unsigned k = 8;; k *= 4) {
    near.clear();
    trees_->segments.query(bgi::nearest(q, k), std::back_inserter(near));
    double best2 = std::numeric_limits<double>::infinity(), far2 = 0;
    for (const Value& v : near) {
      const Segment2& s = segments_[v.second];
      best2 = std::min(best2, point_segment_dist2(p, s.first, s.second));
      far2 = std::max(far2, bg::comparable_distance(q, v.first));
    }
    if (near.size() < k || best2 <= far2) return std::sqrt(best2);
  }
}

double Roadmap::Index::clearance(const Point2& p, const Point2& q, double ub) const {
  double best = ub;
  trees_->segments.query(bgi::intersects(box_of(p, q, ub)),
                         boost::make_function_output_iterator([&](const Value& v) {
                           const Segment2& s = segments_[v.second];
                           best = std::min(best, segment_segment_dist(p, q, s.first, s.second));
                         }));
  return best;
}

bool Roadmap::Index::segment_clear(const Point2& p, const Point2& q, double radius) const {
  // A long segment is tested in pieces, so that each R-tree box stays small.
  const double len = (q - p).norm();
  if (len > 8.0) {
    const int pieces = static_cast<int>(std::ceil(len / 8.0));
    for (int k = 0; k < pieces; ++k)
      if (!segment_clear(p + (q - p) * (static_cast<double>(k) / pieces),
                         p + (q - p) * (static_cast<double>(k + 1) / pieces), radius))
        return false;
    return true;
  }
  bool blocked = false;
  trees_->segments.query(
      bgi::intersects(box_of(p, q, radius)) && bgi::satisfies([&](const Value& v) {
        const Segment2& s = segments_[v.second];
        return !blocked && segment_segment_dist(p, q, s.first, s.second) < radius;
      }),
      boost::make_function_output_iterator([&](const Value&) { blocked = true; }));
  return !blocked;
}

Region Roadmap::Index::classify(const Point2& p, std::int64_t* feature) const {
  bool in_site = false;
  for (const Polygon2& s : sites_) in_site = in_site || inside(s, p);
  if (!in_site) return Region::outside_site;
  std::int64_t hit = -1;
  trees_->regions.query(bgi::intersects(BPoint(p.x(), p.y())) &&
                            bgi::satisfies([&](const Value& v) {
                              return hit < 0 && inside(*regions_[v.second], p);
                            }),
                        boost::make_function_output_iterator(
                            [&](const Value& v) { hit = static_cast<std::int64_t>(v.second); }));
  if (hit < 0) return Region::free;
  if (feature) *feature = region_feature_[static_cast<std::size_t>(hit)];
  return region_keepout_[static_cast<std::size_t>(hit)] ? Region::keepout : Region::obstacle;
}

void Roadmap::Index::set_vertices(const std::vector<Point2>& vertices) {
  std::vector<PointValue> values;
  values.reserve(vertices.size());
  for (std::uint32_t i = 0; i < vertices.size(); ++i)
    values.emplace_back(BPoint(vertices[i].x(), vertices[i].y()), i);
  trees_->vertices = PointTree(values.begin(), values.end());
}

void Roadmap::Index::nearest_vertices(const Point2& p,
                                      const std::function<bool(std::uint32_t)>& visit) const {
  // Batches of k nearest, k growing; each batch sorted by distance, the vertices of the
  // previous batches skipped.
  const std::size_t n = trees_->vertices.size();
  const BPoint q(p.x(), p.y());
  std::vector<PointValue> near;
  for (std::size_t done = 0, k = 16; done < n; k *= 4) {
    near.clear();
    trees_->vertices.query(bgi::nearest(q, static_cast<unsigned>(std::min(k, n))),
                           std::back_inserter(near));
    std::sort(near.begin(), near.end(), [&](const PointValue& a, const PointValue& b) {
      const double da = bg::comparable_distance(q, a.first), db = bg::comparable_distance(q, b.first);
      return da != db ? da < db : a.second < b.second;
    });
    for (std::size_t i = done; i < near.size(); ++i)
      if (visit(near[i].second)) return;
    done = near.size();
  }
}

std::string Roadmap::Index::feature_name(std::int64_t feature) const {
  return feature >= 0 && static_cast<std::size_t>(feature) < feature_names_.size()
             ? feature_names_[static_cast<std::size_t>(feature)]
             : std::string("feature ") + std::to_string(feature);
}

}  // namespace vantage::planning
