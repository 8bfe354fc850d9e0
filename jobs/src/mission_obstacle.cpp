// What the robot learns when an unmapped obstacle blocks its path: it looks at it with a
// coarse sweep of its scanner and puts the obstacle's footprint (the convex hull of the
// returns at body height connected to the point that blocked it, grown by the stopping
// distance) on the map, so that the replanned path keeps clear of all of it, not only of
// the point it touched.
#include "mission_obstacle.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "mission_localize.hpp"

namespace vantage::jobs::mission {

namespace {


double cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

/// The returns of one cluster: those linked (within `link` metres, in the plane) to the
/// return nearest `seed`. Grid hashing keeps it linear in the number of returns.
std::vector<Point2> cluster_around(const std::vector<Point2>& pts, const Point2& seed, double link) {
  if (pts.empty()) return {};
  auto key = [link](const Point2& p) {
    const auto ix = static_cast<std::int64_t>(std::floor(p.x() / link));
    const auto iy = static_cast<std::int64_t>(std::floor(p.y() / link));
    return (ix << 32) ^ (iy & 0xffffffff);
  };
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells;
  for (std::size_t i = 0; i < pts.size(); ++i) cells[key(pts[i])].push_back(i);
  std::size_t first = 0;
  for (std::size_t i = 1; i < pts.size(); ++i)
    if ((pts[i] - seed).squaredNorm() < (pts[first] - seed).squaredNorm()) first = i;
  if ((pts[first] - seed).norm() > 2 * link) return {};
  std::vector<char> taken(pts.size(), 0);
  std::vector<std::size_t> stack{first};
  taken[first] = 1;
  std::vector<Point2> out;
  while (!stack.empty()) {
    const Point2 p = pts[stack.back()];
    stack.pop_back();
    out.push_back(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy) {
        const auto it = cells.find(key(p + Point2(dx * link, dy * link)));
        if (it == cells.end()) continue;
        for (std::size_t j : it->second)
          if (!taken[j] && (pts[j] - p).norm() <= link) {
            taken[j] = 1;
            stack.push_back(j);
          }
      }
  }
  return out;
}

}  // namespace

Ring2 convex_hull(std::vector<Point2> pts) {
  std::sort(pts.begin(), pts.end(), [](const Point2& a, const Point2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  Ring2 hull(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {  // lower chain
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, lower = k + 1; i-- > 0;) {  // upper chain
    while (k >= lower && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);  // the last point repeats the first
  return hull;
}

Ring2 grow_convex(const Ring2& hull, double margin) {
  // The Minkowski sum with a regular octagon circumscribing the disc of radius `margin`.
  std::vector<Point2> pts;
  const double r = margin / std::cos(M_PI / 8);
  for (const Point2& p : hull)
    for (int k = 0; k < 8; ++k) pts.push_back(p + r * Point2(std::cos(k * M_PI / 4 + M_PI / 8), std::sin(k * M_PI / 4 + M_PI / 8)));
  return convex_hull(std::move(pts));
}

std::vector<Point2> look_at_body_height(Context& ctx) {
  hw::ScanSettings look;
  look.h_resolution = look.v_resolution = 1.0 * M_PI / 180;
  look.v_min = -35 * M_PI / 180;
  look.v_max = 10 * M_PI / 180;
  look.max_range = ctx.request.config.obstacles.sense_range_m;
  look.max_grazing = 89 * M_PI / 180;
  look.intensity = false;
  look.duration = 2.0;
  return returns_at_body_height(ctx, ctx.robot->scanner().scan(look), look.max_range);
}

std::vector<Point2> returns_at_body_height(const Context& ctx, const hw::ScanResult& scan, double reach,
                                           double above) {
  const hw::SimConfig& cfg = ctx.robot_cfg;
  const Pose T = ctx.localizer->scan_pose().T_world_scan;
  const double ground = T.translation().z() - cfg.scanner_height;
  std::vector<Point2> out;
  for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
    const Eigen::Vector3d p = T * scan.cloud.point(i).cast<double>();
    const double h = p.z() - ground;
    if (h >= (above >= 0 ? above : cfg.clearance + 0.05) && h <= cfg.body_height && (p - T.translation()).head<2>().norm() <= reach)
      out.push_back(p.head<2>());
  }
  return out;
}

double map_margin(const MissionConfig::Obstacles& c, const Eigen::Matrix2d& position_covariance) {
  const Eigen::Matrix2d& S = position_covariance;  // its largest eigenvalue, in closed form
  const double half = (S(0, 0) - S(1, 1)) / 2, largest = (S(0, 0) + S(1, 1)) / 2 + std::hypot(half, S(0, 1));
  const double sigma = std::sqrt(std::max(0.0, largest));
  return std::clamp(3 * sigma, std::min(kOnWall, c.map_margin_m), c.map_margin_m);
}

Ring2 clip_convex(const Ring2& ring, const Point2& at, const Point2& n) {
  Ring2 out;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const Point2& a = ring[i];
    const Point2& b = ring[(i + 1) % ring.size()];
    const double da = (a - at).dot(n), db = (b - at).dot(n);
    if (da >= 0) out.push_back(a);
    if ((da >= 0) != (db >= 0)) out.push_back(a + (b - a) * (da / (da - db)));
  }
  return out.size() >= 3 ? out : Ring2{};
}

SensedObstacle classify_look(const planning::Roadmap& roadmap, const MissionConfig::Obstacles& c,
                             double stop_margin, std::vector<Point2> seen, const Point2& touched,
                             const Point2& dir, double margin, std::string note, const Point2* robot,
                             double keep) {
  SensedObstacle out;
  out.seen = std::move(seen);
  out.touched = touched;
  out.note = std::move(note);
  // Returns on what the map already shows (buildings, mapped obstacles), within `margin`
  // of its walls in the estimate's frame (which may be off by that much), are not news
  // but what the scan-to-map match aligns.
  std::vector<Point2> low;
  for (const Point2& q : out.seen)
    if (roadmap.in_free_space(q) && roadmap.clearance(q) >= margin) low.push_back(q);
  out.returns = low.size();
  std::vector<Point2> cluster = cluster_around(low, touched, c.link_distance_m);
  // Bounded: an unmapped wall or hedge does not become a huge obstacle.
  std::erase_if(cluster, [&](const Point2& p) { return (p - touched).norm() > c.max_reach_m; });
  cluster.push_back(touched);
  out.cluster = cluster.size() - 1;
  const bool near_map = !roadmap.in_free_space(touched) || roadmap.clearance(touched) < kOnMapEdge;
  // A stop on the map's edge with nothing unmapped around it is the map itself.
  if (out.cluster < 3 && near_map) {
    out.map_itself = true;
    out.note = "the map's own edge (the pose estimate was off)";
  } else if (out.cluster >= 3) {
    out.outline = grow_convex(convex_hull(std::move(cluster)), stop_margin);
  } else {
    const Point2 m = touched + dir * (c.fallback_half_m - 0.25);
    const double h = c.fallback_half_m + stop_margin;
    out.outline = {m + Point2(-h, -h), m + Point2(h, -h), m + Point2(h, h), m + Point2(-h, h)};
    if (out.note.empty()) out.note = "nothing seen at body height; a square put down";
  }
  if (robot && !out.outline.empty()) {
    const Point2 towards = touched - *robot;
    const Point2 n = towards.norm() > 1e-9 ? Point2(towards.normalized()) : dir;
    out.outline = clip_convex(out.outline, *robot + keep * n, n);
    if (out.outline.empty()) {  // nothing of it beyond the robot: the look is no footprint
      out.map_itself = false;
      out.note = "what blocked lies within the robot's own clearance; nothing put down";
    }
  }
  return out;
}

Point2 touched_point(const Context& ctx, const hw::FollowResult& blocked) {
  const auto est = ctx.localizer->estimate();
  return blocked.obstacle_at + (Point2(est.x, est.y) - blocked.stopped_at);
}

SensedObstacle sense_obstacle(Context& ctx, const hw::FollowResult& blocked, bool again) {
  const hw::SimConfig& cfg = ctx.robot_cfg;
  const MissionConfig::Obstacles& c = ctx.request.config.obstacles;
  std::vector<Point2> seen;
  std::string note;
  try {
    seen = look_at_body_height(ctx);
  } catch (const hw::DeviceError& e) {
    note = std::string("look failed (") + e.what() + ")";
  }
  const auto est = ctx.localizer->estimate();
  const Point2 touched = touched_point(ctx, blocked);
  const double margin = again ? std::min(kOnWall, c.map_margin_m) : map_margin(c, est.covariance.topLeftCorner<2, 2>());
  const Point2 robot(est.x, est.y);
  return classify_look(*ctx.roadmap, c, cfg.safety + 0.25,  // a path at the robot's radius from it stops short of nothing
                       std::move(seen), touched, (blocked.obstacle_at - blocked.stopped_at).normalized(), margin,
                       std::move(note), &robot, cfg.robot_radius + 0.1);
}

}  // namespace vantage::jobs::mission
