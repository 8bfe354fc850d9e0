// The mission checkpoint (jobs/src/mission_state.hpp): every optional field round-trips
// through the text the store keeps (null or absent members, a failed registration, NaN
// and infinite numbers, empty lists), and a damaged checkpoint is a BadInput naming the
// key, never a raw nlohmann message.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>

#include "../../jobs/src/mission_state.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::jobs::mission {
namespace {

using nlohmann::json;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Random values with the awkward cases over-represented.
struct Gen {
  std::mt19937 rng;
  explicit Gen(unsigned seed) : rng(seed) {}
  bool chance(double p) { return std::uniform_real_distribution<double>(0, 1)(rng) < p; }
  int uniform(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); }
  double real() {
    switch (uniform(0, 11)) {
      case 0: return std::numeric_limits<double>::quiet_NaN();
      case 1: return kInf;
      case 2: return -kInf;
      case 3: return -0.0;
      case 4: return std::numeric_limits<double>::denorm_min();
      case 5: return 1e308;
      default: return std::uniform_real_distribution<double>(-1e4, 1e4)(rng);
    }
  }
  double finite() { return std::uniform_real_distribution<double>(-1e4, 1e4)(rng); }
  Point2 point() { return {real(), real()}; }
  std::vector<Point2> points(int max) {
    std::vector<Point2> p(uniform(0, max));
    for (auto& x : p) x = point();
    return p;
  }
  std::string text() {
    static const char* words[] = {"", "a", "blocked by \"van\"", "ü\n\ttab", "registered", "null", "NaN"};
    return words[uniform(0, 6)];
  }
  json maybe_null_text() { return chance(0.3) ? json(nullptr) : json(text()); }
  json pose_error() {
    if (chance(0.3)) return nullptr;  // a failed or gated registration
    return {{"translation_m", real()}, {"rotation_deg", real()}};
  }
  ViewRecord view() {
    ViewRecord v;
    v.index = uniform(-1, 30);
    v.stage = uniform(1, 2);
    v.target = point();
    v.status = chance(0.7) ? "scanned" : "skipped";
    v.skip_reason = chance(0.5) ? "" : text();
    v.attempts = uniform(0, 3);
    v.scan_id = chance(0.3) ? 0 : uniform(1, 1 << 30);
    v.distance_m = real();
    v.position_true = point();
    v.position_estimated = point();
    v.points = chance(0.1) ? std::numeric_limits<std::uint64_t>::max() : static_cast<std::uint64_t>(uniform(0, 1 << 20));
    if (!chance(0.4))  // null: a map without regions
      v.region = {{"name", text()}, {"probability", real()}, {"true", maybe_null_text()}, {"correct", chance(0.5)}};
    if (!chance(0.3))
      v.registration = {{"status", chance(0.5) ? "registered" : "failed"}, {"rmse", real()},
                        {"inlier_fraction", real()}, {"note", text()}};
    v.pose_error = pose_error();
    v.pose_error_initial = pose_error();
    v.coverage_after = real();
    if (v.stage == 2 && chance(0.7))
      v.nbv = {{"gain", uniform(0, 1000000)}, {"score", real()}, {"frontier", uniform(0, 5000)},
               {"candidates", uniform(0, 900)}, {"figure", "nbv/step-01.png"}, {"time_s", real()}};
    if (chance(0.6))
      v.map_match = {{"returns", uniform(0, 4000)}, {"inliers", uniform(0, 4000)}, {"rmse_m", real()},
                     {"correction", {finite(), finite(), finite()}}, {"strong", chance(0.5)}, {"accepted", chance(0.5)}};
    if (v.stage == 2 && v.nbv.is_null() && chance(0.5))  // a link view
      v.link = {{"scan", uniform(1, 1 << 30)}, {"to", uniform(1, 1 << 30)}, {"apart_m", real()}};
    return v;
  }
  Pose pose() {
    Eigen::Quaterniond q(finite(), finite(), finite(), finite());
    Pose T = Pose::Identity();
    T.linear() = q.normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(real(), real(), real());
    return T;
  }
  MissionState state() {
    MissionState s;
    s.request_key = "seed=" + std::to_string(uniform(0, 99)) + ";inject=" + text();
    static const char* phases[] = {"stage1", "stage2", "model", "done"};
    s.phase = phases[uniform(0, 3)];
    s.tour = points(6);
    if (s.tour.empty()) s.tour.push_back(point());  // the robot starts at the first view
    s.views_planned = static_cast<std::size_t>(uniform(0, 40));
    s.next_tour = static_cast<std::size_t>(uniform(0, static_cast<int>(s.tour.size())));
    for (int i = uniform(0, 5); i > 0; --i) s.views.push_back(view());
    for (int i = uniform(0, 3); i > 0; --i)
      s.paths.push_back({uniform(-1, 9), points(4), chance(0.5) ? "arrived" : "blocked", real()});
    for (int i = uniform(0, 2); i > 0; --i) s.obstacles.push_back({points(5), text(), text()});
    for (int i = uniform(0, 2); i > 0; --i) s.injected.push_back({{"at", {real(), real()}}, {"heading", real()}});
    for (int i = uniform(0, 3); i > 0; --i) s.pending_registration.push_back(uniform(1, 1 << 30));
    for (int i = uniform(0, 3); i > 0; --i) {
      json link = nullptr;  // a scan some pair registers, or one with no roadmap way to a registered scan
      if (chance(0.6))
        link = {{"scan", uniform(1, 1 << 30)}, {"to", uniform(1, 1 << 30)}, {"apart_m", real()}, {"target", {real(), real()}}};
      s.lone_scans.push_back({{"scan", uniform(1, 1 << 30)}, {"pairs", uniform(0, 6)}, {"accepted", uniform(0, 6)},
                              {"note", text()}, {"link", link}});
    }
    s.distance_m = real();
    s.stage1_coverage = chance(0.3) ? -1 : real();
    s.stop_reason = text();
    s.sim.x = real();
    s.sim.y = real();
    s.sim.heading = real();
    s.sim.time = real();
    s.sim.odometry = {real(), real(), real(), real(), real()};
    s.sim.odo_steps = chance(0.1) ? std::numeric_limits<std::uint64_t>::max() : uniform(0, 100000);
    s.sim.scans = uniform(0, 50);
    s.sim.gps_reads = uniform(0, 500);
    s.sim.compass_reads = uniform(0, 500);
    s.sim.wifi_reads = uniform(0, 500);
    for (int i = uniform(0, 3); i > 0; --i) s.sim.scan_truth.push_back({real(), pose()});
    s.filter = {real(), real(), real(), real(), {}, json::object()};
    for (int i = chance(0.2) ? 0 : 9; i > 0; --i) s.filter.covariance.push_back(real());
    s.filter.extra = {{"snapshot", {real(), real(), real()}}, {"last_absolute", real()},
                      {"marks", {{"7", {real(), real(), real(), real()}}}}};
    if (chance(0.7)) s.add_time("stage1", real());
    if (chance(0.5)) s.add_time("model", real());
    if (chance(0.5)) s.count_fault("registration_failed", uniform(1, 20));
    return s;
  }
};

/// Equal as the convention says: a finite double exactly, a non-finite one as NaN.
void expect_same(double written, double read, const std::string& what) {
  if (std::isfinite(written)) {
    EXPECT_EQ(written, read) << what;
    EXPECT_EQ(std::signbit(written), std::signbit(read)) << what;  // -0.0 too
  } else {
    EXPECT_TRUE(std::isnan(read)) << what << ": " << written << " read back as " << read;
  }
}

void expect_same(const Point2& w, const Point2& r, const std::string& what) {
  expect_same(w.x(), r.x(), what + ".x");
  expect_same(w.y(), r.y(), what + ".y");
}

void expect_same(const std::vector<Point2>& w, const std::vector<Point2>& r, const std::string& what) {
  ASSERT_EQ(w.size(), r.size()) << what;
  for (std::size_t i = 0; i < w.size(); ++i) expect_same(w[i], r[i], what + "[" + std::to_string(i) + "]");
}

/// JSON members: the same structure, numbers by expect_same; a non-finite number
/// written may read back as NaN or (inside the filter's opaque `extra`) as null.
void expect_same(const json& w, const json& r, const std::string& what) {
  if (w.is_number_float() && !std::isfinite(w.get<double>())) {
    EXPECT_TRUE(r.is_null() || (r.is_number() && std::isnan(r.get<double>()))) << what << ": " << r.dump();
    return;
  }
  if (w.is_number_float()) {
    ASSERT_TRUE(r.is_number()) << what << ": " << r.dump();
    expect_same(w.get<double>(), r.get<double>(), what);
    return;
  }
  ASSERT_EQ(w.type_name(), std::string(r.type_name())) << what << ": " << w.dump() << " vs " << r.dump();
  if (w.is_object()) {
    ASSERT_EQ(w.size(), r.size()) << what << ": " << w.dump() << " vs " << r.dump();
    for (const auto& [k, v] : w.items()) {
      ASSERT_TRUE(r.contains(k)) << what << "." << k;
      expect_same(v, r.at(k), what + "." + k);
    }
  } else if (w.is_array()) {
    ASSERT_EQ(w.size(), r.size()) << what;
    for (std::size_t i = 0; i < w.size(); ++i) expect_same(w[i], r[i], what + "[" + std::to_string(i) + "]");
  } else {
    EXPECT_EQ(w, r) << what;
  }
}

/// A number member of a view's JSON, where the convention promises NaN (not null).
void expect_number_member(const json& read, const char* key, const std::string& what) {
  if (read.is_object() && read.contains(key)) {
    EXPECT_TRUE(read.at(key).is_number()) << what << "." << key;
  }
}

void expect_same(const MissionState& w, const MissionState& r) {
  EXPECT_EQ(w.version, r.version);
  EXPECT_EQ(w.request_key, r.request_key);
  EXPECT_EQ(w.phase, r.phase);
  expect_same(w.tour, r.tour, "tour");
  EXPECT_EQ(w.views_planned, r.views_planned);
  EXPECT_EQ(w.next_tour, r.next_tour);
  ASSERT_EQ(w.views.size(), r.views.size());
  for (std::size_t i = 0; i < w.views.size(); ++i) {
    const ViewRecord &a = w.views[i], &b = r.views[i];
    const std::string at = "views[" + std::to_string(i) + "]";
    EXPECT_EQ(a.index, b.index) << at;
    EXPECT_EQ(a.stage, b.stage) << at;
    expect_same(a.target, b.target, at + ".target");
    EXPECT_EQ(a.status, b.status) << at;
    EXPECT_EQ(a.skip_reason, b.skip_reason) << at;
    EXPECT_EQ(a.attempts, b.attempts) << at;
    EXPECT_EQ(a.scan_id, b.scan_id) << at;
    expect_same(a.distance_m, b.distance_m, at + ".distance_m");
    expect_same(a.position_true, b.position_true, at + ".position_true");
    expect_same(a.position_estimated, b.position_estimated, at + ".position_estimated");
    EXPECT_EQ(a.points, b.points) << at;
    expect_same(a.region, b.region, at + ".region");
    expect_same(a.registration, b.registration, at + ".registration");
    expect_same(a.pose_error, b.pose_error, at + ".pose_error");
    expect_same(a.pose_error_initial, b.pose_error_initial, at + ".pose_error_initial");
    expect_same(a.coverage_after, b.coverage_after, at + ".coverage_after");
    expect_same(a.nbv, b.nbv, at + ".nbv");
    expect_same(a.map_match, b.map_match, at + ".map_match");
    expect_same(a.link, b.link, at + ".link");
    expect_number_member(b.link, "apart_m", at + ".link");
    for (const char* k : {"translation_m", "rotation_deg"}) {
      expect_number_member(b.pose_error, k, at + ".pose_error");
      expect_number_member(b.pose_error_initial, k, at + ".pose_error_initial");
    }
    expect_number_member(b.registration, "rmse", at + ".registration");
    expect_number_member(b.region, "probability", at + ".region");
    expect_number_member(b.nbv, "score", at + ".nbv");
    expect_number_member(b.map_match, "rmse_m", at + ".map_match");
  }
  ASSERT_EQ(w.paths.size(), r.paths.size());
  for (std::size_t i = 0; i < w.paths.size(); ++i) {
    const std::string at = "paths[" + std::to_string(i) + "]";
    EXPECT_EQ(w.paths[i].to_view, r.paths[i].to_view) << at;
    expect_same(w.paths[i].points, r.paths[i].points, at + ".points");
    EXPECT_EQ(w.paths[i].status, r.paths[i].status) << at;
    expect_same(w.paths[i].length_m, r.paths[i].length_m, at + ".length_m");
  }
  ASSERT_EQ(w.obstacles.size(), r.obstacles.size());
  for (std::size_t i = 0; i < w.obstacles.size(); ++i) {
    expect_same(w.obstacles[i].outline, r.obstacles[i].outline, "obstacles.outline");
    EXPECT_EQ(w.obstacles[i].what, r.obstacles[i].what);
    EXPECT_EQ(w.obstacles[i].note, r.obstacles[i].note);
  }
  expect_same(w.injected, r.injected, "injected");
  for (const auto& b : r.injected) EXPECT_TRUE(b.at("heading").is_number()) << b.dump();
  EXPECT_EQ(w.pending_registration, r.pending_registration);
  expect_same(w.lone_scans, r.lone_scans, "lone_scans");
  expect_same(w.distance_m, r.distance_m, "distance_m");
  expect_same(w.stage1_coverage, r.stage1_coverage, "stage1_coverage");
  EXPECT_EQ(w.stop_reason, r.stop_reason);
  expect_same(w.sim.x, r.sim.x, "sim.x");
  expect_same(w.sim.y, r.sim.y, "sim.y");
  expect_same(w.sim.heading, r.sim.heading, "sim.heading");
  expect_same(w.sim.time, r.sim.time, "sim.time");
  const auto &o = w.sim.odometry, &p = r.sim.odometry;
  const double ow[] = {o.x, o.y, o.heading, o.distance, o.time}, orr[] = {p.x, p.y, p.heading, p.distance, p.time};
  for (int i = 0; i < 5; ++i) expect_same(ow[i], orr[i], "sim.odometry[" + std::to_string(i) + "]");
  EXPECT_EQ(w.sim.odo_steps, r.sim.odo_steps);
  EXPECT_EQ(w.sim.scans, r.sim.scans);
  EXPECT_EQ(w.sim.gps_reads, r.sim.gps_reads);
  EXPECT_EQ(w.sim.compass_reads, r.sim.compass_reads);
  EXPECT_EQ(w.sim.wifi_reads, r.sim.wifi_reads);
  ASSERT_EQ(w.sim.scan_truth.size(), r.sim.scan_truth.size());
  for (std::size_t i = 0; i < w.sim.scan_truth.size(); ++i) {
    const auto &a = w.sim.scan_truth[i], &b = r.sim.scan_truth[i];
    expect_same(a.time, b.time, "sim.scan_truth.time");
    for (int k = 0; k < 3; ++k) expect_same(a.T_world_scan.translation()[k], b.T_world_scan.translation()[k], "sim.scan_truth.t");
    // Kept as the matrix's entries: the rotation comes back bit for bit (issue 17: a
    // quaternion's rounding showed in a resumed mission's pose errors).
    for (int k = 0; k < 9; ++k)
      expect_same(a.T_world_scan.linear()(k / 3, k % 3), b.T_world_scan.linear()(k / 3, k % 3), "sim.scan_truth.R");
  }
  expect_same(w.filter.x, r.filter.x, "filter.x");
  expect_same(w.filter.y, r.filter.y, "filter.y");
  expect_same(w.filter.heading, r.filter.heading, "filter.heading");
  expect_same(w.filter.time, r.filter.time, "filter.time");
  ASSERT_EQ(w.filter.covariance.size(), r.filter.covariance.size());
  for (std::size_t i = 0; i < w.filter.covariance.size(); ++i)
    expect_same(w.filter.covariance[i], r.filter.covariance[i], "filter.covariance");
  expect_same(w.filter.extra, r.filter.extra, "filter.extra");
  expect_same(w.times, r.times, "times");
  for (const auto& [k, t] : r.times.items()) EXPECT_TRUE(t.is_number()) << "times." << k;
  EXPECT_EQ(w.faults, r.faults);
}

/// As the store keeps it: text.
MissionState through_text(const json& j) { return state_from_json(json::parse(j.dump())); }

TEST(MissionState, RandomStatesWithOptionalFieldsReadBackFieldByField) {
  Gen gen(20260414);
  for (int iteration = 0; iteration < 400; ++iteration) {
    SCOPED_TRACE("iteration " + std::to_string(iteration));
    const MissionState written = gen.state();
    json j = to_json(written);
    // An older writer left the optional members out instead of writing null.
    for (auto& v : j.at("views"))
      for (const char* k : {"region", "registration", "pose_error", "pose_error_initial", "nbv", "map_match", "scan_id", "link"})
        if (v.contains(k) && v.at(k).is_null() && gen.chance(0.5)) v.erase(k);
    const MissionState read = through_text(j);
    expect_same(written, read);
    // Written again, it reads back the same: nothing is lost on a second resume.
    expect_same(written, through_text(to_json(read)));
    if (testing::Test::HasFailure()) break;
  }
}

TEST(MissionState, EmptyStateReadsBack) {
  MissionState s;
  s.tour = {Point2(1, 2)};
  expect_same(s, through_text(to_json(s)));
}

/// What the mission wrote before this reader was fixed, for a skipped view (no scan),
/// a failed registration and a map without regions: resumable now.
TEST(MissionState, ACheckpointWithTheNullsOfASkippedViewAndAFailedRegistrationReads) {
  MissionState s;
  s.tour = {Point2(0, 0), Point2(10, 0)};
  ViewRecord skipped;
  skipped.status = "skipped";
  skipped.skip_reason = "scanner failed 3 times";
  ViewRecord failed;
  failed.index = 1;
  failed.scan_id = 2;
  failed.registration = {{"status", "failed"}, {"rmse", kInf}, {"inlier_fraction", 0.0}, {"note", "too few"}};
  failed.coverage_after = std::numeric_limits<double>::quiet_NaN();
  s.views = {skipped, failed};
  const std::string text = to_json(s).dump();
  for (const char* expected : {R"("scan_id":null)", R"("region":null)", R"("pose_error":null)", R"("rmse":null)",
                               R"("coverage_after":null)"})
    EXPECT_NE(text.find(expected), std::string::npos) << expected;
  const MissionState r = state_from_json(json::parse(text));
  ASSERT_EQ(r.views.size(), 2u);
  EXPECT_EQ(r.views[0].scan_id, 0);
  EXPECT_TRUE(r.views[0].region.is_null());
  EXPECT_TRUE(r.views[1].pose_error.is_null());
  EXPECT_TRUE(std::isnan(r.views[1].registration.at("rmse").get<double>()));
  EXPECT_TRUE(std::isnan(r.views[1].coverage_after));
  EXPECT_TRUE(std::isnan(number_in(r.views[1].pose_error, "translation_m")));
}

/// The BadInput message for the checkpoint `j` after `damage`.
std::string error_after(const std::function<void(json&)>& damage) {
  MissionState s;
  s.tour = {Point2(0, 0), Point2(5, 5)};
  ViewRecord v;
  v.scan_id = 1;
  v.pose_error = {{"translation_m", 0.01}, {"rotation_deg", 0.1}};
  s.views = {v, v};
  s.paths.push_back({0, {Point2(0, 0), Point2(5, 5)}, "arrived", 7.1});
  s.add_time("stage1", 3);
  s.sim.scan_truth.push_back({1.0, Pose::Identity()});
  json j = json::parse(to_json(s).dump());
  damage(j);
  try {
    state_from_json(j);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
    const std::string m = e.what();
    EXPECT_EQ(m.find("json.exception"), std::string::npos) << m;
    return m;
  }
  ADD_FAILURE() << "no error for " << j.dump();
  return {};
}

TEST(MissionState, ADamagedCheckpointNamesTheKey) {
  const std::pair<std::function<void(json&)>, const char*> cases[] = {
      {[](json& j) { j["views"][1].erase("target"); }, "damaged: views[1].target is missing"},
      {[](json& j) { j["views"][0]["status"] = 5; }, "views[0].status must be a string, not a number"},
      {[](json& j) { j["views"][0]["index"] = nullptr; }, "views[0].index must be an integer, not null"},
      {[](json& j) { j["views"][1]["target"] = json::array({1}); }, "views[1].target must be a point [x, y]"},
      {[](json& j) { j["views"][0]["pose_error"] = 3; }, "views[0].pose_error must be an object, not a number"},
      {[](json& j) { j["views"][0]["pose_error"]["translation_m"] = "far"; },
       "views[0].pose_error.translation_m must be a number, not a string"},
      {[](json& j) { j["views"][0]["scan_id"] = -4; }, "views[0].scan_id must be in 0.."},
      {[](json& j) { j["views"][0]["distance_m"] = true; }, "views[0].distance_m must be a number, not a boolean"},
      {[](json& j) { j["paths"][0]["points"][1] = "x"; }, "paths[0].points[1] must be an array, not a string"},
      {[](json& j) { j.erase("request_key"); }, "damaged: request_key is missing"},
      {[](json& j) { j["filter"]["covariance"] = "x"; }, "filter.covariance must be an array, not a string"},
      {[](json& j) { j["sim"]["counters"][2] = -1; }, "sim.counters[2] must be a count"},
      {[](json& j) { j["sim"]["scan_truth"][0].erase(7); }, "sim.scan_truth[0] must hold 13 numbers (time, x, y, z, the rotation's 9 entries), not 12"},
      {[](json& j) { j["sim"]["scan_truth"][0][5] = 2.0; }, "sim.scan_truth[0] must hold a rotation matrix"},
      {[](json& j) { j["sim"]["scan_truth"][0][6] = "x"; }, "sim.scan_truth[0][6] must be a number, not a string"},
      {[](json& j) { j["times"]["stage1"] = "long"; }, "times.stage1 must be a number, not a string"},
      {[](json& j) { j["faults"]["x"] = 0.5; }, "faults.x must be an integer, not a number"},
      {[](json& j) { j["pending_registration"] = json::array({0}); }, "pending_registration[0] must be in 1.."},
      {[](json& j) { j["phase"] = "stage3"; }, "phase must be stage1, stage2, model or done"},
      {[](json& j) { j["next_tour"] = 3; }, "next_tour is past the tour's end (2 views)"},
      {[](json& j) { j["tour"] = json::array(); }, "tour holds no view"},
      {[](json& j) { j["injected"] = json::array({json{{"at", {1, 2}}}}); }, "injected[0].heading is missing"},
      {[](json& j) { j = json::array(); }, "damaged: the checkpoint must be an object, not an array"},
      {[](json& j) { j.erase("version"); }, "damaged: version is missing"},
      {[](json& j) { j["version"] = 1; }, "mission checkpoint version 1 is not one this vantage continues (2)"},
      {[](json& j) { j["version"] = "2"; }, "mission checkpoint version \"2\" is not one"},
  };
  for (const auto& [damage, expected] : cases) {
    const std::string m = error_after(damage);
    EXPECT_NE(m.find(expected), std::string::npos) << "expected \"" << expected << "\", got \"" << m << "\"";
  }
}

// Issue 17: the checkpoint text is stored bytes: deep nesting (copied and dumped
// recursively on the next save) is refused before parsing, and the members a later
// step reads with json::value() are type-checked here, not met as a raw type_error.
TEST(MissionState, CheckpointTextIsDepthLimitedAndTypeChecked) {
  auto text_error = [](const std::string& text) {
    try {
      state_from_text(text, "site.vantage");
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
      return std::string(e.what());
    }
    ADD_FAILURE() << "no error for " << text.substr(0, 80);
    return std::string();
  };
  EXPECT_NE(text_error(std::string(5000, '[') + std::string(5000, ']'))
                .find("site.vantage:1: the checkpoint 'mission' is damaged: JSON nests arrays and objects deeper than 100"),
            std::string::npos);
  EXPECT_NE(text_error("{\"version\": ").find("site.vantage: the checkpoint 'mission' is not JSON"), std::string::npos);
  EXPECT_NE(text_error("{}").find("site.vantage: mission checkpoint is damaged: version is missing"), std::string::npos);
  EXPECT_NE(error_after([](json& j) { j["views"][0]["map_match"] = {{"strong", "yes"}}; })
                .find("views[0].map_match.strong must be true or false, not a string"),
            std::string::npos);
  EXPECT_NE(error_after([](json& j) { j["views"][0]["map_match"] = {{"inliers", "many"}}; })
                .find("views[0].map_match.inliers must be a number, not a string"),
            std::string::npos);
  try {
    checkpoint_json("{\"a\": nul", "site.vantage", "mission_model");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("site.vantage: the checkpoint 'mission_model' is not JSON"), std::string::npos)
        << e.what();
  }
}

// The fuzz target's seeds (fuzz/corpus/checkpoint) are checkpoints this version
// continues, so that fuzzing starts from inputs that reach every field.
TEST(MissionState, FuzzSeedsAreCheckpointsThisVersionContinues) {
  const std::filesystem::path dir = std::filesystem::path(VANTAGE_SOURCE_DIR) / "fuzz/corpus/checkpoint";
  int seeds = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(e.path(), std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    EXPECT_NO_THROW(state_from_text(text, e.path().string())) << e.path();
    ++seeds;
  }
  EXPECT_GE(seeds, 2);
}

TEST(MissionState, NumberInIsNaNForAnythingButANumber) {
  EXPECT_EQ(number_in(json{{"a", 2.5}}, "a"), 2.5);
  for (const json& j : {json(nullptr), json{{"a", nullptr}}, json{{"a", "1"}}, json{{"b", 1}}, json::array({1})})
    EXPECT_TRUE(std::isnan(number_in(j, "a"))) << j.dump();
}

}  // namespace
}  // namespace vantage::jobs::mission
