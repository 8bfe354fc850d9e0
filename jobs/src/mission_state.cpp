// The mission state as JSON. Doubles are written by nlohmann's shortest round-trip
// form, so a state read back is bit-identical: a resumed simulation continues exactly.
#include "vantage/hw/pose_error.hpp"
#include "mission_state.hpp"

#include "vantage/engine/error.hpp"

namespace vantage::jobs::mission {

using nlohmann::json;

namespace {

Point2 point_from(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>()}; }

json points_json(const std::vector<Point2>& pts) {
  json a = json::array();
  for (const auto& p : pts) a.push_back(point_json(p));
  return a;
}

std::vector<Point2> points_from(const json& j) {
  std::vector<Point2> out;
  for (const auto& p : j) out.push_back(point_from(p));
  return out;
}

json sim_json(const hw::SimState& s) {
  json truth = json::array();
  for (const auto& t : s.scan_truth) {
    const Eigen::Quaterniond q(t.T_world_scan.rotation());
    const Eigen::Vector3d p = t.T_world_scan.translation();
    truth.push_back({t.time, p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()});
  }
  return {{"x", s.x}, {"y", s.y}, {"heading", s.heading}, {"time", s.time},
          {"odometry", {s.odometry.x, s.odometry.y, s.odometry.heading, s.odometry.distance,
                        s.odometry.time}},
          {"counters", {s.odo_steps, s.scans, s.gps_reads, s.compass_reads, s.wifi_reads}},
          {"scan_truth", truth}};
}

hw::SimState sim_from(const json& j) {
  hw::SimState s;
  s.x = j.at("x");
  s.y = j.at("y");
  s.heading = j.at("heading");
  s.time = j.at("time");
  const auto& o = j.at("odometry");
  s.odometry = {o.at(0), o.at(1), o.at(2), o.at(3), o.at(4)};
  const auto& c = j.at("counters");
  s.odo_steps = c.at(0);
  s.scans = c.at(1);
  s.gps_reads = c.at(2);
  s.compass_reads = c.at(3);
  s.wifi_reads = c.at(4);
  for (const auto& t : j.at("scan_truth")) {
    hw::ScanTruth st;
    st.time = t.at(0);
    st.T_world_scan = Pose::Identity();
    st.T_world_scan.linear() =
        Eigen::Quaterniond(t.at(7), t.at(4), t.at(5), t.at(6)).normalized().toRotationMatrix();
    st.T_world_scan.translation() = Eigen::Vector3d(t.at(1), t.at(2), t.at(3));
    s.scan_truth.push_back(st);
  }
  return s;
}

ViewRecord view_from(const json& j) {
  ViewRecord v;
  v.index = j.at("index");
  v.stage = j.at("stage");
  v.target = point_from(j.at("target"));
  v.status = j.at("status");
  v.skip_reason = j.value("skip_reason", "");
  v.attempts = j.at("attempts");
  v.scan_id = j.value("scan_id", std::int64_t{0});
  v.distance_m = j.at("distance_m");
  v.position_true = point_from(j.at("position_true"));
  v.position_estimated = point_from(j.at("position_estimated"));
  v.points = j.at("points");
  v.region = j.at("region");
  v.registration = j.at("registration");
  v.pose_error = j.at("pose_error");
  v.pose_error_initial = j.at("pose_error_initial");
  v.coverage_after = j.at("coverage_after");
  v.nbv = j.at("nbv");
  return v;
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
         {"nbv", v.nbv}};
  if (!v.skip_reason.empty()) j["skip_reason"] = v.skip_reason;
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
  return {{"translation_m", e.translation}, {"rotation_deg", e.rotation_deg()}};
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

MissionState state_from_json(const json& j) {
  try {
    if (j.at("version").get<int>() != kStateVersion) {
      throw bad_input("mission checkpoint version " + j.at("version").dump() +
                      " is not one this vantage continues (" + std::to_string(kStateVersion) + ")");
    }
    MissionState s;
    s.request_key = j.at("request_key");
    s.phase = j.at("phase");
    s.tour = points_from(j.at("tour"));
    s.views_planned = j.at("views_planned");
    s.next_tour = j.at("next_tour");
    for (const auto& v : j.at("views")) s.views.push_back(view_from(v));
    for (const auto& p : j.at("paths"))
      s.paths.push_back({p.at("to_view"), points_from(p.at("points")), p.at("status"),
                         p.at("length_m")});
    for (const auto& o : j.at("obstacles"))
      s.obstacles.push_back({points_from(o.at("outline")), o.at("what"), o.value("note", "")});
    s.injected = j.at("injected");
    s.relocalizations = j.value("relocalizations", nlohmann::json::array());
    s.pending_registration = j.at("pending_registration").get<std::vector<std::int64_t>>();
    s.distance_m = j.at("distance_m");
    s.stage1_coverage = j.at("stage1_coverage");
    s.stop_reason = j.at("stop_reason");
    s.sim = sim_from(j.at("sim"));
    const auto& f = j.at("filter");
    s.filter = {f.at("x"), f.at("y"), f.at("heading"), f.at("time"),
                f.at("covariance").get<std::vector<double>>(), f.at("extra")};
    s.times = j.at("times");
    s.faults = j.at("faults");
    return s;
  } catch (const json::exception& e) {
    throw bad_input(std::string("mission checkpoint is damaged: ") + e.what());
  }
}

}  // namespace vantage::jobs::mission
