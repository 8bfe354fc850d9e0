// The mission on a real OpenStreetMap site (issue 14): a crop of the Hamburg extract in
// ../shared/data/osm (© OpenStreetMap contributors, ODbL 1.0), short missions with coarse
// sweeps. Every stage-1 view planned is reached and scanned, nothing is planned inside a
// building, the map's own buildings never become obstacles, the mission stops by itself,
// and a mission killed at random points resumes to the same views. Also the stop rules
// of stage 2 and the scan-to-map match that re-localizes the robot.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <random>

#include <sys/wait.h>

#include "../../jobs/src/mission_map_match.hpp"
#include "mission_fixtures.hpp"
#include "test_support.hpp"
#include "vantage/jobs/mission.hpp"
#include "vantage/storage/site_map_crop.hpp"
#include "vantage/storage/site_map_io.hpp"

namespace vantage::jobs {
namespace {

using nlohmann::json;
using test::TempDir;
using test_fixtures::read_json;
using test_fixtures::view_list;

/// 20 or so houses, sheds and garages of Hamburg-Stellingen, lon/lat, no scene.json.
std::string crop_hamburg(const TempDir& dir) {
  const std::string path = test::shared_data("osm/residential-allotments-hamburg.osm").string();
  const std::string out = dir.file("hamburg.osm");
  crop_site_map(path, parse_crop_box("9.9351,53.5945,9.9378,53.5961"), out);
  return out;
}

MissionRequest short_request(const std::string& site, const std::string& out) {
  MissionRequest r;
  r.site = site;
  r.out_dir = out;
  r.seed = 2;
  r.voxel_size = 1.0;
  r.samples = 300;
  r.scan.h_resolution = r.scan.v_resolution = 0.6 * M_PI / 180;
  r.scan.max_range = 60;
  r.max_views = 8;
  return r;
}

TEST(RealSiteMission, EveryPlannedViewIsScannedAndTheMapNeverBecomesAnObstacle) {
  if (!std::filesystem::exists(test::shared_data("osm/residential-allotments-hamburg.osm")))
    GTEST_SKIP() << "shared data missing: " << test::shared_data("osm");
  TempDir dir;
  Engine engine({.threads = 2});
  const MissionResult r = run_mission(engine, short_request(crop_hamburg(dir), dir.file("out")));
  ASSERT_TRUE(r.finished) << r.stop_reason;
  const json s = json::parse(r.summary_json);
  int attempted = 0;
  for (const auto& v : s.at("views")) {
    if (v.at("stage") != 1) continue;
    ++attempted;
    EXPECT_EQ(v.at("status"), "scanned") << v.dump();
    EXPECT_EQ(v.value("skip_reason", "").find("inside"), std::string::npos) << v.dump();
  }
  EXPECT_GE(attempted, 6);
  // Every scan says what placed it, and the batch record counts the same.
  const json& batch = s.at("model").at("batch_registration");
  std::map<std::string, int> by;
  for (const auto& v : s.at("views")) {
    if (v.at("status") != "scanned") continue;
    const json& reg = v.at("registration");
    ASSERT_TRUE(reg.is_object()) << v.dump();
    if (reg.contains("by")) {
      EXPECT_EQ(reg.at("status"), "registered") << v.dump();
      ++by[reg.at("by").get<std::string>()];
    } else {
      EXPECT_EQ(reg.at("status"), "failed") << v.dump();
      ++by["failed"];
    }
  }
  EXPECT_EQ(by["pose graph"], batch.at("registered_by_graph").get<int>()) << batch.dump();
  EXPECT_EQ(by["model"], batch.at("registered_by_model_only").get<int>()) << batch.dump();
  EXPECT_EQ(by["map"], batch.at("registered_to_map_only").get<int>()) << batch.dump();
  EXPECT_EQ(by["failed"], batch.at("failed").get<int>()) << batch.dump();
  EXPECT_GT(by["pose graph"], 0) << batch.dump();
  EXPECT_EQ(s.at("obstacles_added").size(), 0u) << s.at("obstacles_added").dump();
  EXPECT_EQ(s.at("faults").value("blocked_by_map", 0), 0) << s.at("faults").dump();
  EXPECT_EQ(s.at("faults").value("paths_blocked", 0), 0) << s.at("faults").dump();
  // Eight coarse views of a large crop: a start, whose coverage registration keeps.
  const double cov = s.at("coverage").at("surface").get<double>();
  EXPECT_GT(cov, 0.05);
  EXPECT_NEAR(cov, s.at("coverage").at("surface_true_poses").get<double>(), 0.01);
  EXPECT_TRUE(std::filesystem::exists(dir.file("out/report.html")));
}

/// The registration of scan `id` in `summary`: its view's record.
json registration_of(const json& summary, std::int64_t id) {
  for (const auto& v : summary.at("views"))
    if (v.at("scan_id").is_number() && v.at("scan_id").get<std::int64_t>() == id) return v.at("registration");
  return nullptr;
}

// Stage-1 scan 46 of this crop, seed 3, coarse sweeps, stands 89 m by road from the scan
// it is nearest to, and its one candidate pair has too little overlap: without a link view
// the final pose graph leaves it unregistered (issue 14, item 7; Hamburg seed 3 of the
// benchmark had two such scans). Stage 2 takes one link view for it first, and the graph
// registers it by that pair.
TEST(RealSiteMission, AScanNoPairRegistersGetsALinkViewAndTheFinalGraphRegistersIt) {
  if (!std::filesystem::exists(test::shared_data("osm/residential-allotments-hamburg.osm")))
    GTEST_SKIP() << "shared data missing: " << test::shared_data("osm");
  TempDir dir;
  Engine engine({.threads = 2});
  MissionRequest r = short_request(crop_hamburg(dir), dir.file("without"));
  r.seed = 3;
  r.scan.max_range = MissionRequest::mission_scan_settings().max_range;  // the mission's own range
  r.max_views = 48;  // the 47 stage-1 views and one more
  r.config.stage2.link_views = false;
  const json without = json::parse(run_mission(engine, r).summary_json);
  r.out_dir = dir.file("with");
  r.config.stage2.link_views = true;
  const json with = json::parse(run_mission(engine, r).summary_json);
  ASSERT_EQ(with.at("stages").at("stage1").at("views_scanned"), 47) << with.at("stages").dump();
  EXPECT_EQ(registration_of(without, 46).at("status"), "failed") << registration_of(without, 46).dump();
  // Judged: no pair of its was accepted, and a link view was planned for it.
  json judged;
  for (const auto& l : with.at("lone_scans"))
    if (l.at("scan") == 46) judged = l;
  ASSERT_TRUE(judged.is_object()) << with.at("lone_scans").dump();
  EXPECT_EQ(judged.at("accepted"), 0) << judged.dump();
  ASSERT_TRUE(judged.at("link").is_object()) << judged.dump();
  EXPECT_LE(judged.at("link").at("apart_m").get<double>(), 200.0) << judged.dump();
  // The first stage-2 view is that link, scanned, and the final graph registers both.
  const json& link_view = with.at("views").at(47);
  ASSERT_EQ(link_view.at("stage"), 2) << link_view.dump();
  ASSERT_TRUE(link_view.contains("link")) << link_view.dump();
  EXPECT_EQ(link_view.at("link").at("scan"), 46);
  EXPECT_EQ(link_view.at("status"), "scanned") << link_view.dump();
  EXPECT_EQ(with.at("stages").at("stage2").at("link_views"), 1);
  const json reg = registration_of(with, 46);
  EXPECT_EQ(reg.at("status"), "registered") << reg.dump();
  EXPECT_EQ(reg.value("by", ""), "pose graph") << reg.dump();
  EXPECT_LT(with.at("model").at("batch_registration").at("failed").get<int>(),
            without.at("model").at("batch_registration").at("failed").get<int>());
  EXPECT_EQ(registration_of(with, link_view.at("scan_id").get<std::int64_t>()).at("status"), "registered");
  std::ifstream report(dir.file("with/report.html"));
  const std::string html((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("link for scan 46"), std::string::npos);
  EXPECT_NE(html.find("1 of them link views"), std::string::npos);
}

TEST(RealSiteMission, KilledAtRandomPointsResumesToTheSameViews) {
  if (!std::filesystem::exists(test::shared_data("osm/residential-allotments-hamburg.osm")))
    GTEST_SKIP() << "shared data missing: " << test::shared_data("osm");
  TempDir dir;
  const std::string common =
      crop_hamburg(dir) + " --seed 2 --voxel 1 --samples 300 --scan-resolution 0.6 --max-views 6";
  const auto whole = test::run_vantage("mission " + common + " -o " + dir.file("whole") + " --json");
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  const json expected = json::parse(whole.out);
  const double wall = expected.at("time_s").at("total").get<double>();
  std::mt19937 rng(20261220);
  std::uniform_real_distribution<double> share(0.1, 0.7);
  int kills = 0;
  bool finished = false;
  for (int round = 0; round < 10 && !finished; ++round) {
    const std::string args = "mission " + common + " -o " + dir.file("killed") + (round ? " --resume" : "");
    const double after = round < 6 ? std::max(0.5, share(rng) * wall) : 600.0;
    char cmd[64];
    std::snprintf(cmd, sizeof cmd, "timeout -s KILL %.2f ", after);
    const int status = std::system((std::string(cmd) + "'" + VANTAGE_CLI_PATH + "' " + args + " >/dev/null 2>&1").c_str());
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (code == 137) {
      ++kills;
      ASSERT_TRUE(test_fixtures::store_lock_released(dir.file("killed/site.vantage")))
          << "round " << round << ": the killed mission's store lock was not released in 10 s";
      continue;
    }
    ASSERT_EQ(code, 0) << "round " << round << ": " << args;
    finished = true;
  }
  ASSERT_TRUE(finished);
  EXPECT_GE(kills, 1);
  EXPECT_EQ(view_list(read_json(dir.file("killed/summary.json"))), view_list(expected));
}

std::string mission_site() { return std::string(VANTAGE_SOURCE_DIR) + "/test/data/mission_site"; }

TEST(MissionStopRules, ViewsInARowThatCouldNotBeScannedEndStageTwo) {
  TempDir dir;
  Engine engine({.threads = 2});
  MissionRequest r = short_request(mission_site(), dir.file("out"));
  r.max_views = 0;  // no budget: the rule must end it
  r.inject = "scanner-fail=0.6";
  r.scan_attempts = 1;
  r.config.stage2.max_unscanned_in_row = 2;
  r.config.stage2.stall_views = 0;
  const MissionResult m = run_mission(engine, r);
  ASSERT_TRUE(m.finished);
  EXPECT_NE(m.stop_reason.find("2 views in a row not scanned"), std::string::npos) << m.stop_reason;
  const json s = json::parse(m.summary_json);
  std::vector<std::string> stage2;
  for (const auto& v : s.at("views"))
    if (v.at("stage") == 2) stage2.push_back(v.at("status"));
  ASSERT_GE(stage2.size(), 2u);
  EXPECT_EQ(stage2[stage2.size() - 1], "skipped");
  EXPECT_EQ(stage2[stage2.size() - 2], "skipped");
}

TEST(MissionStopRules, ScansThatGrowTheSeenFacadeTooLittleEndStageTwo) {
  TempDir dir;
  Engine engine({.threads = 2});
  MissionRequest r = short_request(mission_site(), dir.file("out"));
  r.max_views = 0;
  r.config.stage2.stall_views = 1;
  r.config.stage2.stall_gain = 0.5;  // no single scan grows the seen facade by half
  const MissionResult m = run_mission(engine, r);
  ASSERT_TRUE(m.finished);
  EXPECT_NE(m.stop_reason.find("the last 1 views grew the seen facade by"), std::string::npos) << m.stop_reason;
  EXPECT_EQ(m.stage2_views, 1);
  // The rule reads the robot's own model, recorded per view.
  const json s = json::parse(m.summary_json);
  for (const auto& v : s.at("views")) {
    if (v.at("status") == "scanned") {
      EXPECT_GT(v.at("surface_after").get<std::int64_t>(), 0);
    }
  }
}

TEST(MissionStopRules, BadStopRuleSettingsNameTheKey) {
  MissionRequest r = short_request(mission_site(), "out");
  r.config.stage2.max_unscanned_in_row = 0;
  EXPECT_THROW(r.validate(), Error);
  r = short_request(mission_site(), "out");
  r.config.stage2.stall_gain = 2;
  try {
    r.validate();
    FAIL() << "accepted a stall gain of 200 %";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("stage2.stall_gain"), std::string::npos) << e.what();
  }
}

/// A building over the box [x0, x1] x [y0, y1].
MapFeature box_building(double x0, double y0, double x1, double y1) {
  MapFeature f;
  f.kind = FeatureKind::building;
  f.polygon.outer = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  return f;
}

/// A generated site outline, the box [-half_x, half_x] x [-half_y, half_y].
MapFeature generated_site(double half_x, double half_y) {
  MapFeature site;
  site.kind = FeatureKind::site;
  site.generated = true;
  site.polygon.outer = {{-half_x, -half_y}, {half_x, -half_y}, {half_x, half_y}, {-half_x, half_y}};
  return site;
}

/// Returns on the walls of an L of buildings seen from an estimate that is off by a known
/// shift and turn: the match recovers them.
TEST(MapMatch, RecoversAKnownPoseErrorFromReturnsOnTheMapsWalls) {
  SiteMap map;
  map.features = {box_building(5, -20, 15, 20), box_building(-20, 8, 4, 18), generated_site(60, 60)};
  const planning::PlanningScene scene(map, 0.5, 0);
  // True pose at the origin; the estimate is 0.3 m east, 0.2 m south and 2 degrees off.
  const Eigen::Vector3d error(0.3, -0.2, 2 * M_PI / 180);
  std::vector<Point2> returns;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.01);
  for (double y = -15; y <= 15; y += 0.2) returns.emplace_back(5 + noise(rng), y);   // east wall
  for (double x = -18; x <= 3; x += 0.2) returns.emplace_back(x, 8 + noise(rng));    // north wall
  const double c = std::cos(error.z()), s = std::sin(error.z());
  for (Point2& p : returns) p = Point2(c * p.x() - s * p.y(), s * p.x() + c * p.y()) + error.head<2>();
  const Point2 pivot = error.head<2>();
  const mission::MapMatch m = mission::match_to_map(scene, returns, pivot);
  ASSERT_TRUE(m.success) << m.note;
  // The correction takes the estimate back to the truth: rotating the returns by
  // -2 degrees about the estimate and shifting them puts them on the walls.
  EXPECT_NEAR(m.correction.z(), -error.z(), 1e-3);
  const Point2 corrected = pivot + m.correction.head<2>();
  EXPECT_LT(corrected.norm(), 0.02) << corrected.transpose();
  EXPECT_LT(m.rmse, 0.02);
  EXPECT_GT(m.inliers, 200u);
}

TEST(MapMatch, ASingleWallLeavesTheDirectionAlongItUncertain) {
  SiteMap map;
  MapFeature wall;
  wall.kind = FeatureKind::building;
  wall.polygon.outer = {{5, -30}, {8, -30}, {8, 30}, {5, 30}};
  MapFeature site;
  site.kind = FeatureKind::site;
  site.generated = true;
  site.polygon.outer = {{-60, -60}, {60, -60}, {60, 60}, {-60, 60}};
  map.features = {wall, site};
  const planning::PlanningScene scene(map, 0.5, 0);
  std::vector<Point2> returns;
  for (double y = -10; y <= 10; y += 0.1) returns.emplace_back(5.2, y);  // the estimate is 0.2 m east of the truth
  const mission::MapMatch m = mission::match_to_map(scene, returns, Point2(0, 0));
  ASSERT_TRUE(m.success) << m.note;
  EXPECT_NEAR(m.correction.x(), -0.2, 1e-3);
  EXPECT_LT(m.covariance(0, 0), 1e-3);
  EXPECT_GT(m.covariance(1, 1), 1.0);  // along the wall: nothing known
}

/// Three houses of different sizes around a yard, the robot at the origin; the returns of
/// its look on their walls facing it.
struct Yard {
  planning::PlanningScene scene;
  std::vector<Point2> returns;  // at the truth
  static SiteMap map() {
    SiteMap m;
    m.features = {box_building(5, -20, 15, 20), box_building(-20, 8, 4, 18), box_building(-25, -14, -9, -6),
                  generated_site(60, 60)};
    return m;
  }
  Yard() : scene(map(), 0.5, 0) {
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0, 0.01);
    for (double y = -15; y <= 15; y += 0.2) returns.emplace_back(5 + noise(rng), y);    // east house, west wall
    for (double x = -18; x <= 3; x += 0.2) returns.emplace_back(x, 8 + noise(rng));     // north house, south wall
    for (double x = -24; x <= -10; x += 0.2) returns.emplace_back(x, -6 + noise(rng));  // south-west house, north wall
    for (double y = -13; y <= -7; y += 0.2) returns.emplace_back(-9 + noise(rng), y);   // and its east wall
  }
};

TEST(MapMatch, AnEstimateEightMetresOffIsRecoveredByTheWideSearchNotTheNearOne) {
  // Higashimurayama seed 1 with the smallest cover: 5.9 m of drift in a lane without GPS
  // put the estimate inside a house, and the near match (3 m gate) did not recover it.
  const Yard yard;
  const Point2 error(8.5, -0.3);  // the estimate: inside the east house
  std::vector<Point2> returns;
  for (const Point2& p : yard.returns) returns.push_back(p + error);
  ASSERT_FALSE(yard.scene.is_free(error));
  const mission::MapMatch near = mission::match_to_map(yard.scene, returns, error);
  EXPECT_FALSE(near.success && (error + near.correction.head<2>()).norm() < 0.1) << "the near match is not what recovers it";
  const mission::MapMatch wide = mission::wide_match_to_map(yard.scene, returns, error);
  ASSERT_TRUE(wide.success) << wide.note;
  EXPECT_LT((error + wide.correction.head<2>()).norm(), 0.05) << wide.correction.transpose();
  EXPECT_NEAR(wide.correction.z(), 0, 1e-3);
  EXPECT_GT(2 * wide.inliers, returns.size());
}

TEST(MapMatch, TheWideSearchRefusesARepeatedStreetItCannotTellApart) {
  // Terraced houses in a row, the same every 10 m: a match one house along fits as well.
  SiteMap map;
  for (int k = -6; k <= 6; ++k) map.features.push_back(box_building(10.0 * k - 4, 5, 10.0 * k + 4, 15));
  map.features.push_back(generated_site(90, 60));
  const planning::PlanningScene scene(map, 0.5, 0);
  std::vector<Point2> returns;  // the facades' south walls and the gaps' sides, seen from the origin
  for (int k = -2; k <= 2; ++k) {
    for (double x = 10.0 * k - 4; x <= 10.0 * k + 4; x += 0.2) returns.emplace_back(x + 0.3, 5);
    for (double y = 5; y <= 9; y += 0.2) returns.emplace_back(10.0 * k + 4 + 0.3, y);
  }
  const mission::MapMatch wide = mission::wide_match_to_map(scene, returns, Point2(0.3, 0));
  EXPECT_FALSE(wide.success);
  EXPECT_NE(wide.note.find("ambiguous"), std::string::npos) << wide.note;
}

TEST(MapMatch, TooFewReturnsOnTheMapIsNoMatch) {
  SiteMap map;
  MapFeature site;
  site.kind = FeatureKind::site;
  site.polygon.outer = {{-60, -60}, {60, -60}, {60, 60}, {-60, 60}};
  map.features = {site};
  const planning::PlanningScene scene(map, 0.5, 0);
  const mission::MapMatch m = mission::match_to_map(scene, {{1, 1}, {2, 2}}, Point2(0, 0));
  EXPECT_FALSE(m.success);
  EXPECT_NE(m.note.find("only 0 returns"), std::string::npos) << m.note;
}

}  // namespace
}  // namespace vantage::jobs
