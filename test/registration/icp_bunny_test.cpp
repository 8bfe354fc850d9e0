// Point-to-plane ICP on real scans with published answers (shared/data/registration,
// README there): PCL's own bun0 -> bun4 test pair, PCL's shifted-bun0 test, and the
// Stanford bunny's bun045 -> bun000 against the ground truth of bun.conf.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "test_support.hpp"
#include "vantage/registration/icp.hpp"
#include "vantage/storage/point_io.hpp"

namespace vantage::registration {
namespace {

PointCloud load(const std::string& rel) {
  const auto path = test::shared_data(rel).string();
  return read_points(path, {.drop_invalid = true}).cloud;
}

double rotation_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180 / M_PI;
}

// PCL's test: point-to-plane ICP, normals of the target from its 10 nearest neighbours,
// every point matched (no distance limit), 50 iterations, transformation epsilon 1e-8.
IcpConfig pcl_like() {
  IcpConfig c;
  c.levels = {{0.0, 1.0, 50}};
  c.kernel = RobustKernel::none;
  c.normal_neighbors = 10;
  c.normal_min_spread = 0;  // PCL keeps every normal
  c.translation_epsilon = 1e-8;
  c.rotation_epsilon = 1e-8;
  c.error_epsilon = 0;
  return c;
}

// The point-to-plane matrix in shared/data/registration/README.md comes from an old PCL
// test that PCL itself has commented out ("different results on 32 vs 64-bit systems").
// PCL 1.13.0, installed here, run with the settings of that test
// (IterativeClosestPoint + TransformationEstimationPointToPlane, NormalEstimation k = 10 on
// the target, 50 iterations, transformation epsilon 1e-8; IterativeClosestPointWithNormals
// gives the same to 1e-4) returns the matrix below: that is the reference, to within PCL's
// tolerance of 1e-2 (we agree to about 1e-4, so 1e-3 is asserted).
TEST(IcpBunny, PclBun0ToBun4ReachesPclsPointToPlaneAnswer) {
  std::string p;
  VANTAGE_REQUIRE_SHARED(p, "registration/pcl/bun4.pcd");
  const PointCloud source = load("registration/pcl/bun0.pcd");
  const PointCloud target = load("registration/pcl/bun4.pcd");
  const IcpResult r = align(target, source, Pose::Identity(), pcl_like());
  ASSERT_TRUE(r.converged) << r.message;
  const Eigen::Matrix<double, 3, 4> pcl_1_13 =
      (Eigen::Matrix<double, 3, 4>() << 0.859225, 0.0217824, -0.511134, 0.0337674,  //
       -0.019428, 0.999762, 0.00994691, -0.000637821,                                //
       0.511229, 0.00138371, 0.859443, 0.0387303)
          .finished();
  const Eigen::Matrix4d T = r.T_target_source.matrix();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(T(i, j), pcl_1_13(i, j), 1e-3) << "entry (" << i << ", " << j << ")";
  EXPECT_GT(r.inlier_fraction, 0.99);
  EXPECT_LT(r.rmse, 0.005);
}

TEST(IcpBunny, Bun0ShiftedByTwentyCentimetresComesBack) {
  std::string p;
  VANTAGE_REQUIRE_SHARED(p, "registration/pcl/bun0.pcd");
  const PointCloud source = load("registration/pcl/bun0.pcd");
  PointCloud target = source;
  for (auto& z : target.z) z += 0.2f;
  const IcpResult r = align(target, source, Pose::Identity(), pcl_like());
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_NEAR((r.T_target_source.translation() - Eigen::Vector3d(0, 0, 0.2)).norm(), 0, 2e-3);
  EXPECT_LT(rotation_deg(r.T_target_source.rotation(), Eigen::Matrix3d::Identity()), 0.1);
  EXPECT_LT(r.rmse, 1e-4);
}

TEST(IcpBunny, StanfordBun045ToBun000FromIdentityMatchesGroundTruth) {
  std::string p;
  VANTAGE_REQUIRE_SHARED(p, "registration/bunny/bun045.ply");
  const PointCloud source = load("registration/bunny/bun045.ply");
  const PointCloud target = load("registration/bunny/bun000.ply");
  // bun.conf: p_world = R(q)^T p + t for bun045; bun000 is the world frame.
  const Eigen::Quaterniond q(0.955586, 0.00548449, -0.294635, -0.0038555);
  Pose truth = Pose::Identity();
  truth.linear() = q.normalized().toRotationMatrix().transpose();
  truth.translation() = Eigen::Vector3d(-0.0520211, -0.000383981, -0.0109223);
  IcpConfig c;
  c.levels = {{0.006, 0.06, 60}, {0.002, 0.01, 40}, {0.0, 0.003, 40}};
  const IcpResult r = align(target, source, Pose::Identity(), c);
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_LT((r.T_target_source.translation() - truth.translation()).norm(), 1e-3)
      << r.T_target_source.translation().transpose();
  EXPECT_LT(rotation_deg(r.T_target_source.rotation(), truth.rotation()), 0.5);
  EXPECT_GT(r.inlier_fraction, 0.5);
  EXPECT_LT(r.rmse, 1e-3);
}

}  // namespace
}  // namespace vantage::registration
