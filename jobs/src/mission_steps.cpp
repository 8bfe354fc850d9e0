// The robot's part of a mission step: drive to a view (replanning around obstacles the
// map does not show), scan (with retries), store the scan with its initial pose and the
// checkpoint in one transaction.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "mission_context.hpp"
#include "mission_localize.hpp"
#include "mission_map_match.hpp"
#include "mission_obstacle.hpp"
#include "mission_regions.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::jobs::mission {

namespace {

std::string format_m(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f", v);
  return buf;
}

/// Where a robot at `p` that no path starts from can step to: the nearest point (rings
/// of 0.25 m out to 6 m) that keeps the roadmap's clearance and joins the component
/// `target` is in, reached by a straight segment that keeps the robot's own radius and a
/// tenth from everything mapped, or at least the clearance it has where it stands. An
/// obstacle put down beside it (grown by the stopping distance and the roadmap's
/// clearance) can close the gap the robot came in by: between a portico's columns and its
/// wall (the quad, seed 2), the robot was boxed in for the rest of the mission. Returns p
/// itself when there is none.
Point2 nearest_clear(const Context& ctx, const Point2& p, const Point2& target) {
  const planning::Roadmap& rm = *ctx.roadmap;
  const double need = rm.config().robot_radius + 0.05;
  const double squeeze = std::min(ctx.robot_cfg.robot_radius + 0.1, rm.clearance(p));
  auto squeezes_through = [&](const Point2& q) {
    const int steps = static_cast<int>(std::ceil((q - p).norm() / 0.1));
    for (int i = 1; i <= steps; ++i)
      if (rm.clearance(p + (q - p) * (static_cast<double>(i) / steps)) < squeeze - 1e-9) return false;
    return rm.segment_clear(p, q, 0.5 * squeeze);  // no boundary crossed between the samples
  };
  std::uint32_t component = rm.main_component();
  try {
    const auto at = rm.attach("to", target);
    if (at.vertex != planning::Roadmap::kNoVertex) component = rm.components()[at.vertex];
  } catch (const Error&) {
    // the target itself is no place to stand: the path's own error says so
  }
  for (double r = 0.25; r <= 6.0; r += 0.25)
    for (int k = 0; k < 24; ++k) {
      const Point2 q = p + r * Point2(std::cos(k * M_PI / 12), std::sin(k * M_PI / 12));
      if (rm.in_free_space(q) && rm.clearance(q) >= need && squeezes_through(q) && rm.reaches(q, component))
        return q;
    }
  return p;
}

/// A path from where the robot believes it is. When that is not a valid start (too near
/// an obstacle just put on the map, or the estimate is off by more than the clearance),
/// the path first steps to the nearest point that is.
planning::Path plan_from(const Context& ctx, const Point2& believed, const Point2& target) {
  try {
    return ctx.roadmap->shortest_path(believed, target);
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::BadInput) throw;
    const Point2 clear = nearest_clear(ctx, believed, target);
    if ((clear - believed).norm() < 1e-9) throw;
    planning::Path path;
    try {
      path = ctx.roadmap->shortest_path(clear, target);
    } catch (const Error&) {
      throw e;  // the first reason is the one to report
    }
    path.length_m += (clear - believed).norm();
    path.points.insert(path.points.begin(), believed);
    return path;
  }
}

/// The part of `path` the robot drove before it stopped at `stop` (`driven` metres).
std::vector<Point2> driven_part(const std::vector<Point2>& path, double driven, const Point2& stop) {
  std::vector<Point2> out{path.front()};
  double run = 0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    run += (path[i] - path[i - 1]).norm();
    if (run >= driven) break;
    out.push_back(path[i]);
  }
  out.push_back(stop);
  return out;
}

/// Backs straight away from the obstacle (the way it came is free), so that the robot
/// stands clear of the obstacle's grown footprint before it replans.
void back_off(Context& ctx, const hw::FollowResult& blocked, const hw::FollowOptions& follow,
                ViewRecord& view) {
  const Point2 away = (blocked.stopped_at - blocked.obstacle_at).normalized();
  const double need = ctx.roadmap->config().robot_radius + 0.05;
  Point2 to = blocked.stopped_at;
  const double back = ctx.request.config.obstacles.back_off_m;
  for (double d = back; d <= 3 * back && to == blocked.stopped_at; d += 0.5 * back) {
    const Point2 q = blocked.stopped_at + away * d;
    if (ctx.roadmap->in_free_space(q) && ctx.roadmap->clearance(q) >= need) to = q;
  }
  if (to == blocked.stopped_at) return;  // boxed in: the replanned path steps out itself
  const hw::FollowResult r = ctx.robot->follow({blocked.stopped_at, to}, follow);
  ctx.localizer->on_control_step();
  ctx.state.distance_m += r.distance;
  view.distance_m += r.distance;
}

/// A match near the estimate (1 m gates): what the robot sees of the map from where it
/// is. Unmapped things (trees, columns, vehicles) must not drag it onto the wrong wall.
constexpr MapMatchConfig kNearMatch{.max_distance = 1.0, .min_distance = 0.15, .iterations = 20};

/// A match strong enough to trust over the filter: half the returns on the walls, 5 cm.
bool strong(const MapMatch& m, std::size_t returns) { return m.success && 2 * m.inliers >= returns && m.rmse < 0.05; }

/// Whether the match's move is one the estimate's own uncertainty allows (chi-square, 2
/// degrees of freedom, 99.9 %). A match along one wall slides along it: with GPS holding
/// the estimate to centimetres, it moved scans by 0.45-0.9 m (the quad, seed 1).
bool plausible(const localization::PoseEstimate& est, const MapMatch& m) {
  const Point2 d = m.correction.head<2>();
  const Eigen::Matrix2d S = est.covariance.topLeftCorner<2, 2>() + m.covariance.topLeftCorner<2, 2>();
  constexpr double kChi2 = 13.8;
  return d.dot(S.ldlt().solve(d)) <= kChi2;
}

/// Whether what a look saw is mostly the map's own walls seen from an estimate that is
/// off. Three things must hold together:
/// - the match puts most returns on the map and moves the estimate by decimetres;
/// - the move is one the estimate's own uncertainty allows (a row of portico columns in
///   front of a wall also matches the wall, half a metre off, while GPS holds the
///   estimate to centimetres: that is an unmapped obstacle, not a wrong estimate);
/// - the corrected estimate puts the point that blocked the robot on the map's edge.
bool mostly_the_map(const Context& ctx, const std::vector<Point2>& returns, const Point2& touched) {
  if (returns.empty()) return false;
  const auto est = ctx.localizer->estimate();
  const Point2 pivot(est.x, est.y);
  const MapMatch m = match_to_map(*ctx.planning_scene, returns, pivot, kNearMatch);
  const Point2 d = m.correction.head<2>();
  if (!strong(m, returns.size()) || d.norm() <= 0.3 || !plausible(est, m)) return false;
  const double c = std::cos(m.correction.z()), s = std::sin(m.correction.z());
  const Point2 r = touched - pivot;
  const Point2 moved = pivot + Point2(c * r.x() - s * r.y(), s * r.x() + c * r.y()) + d;
  return !ctx.roadmap->in_free_space(moved) || ctx.roadmap->clearance(moved) < kOnMapEdge;
}

/// Re-localization against the map: the look's returns matched to the map's walls
/// (mission_map_match.hpp), the correction a pose fix of the filter. `what` says why
/// (what stopped the robot, or that its estimate was no place to plan from). Returns
/// whether the filter took the fix.
bool relocalize(Context& ctx, const ViewRecord& view, const std::string& what, const std::vector<Point2>& returns,
                bool estimate_impossible = false) {
  const auto est = ctx.localizer->estimate();
  const Point2 pivot(est.x, est.y);
  MapMatch m = match_to_map(*ctx.planning_scene, returns, pivot);
  // An estimate no path starts from is wrong by what the near match may not reach: search
  // wider, and take a strong, unambiguous match that puts the robot where it can stand.
  if (estimate_impossible && !(strong(m, returns.size()) && ctx.planning_scene->is_free(pivot + m.correction.head<2>()))) {
    const MapMatch wide = wide_match_to_map(*ctx.planning_scene, returns, pivot);
    if (strong(wide, returns.size())) m = wide;
    else if (!wide.note.empty()) m.note = (m.note.empty() ? "" : m.note + "; ") + "wider search: " + wide.note;
  }
  bool accepted = false;
  if (m.success) {
    // Only now, with the map's walls where the robot met them, is the estimate known to
    // be wrong: a fix the filter's gate rejects resets it, if the match is strong. A weak
    // one (returns off the walls, a residual of decimetres) is only offered to the gate:
    // resetting to it moved a right estimate by a metre (the quad, seed 2).
    accepted = ctx.localizer->add_pose_fix(
        {est.x + m.correction.x(), est.y + m.correction.y(), est.heading + m.correction.z()}, m.covariance,
        /*reset=*/strong(m, returns.size()));
  }
  ctx.state.count_fault(accepted ? "relocalized" : "relocalization_failed");
  const Point2 truth = ctx.true_position().value_or(Point2(std::nan(""), std::nan("")));
  const auto after = ctx.localizer->estimate();
  ctx.state.relocalizations.push_back(
      {{"view", view.index + 1}, {"stage", view.stage}, {"what", what},
       {"returns", returns.size()}, {"inliers", m.inliers}, {"rmse_m", m.rmse},
       {"correction", {m.correction.x(), m.correction.y(), m.correction.z()}},
       {"accepted", accepted}, {"note", m.note},
       {"error_before_m", (pivot - truth).norm()}, {"error_after_m", (Point2(after.x, after.y) - truth).norm()}});
  return accepted;
}


/// The scan's own returns at body height matched to the map, a pose fix before the
/// scan's pose is taken: where GPS is blocked between houses, odometry alone drifted by
/// metres over a few hundred (issue 14, Higashimurayama). A strong match (half the
/// returns on the walls within 5 cm) that the filter's gate rejects resets it.
void fix_on_map(Context& ctx, const hw::ScanResult& scan, ViewRecord& view) {
  // From half a metre up: the scan returns the ground out to 11 m, and a gentle slope
  // lifts it above the bumps' height there; walls are walls at any height.
  const std::vector<Point2> low = returns_at_body_height(ctx, scan, 30.0, 0.5);
  constexpr std::size_t kReturns = 4000;  // a sample is enough for three unknowns
  std::vector<Point2> sample;
  const std::size_t stride = std::max<std::size_t>(1, low.size() / kReturns);
  for (std::size_t i = 0; i < low.size(); i += stride) sample.push_back(low[i]);
  const auto est = ctx.localizer->estimate();
  // The first gate follows the estimate's own uncertainty: 1 m where GPS holds it to
  // centimetres (so unmapped trees and columns cannot drag it), up to 3 m where the robot
  // has driven on odometry alone between houses.
  MapMatchConfig cfg = kNearMatch;
  const double sigma = std::sqrt(std::max({0.0, est.covariance(0, 0), est.covariance(1, 1)}));
  cfg.max_distance = std::clamp(3 * sigma, 1.0, 3.0);
  const MapMatch m = match_to_map(*ctx.planning_scene, sample, Point2(est.x, est.y), cfg);
  if (!m.success) return;
  const bool is_strong = strong(m, sample.size()) && plausible(est, m);
  const bool accepted = ctx.localizer->add_pose_fix(
      {est.x + m.correction.x(), est.y + m.correction.y(), est.heading + m.correction.z()}, m.covariance, is_strong);
  if (accepted) ctx.state.count_fault("map_fixes");
  view.map_match = {{"returns", sample.size()}, {"inliers", m.inliers}, {"rmse_m", m.rmse},
                    {"correction", {m.correction.x(), m.correction.y(), m.correction.z()}},
                    {"strong", is_strong}, {"accepted", accepted}};
}

/// After "no path: ...": an estimate inside a building, or nearer to one than the robot
/// could stand, is off, so look, match the map and say whether the fix was taken (then plan
/// again). Any other reason, or a look the scanner fails, is no fix.
bool relocalized_after_no_path(Context& ctx, const ViewRecord& view, const std::string& why) {
  if (why.rfind("no path: from ", 0) != 0) return false;
  try {
    return relocalize(ctx, view, "a pose estimate no path starts from", look_at_body_height(ctx), true);
  } catch (const hw::DeviceError&) {
    return false;
  }
}

}  // namespace

bool drive_to(Context& ctx, const Point2& target, ViewRecord& view, std::string& why) {
  hw::Robot& robot = *ctx.robot;
  const MissionConfig::Obstacles& c = ctx.request.config.obstacles;
  std::vector<Point2> map_stops;  // where the map itself was taken to have stopped the robot
  for (int attempt = 0; attempt <= c.max_replans; ++attempt) {
    const auto est = ctx.localizer->estimate();
    planning::Path path;
    try {
      path = plan_from(ctx, Point2(est.x, est.y), target);
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::BadInput) throw;
      why = std::string("no path: ") + e.what();
      if (attempt == c.max_replans || !relocalized_after_no_path(ctx, view, why)) return false;
      continue;
    }
    if (path.points.size() < 2 || path.length_m < 1e-6) return true;  // already there
    if (ctx.request.observer) ctx.request.observer->driving(path.points);
    const int stage = view.stage, number = view.index + 1;
    const int of = stage == 1 ? static_cast<int>(ctx.state.tour.size()) : 0;
    hw::FollowOptions follow;
    follow.speed = ctx.request.speed;
    double last_shown = -1e9;
    follow.on_progress = [&](double done, double total) {
      ctx.localizer->on_control_step();
      if (done - last_shown >= 5.0) {
        last_shown = done;
        ctx.progress(stage, number, of, "driving " + format_m(done) + "/" + format_m(total) + " m");
      }
      return true;  // SIGINT stops after the step, never in the middle of a drive
    };
    // The path starts where the robot believes it is; the robot is there already. Sent
    // as a waypoint, that start made a robot whose estimate is off by centimetres first
    // turn towards it, and a column beside it stopped that turn for ever (the quad, seed 2).
    const hw::FollowResult r = robot.follow({path.points.begin() + 1, path.points.end()}, follow);
    ctx.localizer->on_control_step();
    view.distance_m += r.distance;
    ctx.state.distance_m += r.distance;
    PathRecord record{view.index, path.points, to_string(r.status), r.distance};
    if (r.status == hw::FollowStatus::arrived) {
      ctx.state.paths.push_back(std::move(record));
      return true;
    }
    if (r.status != hw::FollowStatus::blocked) {
      why = "drive stopped: " + r.reason;
      return false;
    }
    // Cut the record at the stop, look at the obstacle, put it on the map, back off and
    // replan from there.
    record.points = driven_part(path.points, r.distance, r.stopped_at);
    ctx.state.paths.push_back(std::move(record));
    ctx.state.count_fault("paths_blocked");
    ctx.progress(stage, number, of, "blocked by " + r.obstacle + "; looking at it");
    // Stopped again where matching the map explained the last stop: that match moved
    // nothing that mattered, so what stands there is news even this near a wall (a
    // portico's column half a metre in front of it, the quad seed 2).
    const Point2 touched = touched_point(ctx, r);
    const bool again = std::any_of(map_stops.begin(), map_stops.end(), [&](const Point2& p) {
      return (p - touched).norm() <= 2 * c.link_distance_m;
    });
    SensedObstacle seen = sense_obstacle(ctx, r, again);
    if (seen.map_itself || (!again && mostly_the_map(ctx, seen.seen, seen.touched))) {
      // The map is right and the estimate is off: re-localize, put nothing down.
      ctx.state.count_fault("blocked_by_map");
      map_stops.push_back(seen.touched);
      relocalize(ctx, view, r.obstacle, seen.seen);
      back_off(ctx, r, follow, view);
      continue;
    }
    if (seen.outline.empty()) {  // what blocked lies within the robot's own clearance
      ctx.state.count_fault("blocked_unplaced");
      back_off(ctx, r, follow, view);
      continue;
    }
    if (ctx.state.obstacles.size() >= static_cast<std::size_t>(c.max_obstacles)) {
      why = "blocked by " + r.obstacle + ", and " + std::to_string(c.max_obstacles) +
            " obstacles are on the map already (no more are added)";
      return false;
    }
    AddedObstacle added;
    added.outline = seen.outline;
    added.what = r.obstacle;
    added.note = seen.note;
    ctx.state.obstacles.push_back(added);
    MapFeature f;
    f.kind = FeatureKind::obstacle;
    f.id = "found-" + std::to_string(ctx.state.obstacles.size());
    f.polygon.outer = std::move(seen.outline);
    add_obstacle(ctx.map, std::move(f));
    ctx.rebuild_navigation();
    back_off(ctx, r, follow, view);
    ctx.progress(stage, number, of, "replanning around " + r.obstacle);
  }
  why = "blocked " + std::to_string(c.max_replans + 1) + " times on the way";
  return false;
}

void save_checkpoint(Context& ctx) {
  if (ctx.sim) ctx.state.sim = ctx.sim->state();
  ctx.state.filter = ctx.localizer->save();
  ctx.store->put_checkpoint(kCheckpointKey, to_json(ctx.state).dump());
}

bool scan_and_store(Context& ctx, ViewRecord& view) {
  const int of = view.stage == 1 ? static_cast<int>(ctx.state.tour.size()) : 0;
  std::optional<hw::ScanResult> scan;
  std::string last_error;
  for (int attempt = 1; attempt <= ctx.request.scan_attempts && !scan; ++attempt) {
    view.attempts = attempt;
    ctx.progress(view.stage, view.index + 1, of,
                 attempt == 1 ? "scanning" : "scanning (attempt " + std::to_string(attempt) + ")");
    try {
      scan = ctx.robot->scanner().scan(ctx.request.scan);
    } catch (const hw::DeviceError& e) {
      last_error = e.what();
      if (attempt < ctx.request.scan_attempts) ctx.state.count_fault("scan_retries");
    }
  }
  ctx.localizer->read_absolute_sensors();
  if (scan) fix_on_map(ctx, *scan, view);
  if (ctx.regions) view.region = ctx.regions->check(ctx);
  const auto est = ctx.localizer->estimate();
  view.position_true = ctx.true_position().value_or(Point2(std::nan(""), std::nan("")));
  view.position_estimated = Point2(est.x, est.y);
  if (!scan) {
    view.status = "skipped";
    view.skip_reason = "scanner failed " + std::to_string(view.attempts) + " times: " + last_error;
    ctx.state.count_fault("views_skipped");
    ctx.state.views.push_back(view);
    ScanStore::Transaction tx(*ctx.store);
    save_checkpoint(ctx);
    tx.commit();
    return false;
  }
  const auto pose = ctx.localizer->scan_pose();
  ScanMetadata meta;
  char name[48];
  std::snprintf(name, sizeof name, "stage%d-view%03d", view.stage, view.index + 1);
  meta.name = name;
  meta.sensor = "simulated 360-degree laser scanner";
  meta.acquired_at = scan->start_time;  // robot clock, seconds since the mission began
  meta.T_world_scan = pose.T_world_scan;
  meta.covariance = pose.covariance;
  view.points = scan->cloud.size();
  {
    ScanStore::Transaction tx(*ctx.store);
    view.scan_id = ctx.store->add_scan(meta, scan->cloud);
    ctx.localizer->mark_scan(view.scan_id);
    ctx.state.views.push_back(view);
    ctx.state.pending_registration.push_back(view.scan_id);
    save_checkpoint(ctx);
    tx.commit();
  }
  return true;
}

}  // namespace vantage::jobs::mission
