// Pose fusion in the simulator, events: a GPS multipath jump is rejected, not followed;
// a simulated registration result (the seed's precise localization, section 4.2.4) pulls
// the estimate and shrinks its covariance, a wrong one is gated out; heading wraps at
// +-pi without a jump; runs are deterministic; checkpoints resume exactly.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "pose_filter_tour.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::localization::test {
namespace {

TEST(PoseFusionEvents, GpsMultipathJumpIsRejectedNotFollowed) {
  TourSpec spec;
  spec.seed = 2;
  spec.faults = hw::parse_faults("gps-off=60:100;200:260");
  const TourRun clean = drive_tour(spec);
  int tampered = 0;
  spec.tamper = [&](double t, GpsMeasurement& m) {
    if (t >= 150 && t < 153) m.x += 20, ++tampered;  // 20 m for three fixes
    if (t >= 320 && t < 321) m.y -= 2, ++tampered;   // 2 m once
  };
  const TourRun jumped = drive_tour(spec);
  ASSERT_GE(tampered, 3);  // fixes that existed at those epochs (the canyons drop some)
  ASSERT_EQ(clean.samples.size(), jumped.samples.size());
  EXPECT_EQ(jumped.final.gps_rejected, clean.final.gps_rejected + tampered);
  EXPECT_EQ(jumped.final.gps_updates, clean.final.gps_updates - tampered);
  EXPECT_EQ(jumped.final.gps_reacquired, 0);
  double max_shift = 0, max_error = 0;
  for (std::size_t k = 0; k < clean.samples.size(); ++k) {
    max_shift = std::max(max_shift, position_error(jumped.samples[k].fused.pose(), clean.samples[k].fused.pose()));
    max_error = std::max(max_error, position_error(jumped.samples[k].fused.pose(), jumped.samples[k].truth));
  }
  std::printf("with %d multipath fixes rejected: largest change of the estimate %.3f m, largest error %.3f m\n",
              tampered, max_shift, max_error);
  EXPECT_LT(max_shift, 0.1);  // three fixes fewer, not 20 m followed
  EXPECT_LT(max_error, 0.5);
}

// A registration result: the true scanner pose disturbed by noise drawn from C.
Pose disturbed(const Pose& truth, const PoseCovariance& C, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  Eigen::Matrix<double, 6, 1> z;
  for (int i = 0; i < 6; ++i) z(i) = n(rng);
  const Eigen::Matrix<double, 6, 1> e = Eigen::LLT<PoseCovariance>(C).matrixL() * z;
  Pose out = truth;
  out.translation() += e.head<3>();
  const Eigen::Vector3d r = e.tail<3>();
  out.linear() = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix() * truth.linear();
  return out;
}

TEST(PoseFusionEvents, RegistrationResultPullsTheEstimateAndShrinksTheCovariance) {
  PoseCovariance C = PoseCovariance::Zero();
  C.diagonal() << 0.03 * 0.03, 0.03 * 0.03, 0.05 * 0.05, 0.002 * 0.002, 0.002 * 0.002, 0.003 * 0.003;
  std::mt19937_64 rng(42);
  PoseEstimate before, after, rejected;
  PlanarPose truth_at;
  bool done = false, wrong_accepted = true;
  TourSpec spec;
  spec.seed = 4;
  spec.faults = hw::parse_faults("gps-off=5:1000");  // odometry and compass only after the start
  spec.at_epoch = [&](hw::Simulator& sim, PoseFilter& filter) {
    if (done || sim.time() < 150) return;
    done = true;
    before = filter.estimate();
    truth_at = true_planar(sim);
    // A registration that converged 15 m off (7 sigma of the estimate here) with a
    // confident covariance is gated out.
    Pose wrong = sim.true_scanner_pose();
    wrong.translation().x() += 15;
    wrong_accepted = filter.update_pose(wrong, C, sim.scanner().mount_height(), sim.time()).accepted;
    rejected = filter.estimate();
    const auto r = filter.update_pose(disturbed(sim.true_scanner_pose(), C, rng), C, sim.scanner().mount_height(),
                                      sim.time());
    EXPECT_TRUE(r.accepted) << r.mahalanobis2;
    after = filter.estimate();
  };
  const TourRun run = drive_tour(spec);
  ASSERT_TRUE(done);
  auto sxy = [](const PoseEstimate& e) { return std::sqrt(e.covariance.topLeftCorner<2, 2>().trace()); };
  const double e0 = position_error(before.pose(), truth_at), e1 = position_error(after.pose(), truth_at);
  std::printf("registration at t = 150 s without GPS: error %.3f -> %.3f m, sigma %.3f -> %.3f m, heading sigma "
              "%.4f -> %.4f rad\n", e0, e1, sxy(before), sxy(after), std::sqrt(before.covariance(2, 2)),
              std::sqrt(after.covariance(2, 2)));
  EXPECT_FALSE(wrong_accepted);
  EXPECT_EQ(rejected.pose_rejected, 1);
  EXPECT_EQ(rejected.x, before.x);
  EXPECT_GT(e0, 0.3);
  EXPECT_LT(e1, 0.1);
  EXPECT_LT(sxy(after), sxy(before) / 4);
  EXPECT_LT(sxy(after), 0.05);
  EXPECT_LT(after.covariance(2, 2), before.covariance(2, 2));
  EXPECT_LE(nees(after, truth_at), chi_square_quantile(3, 0.99));
  EXPECT_EQ(run.final.pose_updates, 1);
  EXPECT_EQ(run.final.gps_updates, 4);
}

TEST(PoseFusionEvents, HeadingWrapsAtPlusMinusPiWithoutAJump) {
  // Driving west (heading pi) the compass readings and the estimate straddle the seam.
  for (const char* faults : {"", "gps-off=5:1000"}) {
    TourSpec spec;
    spec.seed = 6;
    spec.faults = hw::parse_faults(faults);
    spec.start = {146, 149};
    spec.start_heading = M_PI;
    spec.path = {{54, 149}};
    const TourRun run = drive_tour(spec);
    int positive = 0, negative = 0;
    double max_heading = 0, max_position = 0;
    for (const TourSample& s : run.samples) {
      (s.fused.heading > 0 ? positive : negative) += 1;
      max_heading = std::max(max_heading, std::abs(wrap_angle(s.fused.heading - s.truth.heading)));
      max_position = std::max(max_position, position_error(s.fused.pose(), s.truth));
    }
    std::printf("west with '%s': estimate heading > 0 at %d, < 0 at %d epochs; max heading error %.4f rad, "
                "position %.3f m\n", faults, positive, negative, max_heading, max_position);
    EXPECT_GT(positive, 5) << faults;
    EXPECT_GT(negative, 5) << faults;
    EXPECT_LT(max_heading, 0.05) << faults;
    EXPECT_LT(max_position, *faults ? 1.0 : 0.2) << faults;
    EXPECT_EQ(run.final.compass_rejected, 0) << faults;
  }
}

TEST(PoseFusionEvents, DeterministicForASeed) {
  TourSpec spec;
  spec.seed = 9;
  spec.faults = hw::parse_faults("gps-off=60:100");
  const TourRun a = drive_tour(spec), b = drive_tour(spec);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    EXPECT_EQ(a.samples[k].fused.x, b.samples[k].fused.x);
    EXPECT_EQ(a.samples[k].fused.heading, b.samples[k].fused.heading);
    EXPECT_EQ(a.samples[k].fused.covariance, b.samples[k].fused.covariance);
  }
  spec.seed = 10;
  const TourRun c = drive_tour(spec);
  EXPECT_NE(a.final.x, c.final.x);
}

TEST(PoseFusionEvents, SnapshotRestoresExactlyAndRejectsBadLists) {
  PoseFilter a({}, {1, 2, 3}, Eigen::Vector3d(0.01, 0.01, 0.001).asDiagonal(), 0);
  auto step = [](PoseFilter& f, int i) {
    f.add_odometry({0.1 * i, 0.01 * i, 0.002 * i, 0.1 * i});
    if (i % 10 == 0) f.update_gps({1 + 0.1 * i * std::cos(3.0), 2 + 0.1 * i * std::sin(3.0), 0.05, 0.1 * i});
    if (i % 10 == 5) f.update_compass({3.0 + 0.001 * i, 0.02, 0.1 * i});
  };
  for (int i = 0; i < 50; ++i) step(a, i);
  const std::vector<double> numbers = snapshot_to_numbers(a.snapshot());
  ASSERT_EQ(numbers.size(), 61u);
  PoseFilter b({}, {0, 0, 0}, Eigen::Matrix3d::Identity(), 0);
  b.restore(snapshot_from_numbers(numbers));
  for (int i = 50; i < 120; ++i) {
    step(a, i);
    step(b, i);
  }
  EXPECT_EQ(a.state(), b.state());
  EXPECT_EQ(a.covariance(), b.covariance());
  EXPECT_EQ(a.estimate().gps_updates, b.estimate().gps_updates);
  EXPECT_EQ(a.estimate().time, b.estimate().time);
  std::vector<double> shorter(numbers.begin(), numbers.end() - 1);
  EXPECT_THROW(snapshot_from_numbers(shorter), Error);
  std::vector<double> version = numbers;
  version[0] = 7;
  EXPECT_THROW(snapshot_from_numbers(version), Error);
  std::vector<double> nan = numbers;
  nan[3] = NAN;
  EXPECT_THROW(b.restore(snapshot_from_numbers(nan)), Error);
}

}  // namespace
}  // namespace vantage::localization::test
