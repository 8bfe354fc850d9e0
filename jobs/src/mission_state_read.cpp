// Reading the mission checkpoint back (mission_state.hpp: the convention for nulls and
// non-finite numbers). Every value is read through CheckpointValue, so a damaged
// checkpoint is a BadInput that names the key ("views[3].target"), never a raw
// nlohmann message; every optional field round-trips.
#include <cmath>
#include <limits>

#include "mission_state.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/mission.hpp"
#include "vantage/storage/json_limits.hpp"

namespace vantage::jobs::mission {

using nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// "a string", "null", ... for the messages.
std::string kind_of(const json& j) {
  const std::string t = j.type_name();
  return (t == "array" || t == "object" ? "an " : t == "null" ? "" : "a ") + t;
}

}  // namespace

double number_in(const json& j, const char* key) {
  if (!j.is_object()) return kNaN;
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : kNaN;
}

void CheckpointValue::damaged(const std::string& what) const {
  throw bad_input("mission checkpoint is damaged: " + (path_.empty() ? std::string("the checkpoint") : path_) +
                  " " + what);
}

void CheckpointValue::require_object() const {
  if (!j_->is_object()) damaged("must be an object, not " + kind_of(*j_));
}

void CheckpointValue::require_array() const {
  if (!j_->is_array()) damaged("must be an array, not " + kind_of(*j_));
}

CheckpointValue CheckpointValue::operator[](const char* key) const {
  require_object();
  const std::string path = path_.empty() ? std::string(key) : path_ + "." + key;
  const auto it = j_->find(key);
  if (it == j_->end()) CheckpointValue(*j_, path).damaged("is missing");
  return {*it, path};
}

CheckpointValue CheckpointValue::operator[](std::size_t i) const {
  require_array();
  const std::string path = path_ + "[" + std::to_string(i) + "]";
  if (i >= j_->size()) CheckpointValue(*j_, path).damaged("is missing");
  return {(*j_)[i], path};
}

bool CheckpointValue::has(const char* key) const {
  require_object();
  const auto it = j_->find(key);
  return it != j_->end() && !it->is_null();
}

std::vector<CheckpointValue> CheckpointValue::elements() const {
  require_array();
  std::vector<CheckpointValue> out;
  out.reserve(j_->size());
  for (std::size_t i = 0; i < j_->size(); ++i) out.emplace_back((*j_)[i], path_ + "[" + std::to_string(i) + "]");
  return out;
}

double CheckpointValue::number() const {
  if (j_->is_null()) return kNaN;
  if (!j_->is_number()) damaged("must be a number, not " + kind_of(*j_));
  return j_->get<double>();
}

std::int64_t CheckpointValue::integer(std::int64_t min, std::int64_t max) const {
  if (!j_->is_number_integer()) damaged("must be an integer, not " + kind_of(*j_));
  bool fits = false;
  if (j_->is_number_unsigned()) {
    const std::uint64_t u = j_->get<std::uint64_t>();
    fits = u <= static_cast<std::uint64_t>(max) && (min <= 0 || u >= static_cast<std::uint64_t>(min));
  } else {
    const std::int64_t i = j_->get<std::int64_t>();
    fits = i >= min && i <= max;
  }
  if (!fits) damaged("must be in " + std::to_string(min) + ".." + std::to_string(max) + ", not " + j_->dump());
  return j_->get<std::int64_t>();
}

std::uint64_t CheckpointValue::count() const {
  if (!j_->is_number_integer()) damaged("must be a count, not " + kind_of(*j_));
  if (!j_->is_number_unsigned() && j_->get<std::int64_t>() < 0) damaged("must be a count, not " + j_->dump());
  return j_->get<std::uint64_t>();
}

std::string CheckpointValue::string() const {
  if (!j_->is_string()) damaged("must be a string, not " + kind_of(*j_));
  return j_->get<std::string>();
}

bool CheckpointValue::boolean() const {
  if (!j_->is_boolean()) damaged("must be true or false, not " + kind_of(*j_));
  return j_->get<bool>();
}

Point2 CheckpointValue::point() const {
  require_array();
  if (j_->size() != 2) damaged("must be a point [x, y], not " + std::to_string(j_->size()) + " numbers");
  return {(*this)[std::size_t{0}].number(), (*this)[std::size_t{1}].number()};
}

std::vector<Point2> CheckpointValue::points() const {
  std::vector<Point2> out;
  for (const CheckpointValue& p : elements()) out.push_back(p.point());
  return out;
}

namespace {

using CV = CheckpointValue;

constexpr std::int64_t kIntMax = std::numeric_limits<int>::max();
constexpr std::int64_t kIntMin = std::numeric_limits<int>::min();

int to_int(const CV& v) { return static_cast<int>(v.integer(kIntMin, kIntMax)); }

/// A view's JSON member of known layout: absent or null -> null; else an object whose
/// `numbers` read by the convention (null -> NaN; integers stay integers).
json member(const CV& view, const char* key, std::initializer_list<const char*> numbers) {
  if (!view.has(key)) return nullptr;
  const CV m = view[key];
  m.require_object();
  json out = m.json();
  for (const char* n : numbers)
    if (out.contains(n) && !out[n].is_number()) out[n] = m[n].number();
  return out;
}

ViewRecord view_from(const CV& j) {
  ViewRecord v;
  v.index = to_int(j["index"]);
  v.stage = to_int(j["stage"]);
  v.target = j["target"].point();
  v.status = j["status"].string();
  if (j.has("skip_reason")) v.skip_reason = j["skip_reason"].string();
  v.attempts = to_int(j["attempts"]);
  if (j.has("scan_id")) v.scan_id = j["scan_id"].integer(0, std::numeric_limits<std::int64_t>::max());
  v.distance_m = j["distance_m"].number();
  v.position_true = j["position_true"].point();
  v.position_estimated = j["position_estimated"].point();
  v.points = j["points"].count();
  v.region = member(j, "region", {"probability"});
  v.registration = member(j, "registration", {"rmse", "inlier_fraction"});
  v.pose_error = member(j, "pose_error", {"translation_m", "rotation_deg", "dx_m", "dy_m", "dz_m"});
  v.pose_error_initial = member(j, "pose_error_initial", {"translation_m", "rotation_deg", "dx_m", "dy_m", "dz_m"});
  v.coverage_after = j["coverage_after"].number();
  if (j.has("surface_after")) v.surface_after = j["surface_after"].integer(-1, std::numeric_limits<std::int64_t>::max());
  v.nbv = member(j, "nbv", {"gain", "score", "frontier", "candidates", "time_s"});
  v.map_match = member(j, "map_match", {"rmse_m", "inliers", "returns"});
  v.link = member(j, "link", {"apart_m"});
  if (v.link.is_object())  // read by json::value() in mission_link.cpp, which throws on a wrong type
    for (const char* id : {"scan", "to"}) v.link[id] = j["link"][id].integer(0, std::numeric_limits<std::int64_t>::max());
  for (const char* flag : {"strong", "accepted"})  // read by json::value(), which throws on a wrong type
    if (v.map_match.is_object() && v.map_match.contains(flag)) v.map_match[flag] = j["map_match"][flag].boolean();
  return v;
}

/// A record of MissionState::lone_scans, each field its type checked (mission_link.cpp
/// reads them with get<>).
json lone_scan_from(const CV& j) {
  constexpr auto kMax = std::numeric_limits<std::int64_t>::max();
  json r = {{"scan", j["scan"].integer(1, kMax)}, {"pairs", j["pairs"].count()}, {"accepted", j["accepted"].count()},
            {"note", j["note"].string()}, {"link", nullptr}};
  if (j.has("link")) {
    const CV l = j["link"];
    r["link"] = {{"scan", l["scan"].integer(1, kMax)}, {"to", l["to"].integer(1, kMax)},
                 {"apart_m", l["apart_m"].number()}, {"target", point_json(l["target"].point())}};
  }
  return r;
}

hw::SimState sim_from(const CV& j) {
  hw::SimState s;
  s.x = j["x"].number();
  s.y = j["y"].number();
  s.heading = j["heading"].number();
  s.time = j["time"].number();
  const CV o = j["odometry"];
  s.odometry = {o[std::size_t{0}].number(), o[1].number(), o[2].number(), o[3].number(), o[4].number()};
  const CV c = j["counters"];
  s.odo_steps = c[std::size_t{0}].count();
  s.scans = c[1].count();
  s.gps_reads = c[2].count();
  s.compass_reads = c[3].count();
  s.wifi_reads = c[4].count();
  for (const CV& t : j["scan_truth"].elements()) {
    hw::ScanTruth st;
    st.time = t[std::size_t{0}].number();
    st.T_world_scan = Pose::Identity();
    const std::size_t n = t.elements().size();
    if (n != 13 && n != 8) t.damaged("must hold 13 numbers (time, x, y, z, the rotation's 9 entries), not " + std::to_string(n));
    if (n == 13) {  // time, translation, the rotation's entries row by row
      Eigen::Matrix3d r;
      for (int k = 0; k < 9; ++k) r(k / 3, k % 3) = t[static_cast<std::size_t>(4 + k)].number();
      if (!r.allFinite() || !(r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || r.determinant() < 0)
        t.damaged("must hold a rotation matrix");
      st.T_world_scan.linear() = r;
    } else {  // written before the matrix: a quaternion x, y, z, w
      const Eigen::Quaterniond q(t[7].number(), t[4].number(), t[5].number(), t[6].number());
      st.T_world_scan.linear() = q.normalized().toRotationMatrix();
    }
    st.T_world_scan.translation() = Eigen::Vector3d(t[1].number(), t[2].number(), t[3].number());
    s.scan_truth.push_back(st);
  }
  return s;
}

/// An object of numbers (times: null -> NaN) or of counts (faults).
json numbers_object(const CV& v, bool counts) {
  v.require_object();
  json out = json::object();
  for (const auto& [k, x] : v.json().items()) {
    const CV e(x, v.path() + "." + k);
    if (counts) {
      out[k] = e.integer(std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max());
    } else {
      out[k] = e.number();
    }
  }
  return out;
}

}  // namespace

MissionState state_from_json(const json& root) {
  const CV j(root, "");
  const CV version = j["version"];
  if (!version.json().is_number_integer() || version.json().get<std::int64_t>() != kStateVersion) {
    throw bad_input("mission checkpoint version " + version.json().dump() + " is not one this vantage continues (" +
                    std::to_string(kStateVersion) + ")");
  }
  MissionState s;
  s.request_key = j["request_key"].string();
  if (j.has("config")) s.config = j["config"].string();
  s.phase = j["phase"].string();
  if (s.phase != "stage1" && s.phase != "stage2" && s.phase != "model" && s.phase != "done")
    j["phase"].damaged("must be stage1, stage2, model or done, not \"" + s.phase + "\"");
  s.tour = j["tour"].points();
  if (s.tour.empty()) j["tour"].damaged("holds no view (the robot starts at the first)");
  s.views_planned = j["views_planned"].count();
  s.next_tour = j["next_tour"].count();
  if (s.next_tour > s.tour.size())
    j["next_tour"].damaged("is past the tour's end (" + std::to_string(s.tour.size()) + " views)");
  for (const CV& v : j["views"].elements()) s.views.push_back(view_from(v));
  for (const CV& p : j["paths"].elements())
    s.paths.push_back({to_int(p["to_view"]), p["points"].points(), p["status"].string(), p["length_m"].number()});
  for (const CV& o : j["obstacles"].elements())
    s.obstacles.push_back({o["outline"].points(), o["what"].string(), o.has("note") ? o["note"].string() : ""});
  for (const CV& b : j["injected"].elements()) {
    const Point2 at = b["at"].point();
    s.injected.push_back({{"at", json::array({at.x(), at.y()})}, {"heading", b["heading"].number()}});
  }
  if (j.has("relocalizations")) s.relocalizations = j["relocalizations"].json();  // diagnostics only
  for (const CV& id : j["pending_registration"].elements())
    s.pending_registration.push_back(id.integer(1, std::numeric_limits<std::int64_t>::max()));
  if (j.has("lone_scans"))  // absent in a checkpoint older than link views
    for (const CV& r : j["lone_scans"].elements()) s.lone_scans.push_back(lone_scan_from(r));
  s.distance_m = j["distance_m"].number();
  s.stage1_coverage = j["stage1_coverage"].number();
  s.stop_reason = j["stop_reason"].string();
  s.sim = sim_from(j["sim"]);
  const CV f = j["filter"];
  s.filter.x = f["x"].number();
  s.filter.y = f["y"].number();
  s.filter.heading = f["heading"].number();
  s.filter.time = f["time"].number();
  for (const CV& c : f["covariance"].elements()) s.filter.covariance.push_back(c.number());
  s.filter.extra = f["extra"].json();
  s.times = numbers_object(j["times"], false);
  s.faults = numbers_object(j["faults"], true);
  return s;
}

json checkpoint_json(const std::string& text, const std::string& store_path, const std::string& key) {
  try {
    check_json_depth(text, store_path);
    return json::parse(text);
  } catch (const json::exception& e) {
    throw bad_input("the checkpoint '" + key + "' is not JSON: " + e.what(), {.file = store_path});
  } catch (const Error& e) {
    throw bad_input("the checkpoint '" + key + "' is damaged: " + e.detail(), e.where());
  }
}

MissionState state_from_text(const std::string& text, const std::string& store_path) {
  const json j = checkpoint_json(text, store_path, kCheckpointKey);
  try {
    return state_from_json(j);
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::BadInput || !e.where().file.empty()) throw;
    throw bad_input(e.detail(), {.file = store_path});
  }
}

}  // namespace vantage::jobs::mission

namespace vantage::jobs {

void check_mission_checkpoint(const std::string& text, const std::string& store_path) {
  mission::state_from_text(text, store_path);
}

}  // namespace vantage::jobs
