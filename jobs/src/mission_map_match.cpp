// match_to_map: a planar point-to-line ICP of the look's returns against the map edges.
#include "mission_map_match.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vantage::jobs::mission {

namespace {

struct Nearest {
  Point2 point, normal;
  double distance = 1e300;
};

Nearest nearest_edge(const planning::PlanningScene& scene, const Point2& q, double radius,
                     std::vector<std::uint32_t>& scratch) {
  Nearest best;
  scene.segments_near(q, radius, scratch);
  for (std::uint32_t i : scratch) {
    const planning::BlockingSegment& s = scene.segments()[i];
    const Point2 ab = s.b - s.a;
    const double t = std::clamp((q - s.a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
    const Point2 m = s.a + t * ab;
    const double d = (q - m).norm();
    if (d < best.distance) best = {m, scene.edges()[s.edge].normal, d};
  }
  return best;
}

Point2 apply(const Eigen::Vector3d& c, const Point2& pivot, const Point2& q) {
  const double cs = std::cos(c.z()), sn = std::sin(c.z());
  const Point2 r = q - pivot;
  return pivot + Point2(cs * r.x() - sn * r.y(), sn * r.x() + cs * r.y()) + c.head<2>();
}

}  // namespace

MapMatch match_to_map(const planning::PlanningScene& scene, const std::vector<Point2>& returns,
                      const Point2& pivot, const MapMatchConfig& cfg) {
  MapMatch out;
  std::vector<std::uint32_t> scratch;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (int it = 0; it < cfg.iterations; ++it) {
    // The correspondence gate shrinks from max_distance to min_distance.
    const double f = cfg.iterations > 1 ? static_cast<double>(it) / (cfg.iterations - 1) : 1.0;
    const double gate = cfg.max_distance + f * (cfg.min_distance - cfg.max_distance);
    H.setZero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    double sq = 0;
    std::size_t n = 0;
    for (const Point2& q0 : returns) {
      const Point2 q = apply(out.correction, pivot, q0);
      const Nearest m = nearest_edge(scene, q, gate, scratch);
      if (m.distance > gate) continue;
      // r = n . (q + dtheta * perp(q - pivot) + dt - m), linear in (dx, dy, dtheta).
      const Point2 rq = q - pivot;
      const Eigen::Vector3d J(m.normal.x(), m.normal.y(), m.normal.dot(Point2(-rq.y(), rq.x())));
      const double r = m.normal.dot(q - m.point);
      H += J * J.transpose();
      g += J * r;
      sq += r * r;
      ++n;
    }
    out.inliers = n;
    if (n < cfg.min_inliers) {
      out.note = "only " + std::to_string(n) + " returns near the map's edges";
      return out;
    }
    out.rmse = std::sqrt(sq / static_cast<double>(n));
    const Eigen::Vector3d step = -(H + 1e-9 * Eigen::Matrix3d::Identity()).ldlt().solve(g);
    out.correction += step;
    if (step.head<2>().norm() < 1e-4 && std::abs(step.z()) < 1e-5) break;
  }
  // A single wall fixes only the distance to it: a direction the returns do not
  // constrain gets a large variance instead of a made-up value.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(H);
  const double sigma = std::max(out.rmse, cfg.min_sigma);
  Eigen::Vector3d var;
  for (int k = 0; k < 3; ++k) var[k] = sigma * sigma / std::max(eig.eigenvalues()[k], sigma * sigma / 100.0);
  out.covariance = eig.eigenvectors() * var.asDiagonal() * eig.eigenvectors().transpose();
  if (out.correction.head<2>().norm() > cfg.max_distance * 2) {
    out.note = "the match moved the estimate further than the map's error allows";
    return out;
  }
  out.success = true;
  return out;
}

MapMatch wide_match_to_map(const planning::PlanningScene& scene, const std::vector<Point2>& returns,
                           const Point2& pivot, const WideMatchConfig& cfg) {
  struct Found {
    MapMatch m;
    Point2 at;
  };
  std::vector<Found> found;
  const int n = static_cast<int>(std::floor(cfg.radius / cfg.step));
  std::vector<Point2> shifted(returns.size());
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j) {
      const Point2 s(i * cfg.step, j * cfg.step);
      if (s.norm() > cfg.radius) continue;
      for (std::size_t k = 0; k < returns.size(); ++k) shifted[k] = returns[k] + s;
      MapMatch m = match_to_map(scene, shifted, pivot + s, cfg.match);
      if (!m.success) continue;
      // As one correction about `pivot`: the shift, then the match about the shifted pivot.
      m.correction.head<2>() += s;
      const Point2 at = pivot + m.correction.head<2>();
      if (!scene.is_free(at)) continue;  // the robot stands in free space
      found.push_back({std::move(m), at});
    }
  MapMatch out;
  if (found.empty()) {
    out.note = "no match within " + std::to_string(static_cast<int>(cfg.radius)) + " m ends where the robot can stand";
    return out;
  }
  std::stable_sort(found.begin(), found.end(), [](const Found& a, const Found& b) { return a.m.inliers > b.m.inliers; });
  for (std::size_t k = 1; k < found.size(); ++k)
    if ((found[k].at - found[0].at).norm() > cfg.step &&
        static_cast<double>(found[k].m.inliers) >= cfg.ambiguity * static_cast<double>(found[0].m.inliers)) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "ambiguous: matches %.1f m apart with %zu and %zu returns on the walls",
                    (found[k].at - found[0].at).norm(), found[0].m.inliers, found[k].m.inliers);
      out.note = buf;
      return out;
    }
  return found[0].m;
}

}  // namespace vantage::jobs::mission
