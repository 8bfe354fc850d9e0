// Multi-scan registration on simulated scans of examples/quad with exact ground truth:
// a loop of eight scans round building b-6 whose initial poses drift (as odometry does)
// closes in the pose graph; a wrong pair does not bend the map; scans with an injected
// error of 0.5 m and 3 deg come back to the truth; the store job writes the poses.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <nlohmann/json.hpp>

#include "sim_fixture.hpp"
#include "test_support.hpp"
#include "vantage/engine/engine.hpp"
#include "vantage/jobs/register_job.hpp"
#include "vantage/registration/batch.hpp"

namespace vantage::registration {
namespace {

using namespace test;

/// Eight scans on the streets round b-6 (63..93 x 63..91 m). The estimates drift by
/// 6 cm and 0.3 deg a step; the first scan's pose is known to 1 mm (the start).
struct LoopScans {
  std::vector<Pose> truth;
  std::vector<ScanInput> scans;
  LoopScans() {
    const double xy[8][2] = {{54, 53}, {78, 53}, {102, 53}, {102, 77}, {102, 101}, {78, 101}, {54, 101}, {54, 77}};
    Pose drift = Pose::Identity();
    for (int i = 0; i < 8; ++i) {
      truth.push_back(scan_pose(xy[i][0], xy[i][1], 0.4 * i));
      ScanInput s;
      s.id = i + 1;
      s.points = scan_at(truth.back(), 100 + i);
      // Drift about the first scanner, as dead reckoning from there accumulates it.
      s.T_world_scan = truth[0] * drift * truth[0].inverse() * truth.back();
      // A covariance that matches the drift: heading error times the distance from the
      // start, plus the translation drift.
      PoseCovariance cov = PoseCovariance::Zero();
      const double sr = i == 0 ? 1e-4 : 0.3 * i * M_PI / 180;
      const double st = i == 0 ? 1e-3 : 0.06 * i + sr * (truth.back().translation() - truth[0].translation()).norm();
      cov.diagonal() << st * st, st * st, st * st, sr * sr, sr * sr, sr * sr;
      s.covariance = cov;
      scans.push_back(std::move(s));
      drift = perturbation(0.06, {1, 0.5, 0.1}, 0.3, {0.05, 0.05, 1}) * drift;
    }
  }
  double max_terr(const std::vector<Pose>& T) const {
    double m = 0;
    for (std::size_t i = 0; i < T.size(); ++i) m = std::max(m, translation_error(T[i], truth[i]));
    return m;
  }
  double max_rerr(const std::vector<Pose>& T) const {
    double m = 0;
    for (std::size_t i = 0; i < T.size(); ++i) m = std::max(m, rotation_error_deg(T[i], truth[i]));
    return m;
  }
};

const LoopScans& loop() {
  static const LoopScans l;
  return l;
}

std::vector<Pose> initial(const std::vector<ScanInput>& s) {
  std::vector<Pose> T;
  for (const auto& x : s) T.push_back(x.T_world_scan);
  return T;
}

TEST(BatchSim, ALoopOfDriftedScansCloses) {
  const auto& l = loop();
  ASSERT_GT(l.max_terr(initial(l.scans)), 0.3);
  const BatchResult r = register_batch(l.scans);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_LT(l.max_terr(r.T_world_scan), 0.02) << r.message;
  EXPECT_LT(l.max_rerr(r.T_world_scan), 0.1) << r.message;
  bool closure = false;  // the pair (last, first) registered: the loop is closed by an edge
  for (const auto& p : r.pairs) closure |= p.target == 0 && p.source == 7 && p.icp.converged;
  EXPECT_TRUE(closure);
  for (const auto& q : r.quality) {
    EXPECT_EQ(q.status, RegistrationStatus::registered) << q.note;
    EXPECT_GT(q.inlier_fraction, 0.05);
    EXPECT_NE(q.note.find("pose graph"), std::string::npos);
  }
}

TEST(BatchSim, AWrongPairDoesNotBendTheMap) {
  const auto& l = loop();
  std::vector<Pose> T = initial(l.scans);
  std::vector<BoundingBox> boxes;
  for (const auto& s : l.scans) boxes.push_back(BoundingBox::of(s.points));
  const BatchConfig config;
  const auto pairs = candidate_pairs(T, boxes, config);
  auto results = register_pairs(prepare_scans(l.scans, config.icp), T, pairs, config.icp);
  // One ICP result converged to a wrong answer, 1 m and 5 deg off, with full confidence.
  results[1].icp.T_target_source = results[1].icp.T_target_source * perturbation(1.0, {1, 1, 0}, 5, {0, 0, 1});
  const BatchResult r = solve_batch(l.scans, results, config);
  ASSERT_TRUE(r.ok);
  EXPECT_LT(l.max_terr(r.T_world_scan), 0.02);
  EXPECT_LT(l.max_rerr(r.T_world_scan), 0.1);
  std::size_t outliers = 0;
  for (bool o : r.graph.edge_outlier) outliers += o;
  EXPECT_GE(outliers, 1u);
}

TEST(BatchSim, InjectedErrorsAreRemovedAndTooLittleOverlapKeepsThePose) {
  // Scan 1 at its true pose (known); scans 2 and 3 off by 0.5 m and 3 deg; scan 4 across
  // the site, overlapping none of them, off too: it must keep its pose, flagged failed.
  const Pose truth[] = {scan_pose(54, 53, 0.2), scan_pose(78, 53, -1.0), scan_pose(54, 77, 2.5),
                        scan_pose(198, 149, 0.0)};
  const Pose err[] = {Pose::Identity(), perturbation(0.5, {1, -0.6, 0.1}, 3, {0.2, 0.1, 1}),
                      perturbation(0.5, {-0.3, 1, -0.2}, 3, {1, 0.3, 0.5}),
                      perturbation(0.5, {1, 1, 0}, 3, {0, 0, 1})};
  std::vector<ScanInput> scans;
  for (int i = 0; i < 4; ++i) {
    ScanInput s;
    s.id = 10 + i;
    s.points = scan_at(truth[i], 200 + i);
    s.T_world_scan = truth[i] * err[i];
    PoseCovariance cov = PoseCovariance::Identity() * (i == 0 ? 1e-8 : 0.25);
    s.covariance = cov;
    scans.push_back(std::move(s));
  }
  BatchConfig config;
  config.max_pair_distance = 200;  // let scan 4 be tried against the others
  const BatchResult r = register_batch(scans, config);
  ASSERT_TRUE(r.ok) << r.message;
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(r.quality[i].status, RegistrationStatus::registered) << i << ": " << r.quality[i].note;
    EXPECT_LT(translation_error(r.T_world_scan[i], truth[i]), 0.02) << i;
    EXPECT_LT(rotation_error_deg(r.T_world_scan[i], truth[i]), 0.1) << i;
  }
  EXPECT_EQ(r.quality[3].status, RegistrationStatus::failed);
  EXPECT_NE(r.quality[3].note.find("too little overlap"), std::string::npos) << r.quality[3].note;
  EXPECT_EQ(r.T_world_scan[3].matrix(), scans[3].T_world_scan.matrix());
}

TEST(BatchSim, SameResultAtOneAndTwoThreads) {
  const auto& l = loop();
  const std::vector<ScanInput> four(l.scans.begin(), l.scans.begin() + 4);
  BatchResult r[2];
  for (int t = 0; t < 2; ++t) tbb::task_arena(t + 1).execute([&] { r[t] = register_batch(four); });
  ASSERT_EQ(r[0].T_world_scan.size(), r[1].T_world_scan.size());
  for (std::size_t i = 0; i < four.size(); ++i) EXPECT_EQ(r[0].T_world_scan[i].matrix(), r[1].T_world_scan[i].matrix());
  EXPECT_EQ(r[0].graph.final_cost, r[1].graph.final_cost);
}

TEST(RegisterStore, WritesRegisteredPosesAndKeepsTheInitialOnes) {
  const auto& l = loop();
  vantage::test::TempDir dir;
  const std::string path = dir.file("site.vantage");
  {
    ScanStore store(path, {.create_if_missing = true});
    for (int i = 0; i < 4; ++i) {
      ScanMetadata meta;
      meta.name = "scan " + std::to_string(i);
      meta.T_world_scan = l.scans[i].T_world_scan;
      meta.covariance = l.scans[i].covariance;
      store.add_scan(meta, l.scans[i].points);
    }
  }
  // The CLI end to end (the job underneath): JSON out, poses in the store.
  const auto out = vantage::test::run_vantage("register '" + path + "' --json --threads 2");
  ASSERT_EQ(out.exit_code, 0) << out.err;
  const auto j = nlohmann::json::parse(out.out);
  EXPECT_EQ(j["registered"], 4);
  EXPECT_EQ(j["scans"].size(), 4u);
  EXPECT_GE(j["edges"].get<int>(), 3);
  ScanStore store(path, {.read_only = true});
  const auto infos = store.scans();
  ASSERT_EQ(infos.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    const auto& info = infos[i];
    ASSERT_TRUE(info.T_world_scan_registered.has_value());
    EXPECT_EQ(info.registration.status, RegistrationStatus::registered);
    EXPECT_GT(info.registration.inlier_fraction, 0.05);
    EXPECT_LT(translation_error(*info.T_world_scan_registered, l.truth[i]), 0.02);
    EXPECT_TRUE(info.meta.T_world_scan.isApprox(l.scans[i].T_world_scan, 1e-12));  // the initial pose stays
  }
  // A missing store: exit 2 naming it, nothing created.
  const auto bad = vantage::test::run_vantage("register '" + dir.file("none.vantage") + "'");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("none.vantage"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("none.vantage")));
}

TEST(RegisterStore, IncrementalRegistersOnlyTheNewScans) {
  const Pose truth[] = {scan_pose(54, 53, 0.2), scan_pose(78, 53, -1.0), scan_pose(198, 149, 0.0)};
  const Pose err[] = {Pose::Identity(), perturbation(0.5, {1, -0.6, 0.1}, 3, {0.2, 0.1, 1}),
                      perturbation(0.5, {1, 1, 0}, 3, {0, 0, 1})};
  vantage::test::TempDir dir;
  const std::string path = dir.file("site.vantage");
  auto add = [&](int i) {
    ScanStore store(path, {.create_if_missing = true});
    ScanMetadata meta;
    meta.T_world_scan = truth[i] * err[i];
    store.add_scan(meta, scan_at(truth[i], 400 + i));
  };
  add(0);
  add(1);
  auto r = vantage::test::run_vantage("register '" + path + "' --incremental --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["mode"], "incremental");
  EXPECT_EQ(j["registered"], 2);
  EXPECT_EQ(j["already"], 0);
  {
    ScanStore store(path, {.read_only = true});
    const auto infos = store.scans();
    ASSERT_TRUE(infos[1].T_world_scan_registered.has_value());
    EXPECT_LT(translation_error(*infos[1].T_world_scan_registered, truth[1]), 0.02);
    EXPECT_LT(rotation_error_deg(*infos[1].T_world_scan_registered, truth[1]), 0.1);
  }
  add(2);  // across the site: too little overlap with the model
  r = vantage::test::run_vantage("register '" + path + "' --incremental --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["already"], 2);
  ASSERT_EQ(j["scans"].size(), 1u);
  EXPECT_EQ(j["scans"][0]["status"], "failed");
  EXPECT_NE(r.err.find("could not be registered"), std::string::npos);
  ScanStore store(path, {.read_only = true});
  const auto info = store.scan(3);
  EXPECT_EQ(info.registration.status, RegistrationStatus::failed);
  EXPECT_FALSE(info.T_world_scan_registered.has_value());
}

}  // namespace
}  // namespace vantage::registration
