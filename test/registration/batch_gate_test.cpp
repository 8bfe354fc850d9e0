// The batch's prior gate (BatchConfig::prior_gate) on hand-made pair results: a pair
// whose converged ICP answer is far from both scans' initial poses adds no edge.
#include <gtest/gtest.h>

#include "vantage/engine/error.hpp"
#include "vantage/registration/batch.hpp"

namespace vantage::registration {
namespace {

Pose at(double x, double y, double yaw_deg = 0) {
  Pose T = Pose::Identity();
  T.translation() = Eigen::Vector3d(x, y, 1);
  T.linear() = Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

PairResult pair(std::size_t target, std::size_t source, const Pose& T_target_source) {
  PairResult p;
  p.target = target;
  p.source = source;
  p.icp.status = IcpStatus::converged;
  p.icp.converged = true;
  p.icp.T_target_source = T_target_source;
  p.icp.rmse = 0.005;
  p.icp.inlier_fraction = 0.5;
  p.icp.information = Matrix6d::Identity() * 1e6;
  return p;
}

std::vector<ScanInput> three_scans() {
  std::vector<ScanInput> scans(3);
  PoseCovariance c = PoseCovariance::Zero();
  c.diagonal() << 0.05 * 0.05, 0.05 * 0.05, 0.1 * 0.1, 1e-6, 1e-6, 0.01 * 0.01;  // GPS, compass, level
  for (int i = 0; i < 3; ++i) {
    scans[i].id = i + 1;
    scans[i].T_world_scan = at(10.0 * i, 0);
    scans[i].covariance = c;
  }
  return scans;
}

TEST(BatchGate, APairFarFromBothInitialPosesAddsNoEdge) {
  const auto scans = three_scans();
  // 0-1 agrees with the initial poses to 2 cm; 1-2 says the scans are 1.5 m and 8 deg
  // apart from where both estimates put them.
  Pose wrong = Pose::Identity();
  wrong.translation() = Eigen::Vector3d(11.5, 0, 0);
  wrong.linear() = Eigen::AngleAxisd(8 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Pose right = Pose::Identity();
  right.translation() = Eigen::Vector3d(10.02, 0, 0);
  std::vector<PairResult> pairs{pair(0, 1, right), pair(1, 2, wrong)};
  const BatchResult gated = solve_batch(scans, pairs, {});
  ASSERT_TRUE(gated.ok) << gated.message;
  EXPECT_EQ(gated.edges, 1u);
  EXPECT_EQ(gated.rejected_by_priors, 1u);
  EXPECT_EQ(gated.quality[2].status, RegistrationStatus::failed);
  EXPECT_NE(gated.quality[2].note.find("far from the initial poses"), std::string::npos) << gated.quality[2].note;
  EXPECT_NEAR(gated.T_world_scan[2].translation().x(), 20.0, 1e-9);  // kept its initial pose

  BatchConfig open;
  open.prior_gate = 0;  // off: the edge goes in (the robust loss then all but ignores it)
  const BatchResult ungated = solve_batch(scans, pairs, open);
  ASSERT_TRUE(ungated.ok);
  EXPECT_EQ(ungated.edges, 2u);
  EXPECT_EQ(ungated.rejected_by_priors, 0u);
  EXPECT_EQ(ungated.quality[2].status, RegistrationStatus::registered);
}

TEST(BatchGate, ANegativeGateIsBadInput) {
  BatchConfig c;
  c.prior_gate = -1;
  EXPECT_THROW(c.validate(), Error);
}

}  // namespace
}  // namespace vantage::registration
