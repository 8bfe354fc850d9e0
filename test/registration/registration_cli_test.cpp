// `vantage align` and `vantage register` end to end: JSON out, exit statuses, bad input.
#include <nlohmann/json.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "test_support.hpp"
#include "vantage/storage/point_io.hpp"
#include "vantage/storage/pose.hpp"

namespace vantage {
namespace {

using test::run_vantage;
using test::TempDir;

std::string q(const std::string& s) { return "'" + s + "'"; }

// bun.conf's ground truth of bun045 in bun000's frame (README of shared/data/registration):
// p_world = R(q)^T p + t.
Pose bun045_truth() {
  const Eigen::Quaterniond qt(0.955586, 0.00548449, -0.294635, -0.0038555);
  Pose T = Pose::Identity();
  T.linear() = qt.normalized().toRotationMatrix().transpose();
  T.translation() = Eigen::Vector3d(-0.0520211, -0.000383981, -0.0109223);
  return T;
}

// The truth moved by 3 degrees and a few millimetres: a turntable's or a hand's guess.
Pose bun045_guess() {
  Pose T = bun045_truth();
  T.linear() = Eigen::AngleAxisd(3 * M_PI / 180, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix() * T.linear();
  T.translation() += Eigen::Vector3d(0.003, -0.002, 0.002);
  return T;
}

std::string pose_flag(const Pose& T) {
  const Eigen::Quaterniond r(T.rotation());
  char s[256];
  std::snprintf(s, sizeof s, "--pose=%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g", T.translation().x(), T.translation().y(),
                T.translation().z(), r.x(), r.y(), r.z(), r.w());
  return s;
}

double angle_deg(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd(a.rotation().transpose() * b.rotation()).angle() * 180 / M_PI;
}

TEST(AlignCli, PrintsTheTransformAndStatisticsAsJson) {
  std::string src, tgt;
  VANTAGE_REQUIRE_SHARED(src, "registration/bunny/bun045.ply");
  VANTAGE_REQUIRE_SHARED(tgt, "registration/bunny/bun000.ply");
  const auto r = run_vantage("align " + q(src) + " " + q(tgt) + " --max-distance 0.003 --voxel 0.001 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["T"].size(), 16u);
  std::array<double, 16> m{};
  for (std::size_t i = 0; i < 16; ++i) m[i] = j["T"][i];
  const Pose T = pose_from_row_major(m);
  // bun.conf ground truth of bun045 (README of shared/data/registration).
  const Eigen::Quaterniond qt(0.955586, 0.00548449, -0.294635, -0.0038555);
  EXPECT_LT((T.translation() - Eigen::Vector3d(-0.0520211, -0.000383981, -0.0109223)).norm(), 1e-3);
  EXPECT_LT(Eigen::AngleAxisd(T.rotation() * qt.normalized().toRotationMatrix()).angle() * 180 / M_PI, 0.5);
  EXPECT_EQ(j["converged"], true);
  EXPECT_GT(j["iterations"].get<int>(), 0);
  EXPECT_LT(j["rmse"].get<double>(), 1e-3);
  EXPECT_GT(j["inlier_fraction"].get<double>(), 0.5);
  EXPECT_GE(j["time_s"].get<double>(), 0.0);
}

// The outdoor schedule (a 0.08 m finest voxel) leaves a 0.15 m bunny a few dozen points;
// with no --max-distance the schedule is scaled to the clouds (registration/data_scale.hpp).
TEST(AlignCli, WithoutMaxDistanceTheScheduleIsScaledToSmallClouds) {
  std::string src, tgt;
  VANTAGE_REQUIRE_SHARED(src, "registration/bunny/bun045.ply");
  VANTAGE_REQUIRE_SHARED(tgt, "registration/bunny/bun000.ply");
  const auto r = run_vantage("align " + q(src) + " " + q(tgt) + " --json " + pose_flag(bun045_guess()).replace(0, 6, "--init"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["converged"], true) << j["message"];
  EXPECT_LT(j["scale"]["factor"].get<double>(), 0.05);
  EXPECT_NEAR(j["scale"]["extent"].get<double>(), 0.25, 0.05);
  EXPECT_GT(j["scale"]["spacing"].get<double>(), 1e-4);
  EXPECT_LT(j["scale"]["spacing"].get<double>(), 2e-3);
  EXPECT_NE(r.err.find("scaled by"), std::string::npos) << r.err;
  std::array<double, 16> m{};
  for (std::size_t i = 0; i < 16; ++i) m[i] = j["T"][i];
  const Pose T = pose_from_row_major(m);
  EXPECT_LT((T.translation() - bun045_truth().translation()).norm(), 1e-3);
  EXPECT_LT(angle_deg(T, bun045_truth()), 0.5);
}

TEST(RegisterCli, BunnyScansRegisterAtTheirOwnScale) {
  std::string b0, b45;
  VANTAGE_REQUIRE_SHARED(b0, "registration/bunny/bun000.ply");
  VANTAGE_REQUIRE_SHARED(b45, "registration/bunny/bun045.ply");
  TempDir dir;
  const auto store = dir.file("bunny.vantage");
  ASSERT_EQ(run_vantage("store import " + q(store) + " " + q(b0)).exit_code, 0);
  auto r = run_vantage("store import " + q(store) + " " + q(b45) + " " + pose_flag(bun045_guess()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_vantage("register " + q(store) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["registered"], 2) << r.out;
  EXPECT_LT(j["scale"]["factor"].get<double>(), 0.05);
  ASSERT_EQ(j["pairs"].size(), 1u);
  EXPECT_EQ(j["pairs"][0]["status"], "converged") << j["pairs"][0]["message"];
  EXPECT_LT(j["pairs"][0]["rmse"].get<double>(), 1e-3);
  // Scan 1 is the store's first: the world frame; scan 2 lands on bun.conf's pose.
  std::array<double, 16> m{};
  for (std::size_t i = 0; i < 16; ++i) m[i] = j["scans"][1]["T_world_scan"][i];
  const Pose T = pose_from_row_major(m);
  for (std::size_t i = 0; i < 16; ++i) m[i] = j["scans"][0]["T_world_scan"][i];
  const Pose T_rel = pose_from_row_major(m).inverse() * T;
  EXPECT_LT((T_rel.translation() - bun045_truth().translation()).norm(), 1e-3);
  EXPECT_LT(angle_deg(T_rel, bun045_truth()), 0.5);
}

// A pair that fails says why, in the JSON and in the listing (rmse 0 and inlier fraction 1
// with no reason was all a user saw).
TEST(RegisterCli, AFailedPairSaysWhy) {
  std::string b0;
  VANTAGE_REQUIRE_SHARED(b0, "registration/bunny/bun000.ply");
  TempDir dir;
  const auto store = dir.file("far.vantage");
  ASSERT_EQ(run_vantage("store import " + q(store) + " " + q(b0)).exit_code, 0);
  // The same scan again, its guess 0.1 m off: beyond the scaled correspondence distances.
  ASSERT_EQ(run_vantage("store import " + q(store) + " " + q(b0) + " --pose=0.1,0,0,0,0,0,1").exit_code, 0);
  auto r = run_vantage("register " + q(store) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["pairs"].size(), 1u);
  EXPECT_NE(j["pairs"][0]["status"], "converged");
  EXPECT_FALSE(j["pairs"][0]["message"].get<std::string>().empty());
  r = run_vantage("register " + q(store));
  EXPECT_NE(r.out.find("pair 1-2: "), std::string::npos) << r.out;
}

TEST(AlignCli, InitialGuessIsUsedAndNoOverlapIsReported) {
  std::string src;
  VANTAGE_REQUIRE_SHARED(src, "registration/pcl/bun0.pcd");
  TempDir dir;
  // The target is bun0 moved 0.5 m along x: far beyond --max-distance from the identity,
  // reached from an --init near it.
  PointCloud moved = read_points(src).cloud;
  for (auto& x : moved.x) x += 0.5f;
  const auto tgt = dir.file("moved.ply");
  write_points(tgt, moved);
  const std::string common = " --max-distance 0.01 --levels 1 --voxel 0 --kernel none --json";
  auto r = run_vantage("align " + q(src) + " " + q(tgt) + common + " --init 0.49,0.005,0,0,0,0,1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["converged"], true);
  EXPECT_NEAR(j["T"][3].get<double>(), 0.5, 1e-4);
  EXPECT_NEAR(j["T"][7].get<double>(), 0.0, 1e-4);
  r = run_vantage("align " + q(src) + " " + q(tgt) + common);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["converged"], false);
  EXPECT_EQ(j["status"], "too little overlap");
  EXPECT_NE(r.err.find("too little overlap"), std::string::npos) << r.err;
}

TEST(AlignCli, MissingOrBadFileExitsTwoNamingIt) {
  std::string src;
  VANTAGE_REQUIRE_SHARED(src, "registration/pcl/bun0.pcd");
  TempDir dir;
  auto r = run_vantage("align " + q(src) + " " + q(dir.file("nope.ply")) + " --json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nope.ply"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  const auto bad = dir.file("broken.ply");
  test::write_text(bad, "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                        "property float z\nend_header\n1 2 3\n4 five 6\n");
  r = run_vantage("align " + q(bad) + " " + q(src));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("broken.ply"), std::string::npos) << r.err;
  r = run_vantage("align " + q(src) + " " + q(src) + " --init 1,2,3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--init"), std::string::npos) << r.err;
  r = run_vantage("align " + q(src) + " " + q(src) + " --kernel tukey");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("tukey"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace vantage
