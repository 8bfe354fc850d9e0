// The mission state as JSON (read back in mission_state_read.cpp). Doubles are written
// by nlohmann's shortest round-trip form, so a state read back is bit-identical: a
// resumed simulation continues exactly. Non-finite ones become null (mission_state.hpp).
#include "vantage/hw/pose_error.hpp"
#include "mission_state.hpp"

#include "vantage/engine/error.hpp"

namespace vantage::jobs::mission {

using nlohmann::json;

namespace {

json points_json(const std::vector<Point2>& pts) {
  json a = json::array();
  for (const auto& p : pts) a.push_back(point_json(p));
  return a;
}

json sim_json(const hw::SimState& s) {
  json truth = json::array();
  // The rotation as its 9 entries, not a quaternion: a matrix made again from a
  // quaternion differs in the last bits, and the pose errors of a resumed mission with
  // it (issue 17's power-loss test compares whole summaries).
  for (const auto& t : s.scan_truth) {
    const Eigen::Matrix3d& r = t.T_world_scan.linear();
    const Eigen::Vector3d p = t.T_world_scan.translation();
    truth.push_back({t.time, p.x(), p.y(), p.z(), r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0),
                     r(2, 1), r(2, 2)});
  }
  return {{"x", s.x}, {"y", s.y}, {"heading", s.heading}, {"time", s.time},
          {"odometry", {s.odometry.x, s.odometry.y, s.odometry.heading, s.odometry.distance,
                        s.odometry.time}},
          {"counters", {s.odo_steps, s.scans, s.gps_reads, s.compass_reads, s.wifi_reads}},
          {"scan_truth", truth}};
}

}  // namespace

json point_json(const Point2& p) { return json::array({p.x(), p.y()}); }

void MissionState::add_time(const std::string& stage, double seconds) {
  times[stage] = times.value(stage, 0.0) + seconds;
}

void MissionState::count_fault(const std::string& name, int n) {
  faults[name] = faults.value(name, 0) + n;
}

json view_json(const ViewRecord& v) {
  json j{{"index", v.index},
         {"stage", v.stage},
         {"target", point_json(v.target)},
         {"status", v.status},
         {"attempts", v.attempts},
         {"scan_id", v.scan_id ? json(v.scan_id) : json(nullptr)},
         {"distance_m", v.distance_m},
         {"position_true", point_json(v.position_true)},
         {"position_estimated", point_json(v.position_estimated)},
         {"points", v.points},
         {"region", v.region},
         {"registration", v.registration},
         {"pose_error", v.pose_error},
         {"pose_error_initial", v.pose_error_initial},
         {"coverage_after", v.coverage_after},
         {"surface_after", v.surface_after},
         {"nbv", v.nbv},
         {"map_match", v.map_match}};
  if (!v.skip_reason.empty()) j["skip_reason"] = v.skip_reason;
  if (!v.link.is_null()) j["link"] = v.link;
  return j;
}

json path_json(const PathRecord& p) {
  return {{"to_view", p.to_view}, {"points", points_json(p.points)}, {"status", p.status},
          {"length_m", p.length_m}};
}

Point2 AddedObstacle::centre() const {
  Point2 c(0, 0);
  for (const Point2& p : outline) c += p;
  return outline.empty() ? c : Point2(c / static_cast<double>(outline.size()));
}

double AddedObstacle::radius() const {
  const Point2 c = centre();
  double r = 0;
  for (const Point2& p : outline) r = std::max(r, (p - c).norm());
  return r;
}

bool registered_to_map(const ViewRecord& v) {
  return v.map_match.is_object() && v.map_match.value("strong", false) && v.map_match.value("accepted", false);
}

ViewRecord* view_of_scan(MissionState& state, std::int64_t id) {
  for (auto& v : state.views)
    if (v.scan_id == id) return &v;
  return nullptr;
}

Pose final_pose(const ScanInfo& s) {
  return s.registration.status == RegistrationStatus::registered && s.T_world_scan_registered
             ? *s.T_world_scan_registered
             : s.meta.T_world_scan;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

json pose_error_json(const Pose& truth, const Pose& estimate) {
  const hw::PoseError e = hw::pose_error(truth, estimate);
  const Eigen::Vector3d d = estimate.translation() - truth.translation();
  return {{"translation_m", e.translation}, {"rotation_deg", e.rotation_deg()},
          {"dx_m", d.x()}, {"dy_m", d.y()}, {"dz_m", d.z()}};
}

json obstacle_json(const AddedObstacle& o) {
  json j = {{"at", point_json(o.centre())}, {"radius", o.radius()}, {"outline", points_json(o.outline)},
            {"what", o.what}};
  if (!o.note.empty()) j["note"] = o.note;
  return j;
}

json to_json(const MissionState& s) {
  json views = json::array(), paths = json::array(), obstacles = json::array();
  for (const auto& v : s.views) views.push_back(view_json(v));
  for (const auto& p : s.paths) paths.push_back(path_json(p));
  for (const auto& o : s.obstacles) obstacles.push_back(obstacle_json(o));
  return {{"version", s.version},
          {"request_key", s.request_key},
          {"config", s.config},
          {"phase", s.phase},
          {"tour", points_json(s.tour)},
          {"views_planned", s.views_planned},
          {"next_tour", s.next_tour},
          {"views", views},
          {"paths", paths},
          {"obstacles", obstacles},
          {"injected", s.injected},
          {"relocalizations", s.relocalizations},
          {"pending_registration", s.pending_registration},
          {"lone_scans", s.lone_scans},
          {"distance_m", s.distance_m},
          {"stage1_coverage", s.stage1_coverage},
          {"stop_reason", s.stop_reason},
          {"sim", sim_json(s.sim)},
          {"filter",
           {{"x", s.filter.x}, {"y", s.filter.y}, {"heading", s.filter.heading},
            {"time", s.filter.time}, {"covariance", s.filter.covariance},
            {"extra", s.filter.extra}}},
          {"times", s.times},
          {"faults", s.faults}};
}

}  // namespace vantage::jobs::mission
