// Pose fusion: the predict / update equations against hand computations, the process
// model's Jacobian against finite differences, chi-square against closed forms, and the
// planar <-> 6-DoF conversions (pose_types.hpp, pose_filter.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include "vantage/engine/error.hpp"
#include "vantage/localization/pose_filter.hpp"

namespace vantage::localization {
namespace {

// A filter that is the plain 3-state EKF: no nuisance states, no slips, no walks.
PoseFilterConfig plain_config() {
  PoseFilterConfig c;
  c.odometry = {.distance_noise = 0.1, .lateral_noise = 0.02, .heading_noise = 0.01, .turn_noise = 0.05,
                .slip_rate = 0, .slip_max = 0, .scale_sigma = 0, .drift_sigma = 0, .scale_walk = 0,
                .drift_walk = 0};
  c.compass_bias_sigma = 0;
  return c;
}

TEST(PoseMath, WrapAngleLandsInMinusPiToPi) {
  EXPECT_NEAR(wrap_angle(1.5 * M_PI), -0.5 * M_PI, 1e-15);
  EXPECT_NEAR(wrap_angle(-1.5 * M_PI), 0.5 * M_PI, 1e-15);
  EXPECT_DOUBLE_EQ(wrap_angle(M_PI), -M_PI);
  EXPECT_DOUBLE_EQ(wrap_angle(-M_PI), -M_PI);
  EXPECT_NEAR(wrap_angle(7.0), 7.0 - 2 * M_PI, 1e-15);
  EXPECT_NEAR(wrap_angle(-20.0), -20.0 + 6 * M_PI, 1e-14);
  EXPECT_DOUBLE_EQ(wrap_angle(0.25), 0.25);
}

TEST(PoseMath, OdometryIncrementIsInTheRobotFrameAndWrapsTheTurn) {
  const auto a = odometry_increment({1, 2, M_PI / 2, 0}, {1, 5, M_PI / 2 + 0.1, 0.5});
  EXPECT_NEAR(a.dx, 3, 1e-12);
  EXPECT_NEAR(a.dy, 0, 1e-12);
  EXPECT_NEAR(a.dheading, 0.1, 1e-12);
  EXPECT_EQ(a.time, 0.5);
  // Across the +-pi seam the turn is the short way round.
  const auto b = odometry_increment({0, 0, 3.1, 0}, {-1, 0, -3.1, 0});
  EXPECT_NEAR(b.dheading, 2 * M_PI - 6.2, 1e-12);
  EXPECT_NEAR(b.dx, -std::cos(3.1), 1e-12);
  EXPECT_NEAR(b.dy, std::sin(3.1), 1e-12);
}

TEST(PoseMath, ChiSquareMatchesClosedForms) {
  for (double x : {0.01, 0.5, 1.0, 3.0, 7.5, 20.0, 60.0}) {
    EXPECT_NEAR(chi_square_cdf(x, 1), std::erf(std::sqrt(x / 2)), 1e-13) << x;
    EXPECT_NEAR(chi_square_cdf(x, 2), 1 - std::exp(-x / 2), 1e-13) << x;
    EXPECT_NEAR(chi_square_cdf(x, 3), std::erf(std::sqrt(x / 2)) - std::sqrt(2 * x / M_PI) * std::exp(-x / 2), 1e-13)
        << x;
  }
  // Even dof 2k: 1 - exp(-x/2) sum_{i<k} (x/2)^i / i!, here k = 50 near the median.
  for (double x : {80.0, 99.3, 120.0}) {
    double term = 1, sum = 0;
    for (int i = 0; i < 50; ++i) {
      sum += term;
      term *= (x / 2) / (i + 1);
    }
    EXPECT_NEAR(chi_square_cdf(x, 100), 1 - std::exp(-x / 2) * sum, 1e-11) << x;
  }
  EXPECT_NEAR(chi_square_quantile(2, 0.95), -2 * std::log(0.05), 1e-10);
  EXPECT_NEAR(chi_square_quantile(1, 0.95), 3.841458820694124, 1e-9);
  EXPECT_NEAR(chi_square_quantile(3, 0.025), 0.2157952826238981, 1e-9);
  EXPECT_NEAR(chi_square_quantile(3, 0.975), 9.348403604496146, 1e-9);
  EXPECT_NEAR(chi_square_quantile(30, 0.975), 46.97924224, 1e-6);
  EXPECT_THROW(chi_square_quantile(0, 0.5), Error);
  EXPECT_THROW(chi_square_quantile(3, 1.0), Error);
}

TEST(PoseMath, NeesIsTheMahalanobisDistanceWithWrappedHeading) {
  PoseEstimate e;
  e.x = 1;
  e.heading = M_PI - 0.05;
  e.covariance = Eigen::Vector3d(4, 1, 0.01).asDiagonal();
  // x error -1 (1/4), heading error 0.1 across the seam (0.01/0.01 = 1).
  EXPECT_NEAR(nees(e, {0, 0, -M_PI + 0.05}), 0.25 + 1.0, 1e-12);
  e.covariance.setZero();
  EXPECT_TRUE(std::isinf(nees(e, {0, 0, 0})));
}

TEST(PoseFilterMath, PredictStraightMatchesHandComputation) {
  const PoseFilterConfig c = plain_config();
  PoseFilter f(c, {0, 0, 0}, Eigen::Matrix3d::Zero());
  f.predict({2, 0, 0, 1.0});
  const auto e = f.estimate();
  EXPECT_NEAR(e.x, 2, 1e-15);
  EXPECT_NEAR(e.y, 0, 1e-15);
  EXPECT_EQ(e.time, 1.0);
  EXPECT_EQ(e.predictions, 1);
  EXPECT_NEAR(e.distance, 2, 1e-15);
  // along 0.1^2 * 2; lateral 0.02^2 * 2 + (d/2)^2 * 0.01^2 * 2; heading 0.01^2 * 2;
  // lateral-heading correlation (d/2) * 0.01^2 * 2.
  EXPECT_NEAR(e.covariance(0, 0), 0.02, 1e-15);
  EXPECT_NEAR(e.covariance(1, 1), 0.0008 + 0.0002, 1e-15);
  EXPECT_NEAR(e.covariance(2, 2), 0.0002, 1e-15);
  EXPECT_NEAR(e.covariance(1, 2), 0.0002, 1e-15);
  EXPECT_NEAR(e.covariance(0, 1), 0, 1e-15);
}

TEST(PoseFilterMath, PredictCarriesHeadingUncertaintyIntoPosition) {
  PoseFilterConfig c = plain_config();
  c.odometry.distance_noise = c.odometry.lateral_noise = c.odometry.heading_noise = c.odometry.turn_noise = 0;
  // Heading pi/2 with sigma 0.1: a 3 m drive north spreads x by 3 * 0.1 (x = -3 sin(h) dh).
  PoseFilter f(c, {1, 1, M_PI / 2}, Eigen::Vector3d(0, 0, 0.01).asDiagonal());
  f.predict({3, 0, 0.2, 0});
  const auto e = f.estimate();
  EXPECT_NEAR(e.x, 1, 1e-12);
  EXPECT_NEAR(e.y, 4, 1e-12);
  EXPECT_NEAR(e.heading, M_PI / 2 + 0.2, 1e-12);
  EXPECT_NEAR(e.covariance(0, 0), 9 * 0.01, 1e-12);
  EXPECT_NEAR(e.covariance(1, 1), 0, 1e-12);
  EXPECT_NEAR(e.covariance(0, 2), -3 * 0.01, 1e-12);
  EXPECT_NEAR(e.covariance(2, 2), 0.01, 1e-12);
}

TEST(PoseFilterMath, PropagateJacobianMatchesFiniteDifferences) {
  PoseFilter::State x;
  x << 3, -2, 2.5, 0.03, 0.002, 0.04;
  const OdometryIncrement inc{1.3, 0.07, 0.15, 0};
  PoseFilter::Covariance F;
  const PoseFilter::State y = PoseFilter::propagate(x, inc, 20, &F);
  for (int j = 0; j < PoseFilter::kStates; ++j) {
    const double eps = 1e-6;
    PoseFilter::State xp = x, xm = x;
    xp(j) += eps;
    xm(j) -= eps;
    PoseFilter::State diff = (PoseFilter::propagate(xp, inc, 20) - PoseFilter::propagate(xm, inc, 20)) / (2 * eps);
    for (int i = 0; i < PoseFilter::kStates; ++i) EXPECT_NEAR(F(i, j), diff(i), 1e-7) << i << "," << j;
  }
  // A positive scale error shortens the motion; a positive drift turns it back.
  EXPECT_LT(std::hypot(y(0) - x(0), y(1) - x(1)), std::hypot(inc.dx, inc.dy));
  EXPECT_NEAR(y(2), wrap_angle(2.5 + 0.15 - 0.002 * std::hypot(1.3, 0.07)), 1e-12);
  EXPECT_NEAR(y(5), 0.04 * std::exp(-std::hypot(1.3, 0.07) / 20), 1e-12);
}

TEST(PoseFilterMath, GpsUpdateMatchesHandComputation) {
  PoseFilter f(plain_config(), {10, 20, 0}, Eigen::Vector3d(1, 4, 0.5).asDiagonal());
  const auto r = f.update_gps({11, 21, 1.0, 3.0});
  ASSERT_TRUE(r.accepted);
  // S = diag(2, 5): d2 = 1/2 + 1/5; gains 1/2 and 4/5.
  EXPECT_NEAR(r.mahalanobis2, 0.7, 1e-12);
  EXPECT_NEAR(r.gate, chi_square_quantile(2, 0.999), 1e-12);
  const auto e = f.estimate();
  EXPECT_NEAR(e.x, 10.5, 1e-12);
  EXPECT_NEAR(e.y, 20.8, 1e-12);
  EXPECT_NEAR(e.covariance(0, 0), 0.5, 1e-12);
  EXPECT_NEAR(e.covariance(1, 1), 0.8, 1e-12);
  EXPECT_NEAR(e.covariance(2, 2), 0.5, 1e-12);
  EXPECT_EQ(e.gps_updates, 1);
  EXPECT_EQ(e.time, 3.0);
}

TEST(PoseFilterMath, GpsUpdateMovesHeadingThroughCorrelation) {
  Eigen::Matrix3d P;
  P << 1, 0, 0, 0, 1, 0.5, 0, 0.5, 1;
  PoseFilter f(plain_config(), {0, 0, 0}, P);
  ASSERT_TRUE(f.update_gps({0, 1, 1.0, 0}).accepted);
  // K = P H^T S^-1 with S = diag(2, 2): heading gain 0.25 on the y innovation of 1.
  EXPECT_NEAR(f.estimate().y, 0.5, 1e-12);
  EXPECT_NEAR(f.estimate().heading, 0.25, 1e-12);
  EXPECT_NEAR(f.estimate().covariance(2, 2), 1 - 0.5 * 0.5 / 2, 1e-12);
}

TEST(PoseFilterMath, CompassUpdateWithBiasStateAndWrap) {
  PoseFilterConfig c = plain_config();
  c.compass_bias_sigma = 0.1;
  PoseFilter f(c, {0, 0, M_PI - 0.1}, Eigen::Vector3d(0, 0, 0.03).asDiagonal());
  // The reading is across the seam: innovation +0.2, not -2 pi + 0.2.
  const auto r = f.update_compass({-M_PI + 0.1, 0.1, 0});
  ASSERT_TRUE(r.accepted);
  const double S = 0.03 + 0.01 + 0.01;
  EXPECT_NEAR(r.mahalanobis2, 0.04 / S, 1e-12);
  const auto e = f.estimate();
  EXPECT_NEAR(wrap_angle(e.heading - (M_PI - 0.1)), 0.2 * 0.03 / S, 1e-12);
  EXPECT_NEAR(e.covariance(2, 2), 0.03 - 0.03 * 0.03 / S, 1e-12);
  // The bias took its share, and is now anti-correlated with the heading.
  EXPECT_NEAR(f.calibration().compass_bias, 0.2 * 0.01 / S, 1e-12);
  EXPECT_NEAR(f.covariance()(2, 5), -0.03 * 0.01 / S, 1e-12);
  EXPECT_EQ(e.compass_updates, 1);
}

TEST(PoseFilterMath, GateRejectsAGpsJumpAndLeavesTheStateAlone) {
  PoseFilter f(plain_config(), {0, 0, 0}, Eigen::Vector3d(0.01, 0.01, 0.01).asDiagonal());
  const auto before = f.estimate();
  const auto r = f.update_gps({20, 0, 0.1, 1});
  EXPECT_FALSE(r.accepted);
  EXPECT_NEAR(r.mahalanobis2, 400 / 0.02, 1e-9);
  const auto e = f.estimate();
  EXPECT_EQ(e.x, before.x);
  EXPECT_EQ(e.covariance, before.covariance);
  EXPECT_EQ(e.gps_rejected, 1);
  EXPECT_EQ(e.gps_updates, 0);
  EXPECT_TRUE(f.update_gps({0.05, 0, 0.1, 2}).accepted);
  EXPECT_EQ(f.estimate().gps_rejected, 1);
}

TEST(PoseFilterMath, ConsistentlyRejectedFixesAreReacquired) {
  PoseFilterConfig c = plain_config();
  c.gps_reacquire_after = 4;
  PoseFilter f(c, {0, 0, 0}, Eigen::Vector3d(0.01, 0.01, 0.01).asDiagonal());
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(f.update_gps({10, 0.01 * i, 0.1, 1.0 + i}).accepted) << i;
  const auto r = f.update_gps({10, 0, 0.1, 5});
  EXPECT_TRUE(r.accepted);
  EXPECT_TRUE(r.reacquired);
  EXPECT_NEAR(f.estimate().x, 10, 0.05);
  EXPECT_EQ(f.estimate().gps_reacquired, 1);
  EXPECT_EQ(f.estimate().gps_rejected, 4);
  // Fixes that disagree with one another are never reacquired.
  PoseFilter g(c, {0, 0, 0}, Eigen::Vector3d(0.01, 0.01, 0.01).asDiagonal());
  for (int i = 0; i < 12; ++i) EXPECT_FALSE(g.update_gps({i % 2 ? 10.0 : -10.0, 0, 0.1, 1.0 + i}).accepted);
  EXPECT_EQ(g.estimate().gps_reacquired, 0);
}

TEST(PoseFilterMath, PoseUpdateOfEqualCovariancesAveragesAndHalves) {
  PoseFilter f(plain_config(), {0, 0, 3.0}, Eigen::Vector3d(0.04, 0.04, 0.01).asDiagonal());
  PlanarPoseMeasurement m;
  m.pose = {0.2, -0.2, -2.9};  // heading 2 pi - 5.9 = 0.383 away across the seam
  m.covariance = Eigen::Vector3d(0.04, 0.04, 0.01).asDiagonal();
  const auto r = f.update_pose(m);
  ASSERT_TRUE(r.accepted);
  const auto e = f.estimate();
  EXPECT_NEAR(e.x, 0.1, 1e-12);
  EXPECT_NEAR(e.y, -0.1, 1e-12);
  EXPECT_LT(e.heading, 0);  // wrapped past +pi
  EXPECT_NEAR(wrap_angle(e.heading - (3.0 + (2 * M_PI - 5.9) / 2)), 0, 1e-12);
  EXPECT_NEAR(e.covariance(0, 0), 0.02, 1e-12);
  EXPECT_NEAR(e.covariance(2, 2), 0.005, 1e-12);
  EXPECT_EQ(e.pose_updates, 1);
  m.covariance(0, 1) = 0.5;  // not positive definite
  m.covariance(1, 0) = 0.5;
  EXPECT_THROW(f.update_pose(m), Error);
}

TEST(PoseFilterMath, AddOdometryUsesTheFirstSampleAsReference) {
  PoseFilter f(plain_config(), {5, 5, 0}, Eigen::Matrix3d::Zero());
  f.add_odometry({100, 200, M_PI / 2, 1});  // odometry frame differs from the world
  EXPECT_EQ(f.estimate().predictions, 0);
  f.add_odometry({100, 201, M_PI / 2, 2});  // 1 m forward
  EXPECT_EQ(f.estimate().predictions, 1);
  EXPECT_NEAR(f.estimate().x, 6, 1e-12);
  EXPECT_NEAR(f.estimate().y, 5, 1e-12);
  f.restart_odometry();
  f.add_odometry({0, 0, 0, 3});
  EXPECT_NEAR(f.estimate().x, 6, 1e-12);
  EXPECT_EQ(f.estimate().time, 3);
}

TEST(PoseFilterMath, ConfigAndInputErrorsNameTheField) {
  auto message = [](auto&& fn) {
    try {
      fn();
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput);
      return std::string(e.what());
    }
    return std::string("no error");
  };
  PoseFilterConfig c;
  c.gate_probability = 1.5;
  EXPECT_NE(message([&] { c.validate(); }).find("gate_probability"), std::string::npos);
  c = {};
  c.odometry.distance_noise = -1;
  EXPECT_NE(message([&] { c.validate(); }).find("odometry.distance_noise"), std::string::npos);
  c = {};
  c.compass_bias_distance = 0;
  EXPECT_NE(message([&] { c.validate(); }).find("compass_bias_distance"), std::string::npos);
  Eigen::Matrix3d bad = Eigen::Matrix3d::Identity();
  bad(0, 0) = -1;
  EXPECT_NE(message([&] { PoseFilter({}, {0, 0, 0}, bad); }).find("initial covariance"), std::string::npos);
  PoseFilter f({}, {0, 0, 0}, Eigen::Matrix3d::Identity());
  EXPECT_NE(message([&] { f.update_gps({NAN, 0, 1, 0}); }).find("GPS"), std::string::npos);
  EXPECT_NE(message([&] { f.predict({0, INFINITY, 0, 0}); }).find("odometry"), std::string::npos);
  ScanPoseConfig s;
  s.z_sigma = -1;
  EXPECT_NE(message([&] { s.validate(); }).find("z_sigma"), std::string::npos);
}

TEST(ScanPose, CovarianceEntriesMatchHandComputation) {
  PoseEstimate e;
  e.x = 4;
  e.y = 5;
  e.heading = 0;
  e.covariance << 0.04, 0.01, 0.002, 0.01, 0.09, 0.003, 0.002, 0.003, 0.0004;
  const ScanPoseConfig cfg{.mount_height = 1.5, .ground_z = 0.3, .z_sigma = 0.1, .roll_sigma = 0.02,
                           .pitch_sigma = 0.03};
  const auto s = scan_pose(e, cfg);
  EXPECT_TRUE(s.T_world_scan.translation().isApprox(Eigen::Vector3d(4, 5, 1.8)));
  EXPECT_TRUE(s.T_world_scan.linear().isApprox(Eigen::Matrix3d::Identity()));
  const PoseCovariance& C = s.covariance;
  // x gains the pitch (about world y at heading 0) times the height; y the roll.
  EXPECT_NEAR(C(0, 0), 0.04 + 1.5 * 1.5 * 0.0009, 1e-15);
  EXPECT_NEAR(C(1, 1), 0.09 + 1.5 * 1.5 * 0.0004, 1e-15);
  EXPECT_NEAR(C(0, 4), 1.5 * 0.0009, 1e-15);
  EXPECT_NEAR(C(1, 3), -1.5 * 0.0004, 1e-15);
  EXPECT_NEAR(C(2, 2), 0.01, 1e-15);
  EXPECT_NEAR(C(5, 5), 0.0004, 1e-15);
  EXPECT_NEAR(C(0, 5), 0.002, 1e-15);
  EXPECT_NEAR(C(1, 5), 0.003, 1e-15);
  EXPECT_NEAR(C(0, 1), 0.01, 1e-15);
  EXPECT_TRUE(C.isApprox(C.transpose()));
  // At heading pi/2 the robot's roll axis is world y.
  e.heading = M_PI / 2;
  const auto t = scan_pose(e, cfg);
  EXPECT_NEAR(t.covariance(3, 3), 0.0009, 1e-15);
  EXPECT_NEAR(t.covariance(4, 4), 0.0004, 1e-15);
}

TEST(ScanPose, PlanarMeasurementInvertsScanPose) {
  PoseEstimate e;
  e.x = -3;
  e.y = 7;
  e.heading = 2.8;
  e.covariance << 0.04, 0.01, 0.002, 0.01, 0.09, 0.003, 0.002, 0.003, 0.0004;
  const ScanPoseConfig cfg{.mount_height = 1.2, .ground_z = 0, .z_sigma = 0.1, .roll_sigma = 0.05,
                           .pitch_sigma = 0.01};
  const auto s = scan_pose(e, cfg);
  const auto m = planar_measurement(s.T_world_scan, s.covariance, 1.2, 9);
  EXPECT_NEAR(m.pose.x, -3, 1e-12);
  EXPECT_NEAR(m.pose.y, 7, 1e-12);
  EXPECT_NEAR(m.pose.heading, 2.8, 1e-12);
  EXPECT_TRUE(m.covariance.isApprox(e.covariance, 1e-12));
  EXPECT_EQ(m.time, 9);
}

TEST(ScanPose, PlanarMeasurementOfATiltedScannerRemovesTheLeverArm) {
  // Rolled by 0.1 rad about world x: the scanner 1 m up sits 0.0998 m towards -y.
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(2, 3 - std::sin(0.1), std::cos(0.1));
  PoseCovariance C = PoseCovariance::Identity() * 1e-4;
  const auto m = planar_measurement(T, C, 1.0, 0);
  EXPECT_NEAR(m.pose.x, 2, 1e-12);
  EXPECT_NEAR(m.pose.y, 3, 1e-12);
  EXPECT_NEAR(m.pose.heading, 0, 1e-12);
  C(0, 0) = std::nan("");
  EXPECT_THROW(planar_measurement(T, C, 1.0, 0), Error);
}

}  // namespace
}  // namespace vantage::localization
