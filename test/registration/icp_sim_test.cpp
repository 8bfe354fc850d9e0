// Point-to-plane ICP on simulated street scans of examples/quad with exact ground truth:
// the robot's pose error (0.5 m, 3 deg) is removed to within 2 cm and 0.1 deg; a pair
// that does not overlap is reported as such; the result does not depend on the threads.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <Eigen/Eigenvalues>

#include "sim_fixture.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/registration/icp.hpp"

namespace vantage::registration {
namespace {

using namespace test;

struct PairSpec {
  double x0, y0, h0, x1, y1, h1;
  Eigen::Vector3d dir, axis;
};

TEST(IcpSim, InjectedErrorsOfHalfAMetreAndThreeDegreesAreRemoved) {
  const PairSpec specs[] = {
      {54, 53, 0.3, 78, 53, 1.2, {0.3, -0.4, 0.0}, {0.3, 0.2, 0.93}},    // along a street, 24 m
      {54, 77, -0.5, 66, 101, 2.0, {-1, 0.5, 0.6}, {0, 0, 1}},           // round a corner, 27 m
      {102, 53, 0.0, 102, 77, 0.8, {0.2, 1, -0.3}, {1, -0.4, 0.2}},     // another street, 24 m
  };
  std::uint64_t seed = 10;
  for (const auto& s : specs) {
    const Pose A = scan_pose(s.x0, s.y0, s.h0), B = scan_pose(s.x1, s.y1, s.h1);
    const PointCloud a = scan_at(A, seed++), b = scan_at(B, seed++);
    const Pose truth = A.inverse() * B;
    const Pose init = truth * perturbation(0.5, s.dir, 3.0, s.axis);
    ASSERT_NEAR(translation_error(init, truth), 0.5, 0.3);  // the error as seen in the target frame
    const IcpResult r = align(a, b, init);
    ASSERT_TRUE(r.converged) << r.message << " pair at " << s.x0 << ", " << s.y0 << ": " << translation_error(r.T_target_source, truth);
    EXPECT_LT(translation_error(r.T_target_source, truth), 0.02) << "pair at (" << s.x0 << ", " << s.y0 << ")";
    EXPECT_LT(rotation_error_deg(r.T_target_source, truth), 0.1) << "pair at (" << s.x0 << ", " << s.y0 << ")";
    EXPECT_GT(r.inlier_fraction, 0.05);
    EXPECT_LT(r.rmse, 0.02);
    // The information matrix is symmetric positive semi-definite: the street's facades,
    // ground and trees constrain at least five directions; one below the degeneracy
    // ratio (along the street) carries none (icp.hpp, degeneracy_ratio).
    EXPECT_TRUE(r.information.isApprox(r.information.transpose()));
    const auto eig = Eigen::SelfAdjointEigenSolver<Matrix6d>(r.information).eigenvalues();
    EXPECT_GT(eig.minCoeff(), -1e-9 * eig.maxCoeff());
    EXPECT_GE((eig.array() > 1e-6 * eig.maxCoeff()).count(), 5);
  }
}

TEST(IcpSim, TooLittleOverlapIsReportedAndThePoseIsNotUsed) {
  const Pose A = scan_pose(54, 53, 0), B = scan_pose(198, 149, 0);  // opposite corners of the quad
  const PointCloud a = scan_at(A, 1), b = scan_at(B, 2);
  const IcpResult r = align(a, b, A.inverse() * B);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.status, IcpStatus::too_little_overlap) << r.message;
  EXPECT_NE(r.message.find("too little overlap"), std::string::npos) << r.message;
  EXPECT_LT(r.inlier_fraction, 0.05);
  EXPECT_TRUE(r.information.isZero());
}

TEST(IcpSim, IdenticalResultAtOneAndTwoThreads) {
  const Pose A = scan_pose(54, 53, 0.3), B = scan_pose(78, 53, 1.2);
  const PointCloud a = scan_at(A, 3), b = scan_at(B, 4);
  const Pose init = A.inverse() * B * perturbation(0.4, {1, 1, 0}, 2.0, {0, 0, 1});
  IcpResult r[2];
  for (int t = 0; t < 2; ++t) {
    tbb::task_arena arena(t + 1);
    arena.execute([&] { r[t] = align(a, b, init); });
  }
  EXPECT_EQ(r[0].T_target_source.matrix(), r[1].T_target_source.matrix());
  EXPECT_EQ(r[0].iterations, r[1].iterations);
  EXPECT_EQ(r[0].inliers, r[1].inliers);
  EXPECT_EQ(r[0].rmse, r[1].rmse);
  EXPECT_EQ(r[0].information, r[1].information);
}

TEST(IcpSim, PreparedTargetServesManySources) {
  const Pose A = scan_pose(54, 53, 0.3);
  const PointCloud a = scan_at(A, 5);
  const IcpConfig config;
  // The target in the world frame (as an incremental model is), prepared once.
  const PreparedCloud target(a, config, A);
  EXPECT_EQ(target.levels(), config.levels.size());
  EXPECT_TRUE(target.is_target());
  const Pose poses[] = {scan_pose(78, 53, 1.2), scan_pose(54, 77, -0.5)};
  std::uint64_t seed = 6;
  for (const Pose& B : poses) {
    const PreparedCloud source(scan_at(B, seed++), config, Pose::Identity(), false);
    EXPECT_FALSE(source.is_target());
    const IcpResult r = align(target, source, B * perturbation(0.3, {1, 0, 0.2}, 2.0, {0.1, 0, 1}), config);
    ASSERT_TRUE(r.converged) << r.message;
    EXPECT_LT(translation_error(r.T_target_source, B), 0.02);
    EXPECT_LT(rotation_error_deg(r.T_target_source, B), 0.1);
  }
}

TEST(IcpConfigTest, ValidateNamesTheBadField) {
  IcpConfig c;
  c.levels[1].max_distance = 0;
  try {
    c.validate();
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("levels[1].max_distance"), std::string::npos) << e.what();
  }
  c = IcpConfig{};
  c.min_inlier_fraction = 1.5;
  EXPECT_THROW(c.validate(), Error);
  c = IcpConfig{};
  c.levels.clear();
  EXPECT_THROW(c.validate(), Error);
  // A cloud prepared for other levels is refused.
  const PointCloud a = scan_at(scan_pose(54, 53, 0), 1);
  const PreparedCloud t(a, IcpConfig{});
  EXPECT_THROW(align(t, t, Pose::Identity(), IcpConfig::pyramid(0.1, 2)), Error);
  EXPECT_THROW(PreparedCloud(PointCloud{}, IcpConfig{}), Error);
}

}  // namespace
}  // namespace vantage::registration
