// The robot's part of a mission step: drive to a view (replanning around obstacles the
// map does not show), scan (with retries), store the scan with its initial pose and the
// checkpoint in one transaction.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "mission_context.hpp"
#include "mission_localize.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::jobs::mission {

namespace {

constexpr int kMaxReplans = 4;
constexpr double kObstacleHalfSize = 1.5;  ///< metres: the square put on the map when blocked

std::string format_m(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f", v);
  return buf;
}

/// A path from where the robot believes it is; when that belief is not a valid start
/// (the estimate is off by more than the clearance), from where it was sent.
planning::Path plan_from(const Context& ctx, const Point2& believed, const Point2& fallback,
                         const Point2& target) {
  try {
    return ctx.roadmap->shortest_path(believed, target);
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::BadInput || (believed - fallback).norm() < 1e-9) throw;
    return ctx.roadmap->shortest_path(fallback, target);
  }
}

}  // namespace

bool drive_to(Context& ctx, const Point2& target, ViewRecord& view, std::string& why) {
  hw::Robot& robot = *ctx.sim;
  Point2 sent_from = ctx.sim->true_pose().translation().head<2>();  // the last commanded stop
  for (int attempt = 0; attempt <= kMaxReplans; ++attempt) {
    const auto est = ctx.localizer->estimate();
    planning::Path path;
    try {
      path = plan_from(ctx, Point2(est.x, est.y), sent_from, target);
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::BadInput) throw;
      why = std::string("no path: ") + e.what();
      return false;
    }
    if (path.points.size() < 2 || path.length_m < 1e-6) return true;  // already there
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
    const hw::FollowResult r = robot.follow(path.points, follow);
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
    // Cut the record at the stop, put the obstacle on the map, replan from here.
    record.points = {path.points.front(), r.stopped_at};
    ctx.state.paths.push_back(std::move(record));
    ctx.state.count_fault("paths_blocked");
    // The obstacle goes on the map as a square beyond the point that blocked: blocked
    // again at the same place (the square did not cover it all), it grows.
    const Point2 dir = (r.obstacle_at - r.stopped_at).normalized();
    double h = kObstacleHalfSize;
    for (const auto& o : ctx.state.obstacles)
      if ((o.at - r.obstacle_at).norm() < o.radius + kObstacleHalfSize) h = std::max(h, o.radius + kObstacleHalfSize);
    h = std::min(h, 4 * kObstacleHalfSize);
    const Point2 centre = r.obstacle_at + dir * (h - 0.25);
    ctx.state.obstacles.push_back({centre, h, r.obstacle});
    MapFeature f;
    f.kind = FeatureKind::obstacle;
    f.id = "found-" + std::to_string(ctx.state.obstacles.size());
    f.polygon.outer = {centre + Point2(-h, -h), centre + Point2(h, -h), centre + Point2(h, h),
                       centre + Point2(-h, h)};
    add_obstacle(ctx.map, std::move(f));
    ctx.rebuild_navigation();
    sent_from = r.stopped_at;
    ctx.progress(stage, number, of, "replanning around " + r.obstacle);
  }
  why = "blocked " + std::to_string(kMaxReplans + 1) + " times on the way";
  return false;
}

void save_checkpoint(Context& ctx) {
  ctx.state.sim = ctx.sim->state();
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
      scan = ctx.sim->scanner().scan(ctx.request.scan);
    } catch (const hw::DeviceError& e) {
      last_error = e.what();
      if (attempt < ctx.request.scan_attempts) ctx.state.count_fault("scan_retries");
    }
  }
  ctx.localizer->read_absolute_sensors();
  const auto est = ctx.localizer->estimate();
  view.position_true = ctx.sim->true_pose().translation().head<2>();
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
