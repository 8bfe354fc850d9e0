// `vantage align` and `vantage register` end to end: JSON out, exit statuses, bad input.
#include <nlohmann/json.hpp>

#include <Eigen/Geometry>
#include <cmath>

#include "test_support.hpp"
#include "vantage/storage/point_io.hpp"
#include "vantage/storage/pose.hpp"

namespace vantage {
namespace {

using test::run_vantage;
using test::TempDir;

std::string q(const std::string& s) { return "'" + s + "'"; }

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
