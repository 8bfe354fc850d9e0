// Rotational sweep visibility (seed section 4.1, reference [18]).
#include "vantage/planning/visibility.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry2.hpp"

namespace vantage::planning {

namespace {

// A front-facing segment relative to the sweep origin: cross(a, b) > 0, so it runs
// counter-clockwise around the origin, which lies to its left.
struct Oriented {
  Point2 a, b;
  std::int32_t seg;
};

// Sign of v with a tolerance relative to scale2 (the squared magnitude of its factors).
int sign_tol(double v, double scale2) { return v * v <= 1e-22 * scale2 ? 0 : (v > 0 ? 1 : -1); }

// Whether s1 is nearer than s2 on the rays that cross both. Segments meet only at
// endpoints, so one of them lies entirely on one side of the other's line; the one on
// the origin's (left) side is in front.
bool in_front(const Oriented& s1, const Oriented& s2) {
  const Point2 d1 = s1.b - s1.a;
  const Point2 u = s2.a - s1.a, v = s2.b - s1.a;
  const double n1 = d1.squaredNorm();
  const int ou = sign_tol(cross(d1, u), n1 * u.squaredNorm());
  const int ov = sign_tol(cross(d1, v), n1 * v.squaredNorm());
  if (ou * ov >= 0) {
    if (ou + ov != 0) return ou + ov < 0;  // s2 beyond s1's line
  } else {
    const Point2 d2 = s2.b - s2.a;
    const Point2 p = s1.a - s2.a, q = s1.b - s2.a;
    const double n2 = d2.squaredNorm();
    const int op = sign_tol(cross(d2, p), n2 * p.squaredNorm());
    const int oq = sign_tol(cross(d2, q), n2 * q.squaredNorm());
    if (op + oq != 0) return op + oq > 0;  // s1 on the origin's side of s2's line
  }
  return s1.seg < s2.seg;  // collinear: any fixed order
}

struct Event {
  double key;
  std::uint32_t k;
  bool end;
};

// Edge parameter (0..1 from seg.a) where the ray along d hits the segment's line.
double ray_param(const Point2& d, const Point2& a, const Point2& b) {
  return std::clamp(cross(d, a) / cross(d, a - b), 0.0, 1.0);
}

}  // namespace

VisibilityFan visibility_fan(const PlanningScene& scene, const Point2& origin, double range,
                             SegmentSearch search) {
  const auto& segs = scene.segments();
  std::vector<std::uint32_t> ids;
  if (search == SegmentSearch::rtree) {
    scene.segments_near(origin, range, ids);
  } else {
    ids.resize(segs.size());
    for (std::uint32_t i = 0; i < ids.size(); ++i) ids[i] = i;
  }
  std::vector<Oriented> act;
  std::vector<Event> events;
  std::vector<char> wraps;
  act.reserve(ids.size());
  events.reserve(2 * ids.size());
  const double range2 = range * range;
  for (std::uint32_t id : ids) {
    const BlockingSegment& s = segs[id];
    if (search == SegmentSearch::rtree && point_segment_dist2(origin, s.a, s.b) > range2) continue;
    // Free space is left of a -> b, so cross(a, b) > 0 exactly when the origin is on the
    // free side. A back face (or one seen edge-on) of a closed ring is hidden behind
    // that ring's front faces from any point of free space: leave it out.
    const Point2 a = s.a - origin, b = s.b - origin;
    const double c = cross(a, b);
    if (c * c <= 1e-24 * a.squaredNorm() * b.squaredNorm()) continue;
    if (c < 0) continue;
    const double ka = pseudo_angle(a);
    double kb = pseudo_angle(b);
    if (kb == 0) kb = 4;
    if (ka == kb) continue;  // no angular extent at double precision
    const auto k = static_cast<std::uint32_t>(act.size());
    act.push_back({a, b, static_cast<std::int32_t>(id)});
    wraps.push_back(ka > kb);  // crosses the +x ray where the sweep starts
    events.push_back({ka, k, false});
    events.push_back({kb, k, true});
  }
  std::sort(events.begin(), events.end(), [](const Event& x, const Event& y) {
    return x.key != y.key ? x.key < y.key : x.end > y.end;  // ends first at a tie
  });

  // The sweep status: the segments the ray crosses, nearest first. It holds a few
  // dozen at most, so a sorted vector beats a tree.
  auto cmp = [&act](std::uint32_t i, std::uint32_t j) {
    return i != j && in_front(act[i], act[j]);
  };
  std::vector<std::uint32_t> status;
  auto insert = [&](std::uint32_t k) {
    status.insert(std::upper_bound(status.begin(), status.end(), k, cmp), k);
  };
  for (std::uint32_t k = 0; k < act.size(); ++k)
    if (wraps[k]) insert(k);

  VisibilityFan fan;
  fan.origin = origin;
  fan.keys.push_back(0);
  fan.dirs.emplace_back(1, 0);
  auto emit = [&](double key, const Point2& dir) {
    const std::int32_t t = status.empty() ? -1 : act[status.front()].seg;
    if (!fan.top.empty() && fan.top.back() == t) {
      fan.keys.back() = key;
      fan.dirs.back() = dir;
    } else {
      fan.top.push_back(t);
      fan.keys.push_back(key);
      fan.dirs.push_back(dir);
    }
  };
  double cur = 0;
  for (const Event& e : events) {
    if (e.key > cur) {
      emit(e.key, e.end ? act[e.k].b : act[e.k].a);
      cur = e.key;
    }
    if (e.end) {
      status.erase(std::find(status.begin(), status.end(), e.k));
    } else {
      insert(e.k);
    }
  }
  emit(4, Point2(1, 0));
  return fan;
}

double ray_distance(const PlanningScene& scene, const VisibilityFan& fan, const Point2& dir) {
  const double key = pseudo_angle(dir);
  auto it = std::upper_bound(fan.keys.begin(), fan.keys.end(), key);
  const std::size_t i = std::min<std::size_t>(
      static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - fan.keys.begin() - 1, 0)),
      fan.top.size() - 1);
  if (fan.top[i] < 0) return std::numeric_limits<double>::infinity();
  const BlockingSegment& s = scene.segments()[static_cast<std::size_t>(fan.top[i])];
  const Point2 a = s.a - fan.origin, b = s.b - fan.origin;
  const double den = cross(dir, a - b);
  if (den == 0) return std::numeric_limits<double>::infinity();
  const double t = cross(dir, a) / den;
  return (a + t * (b - a)).norm();
}

std::vector<EdgePiece> visible_pieces(const PlanningScene& scene, const VisibilityFan& fan) {
  std::vector<EdgePiece> out;
  out.reserve(fan.top.size());
  for (std::size_t i = 0; i < fan.top.size(); ++i) {
    if (fan.top[i] < 0) continue;
    const BlockingSegment& s = scene.segments()[static_cast<std::size_t>(fan.top[i])];
    const Point2 a = s.a - fan.origin, b = s.b - fan.origin;
    const double t0 = ray_param(fan.dirs[i], a, b), t1 = ray_param(fan.dirs[i + 1], a, b);
    const double u0 = s.s_a + std::min(t0, t1) * (s.s_b - s.s_a);
    const double u1 = s.s_a + std::max(t0, t1) * (s.s_b - s.s_a);
    out.push_back({s.edge, u0, u1});
  }
  normalize_pieces(out);
  return out;
}

std::vector<EdgePiece> scanned_boundary(const PlanningScene& scene, const Point2& p,
                                        const ScannerModel& model, SegmentSearch search) {
  const VisibilityFan fan = visibility_fan(scene, p, model.max_range, search);
  std::vector<EdgePiece> out;
  ScanWindow window;
  std::int64_t window_edge = -1;
  for (const EdgePiece& piece : visible_pieces(scene, fan)) {
    if (piece.edge != window_edge) {
      window = scan_window(p, scene.edges()[piece.edge], model);
      window_edge = piece.edge;
    }
    clip_to_window(piece.edge, piece.lo, piece.hi, window, out);
  }
  return out;
}

}  // namespace vantage::planning
