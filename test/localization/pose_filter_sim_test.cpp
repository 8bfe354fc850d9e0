// Pose fusion in the simulator (issue 6, "Pose fusion"): driving a 376 m loop of the quad
// site with GPS dropouts (injected windows plus the urban canyons' own), the fused error
// stays far below the odometry's and below holding the last fix, the reported covariance
// is consistent with the true error (NEES within its chi-square bounds), it grows while
// GPS is out, and the scan pose handed to the store is covered by its 6x6 covariance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "pose_filter_tour.hpp"

namespace vantage::localization::test {
namespace {

constexpr const char* kDropouts = "gps-off=60:100;200:260";

TEST(PoseFusionTour, FusedErrorStaysBelowOdometryAndLastFixThroughDropouts) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    TourSpec spec;
    spec.seed = seed;
    spec.faults = hw::parse_faults(kDropouts);
    const TourRun run = drive_tour(spec);
    ASSERT_NEAR(run.distance, 376, 1.0);
    double se_fused = 0, se_odo = 0, max_fused = 0, max_out_fused = 0, max_out_hold = 0;
    int without_fix = 0;
    GpsMeasurement last{};
    for (const TourSample& s : run.samples) {
      const double ef = position_error(s.fused.pose(), s.truth), eo = position_error(s.odometry, s.truth);
      se_fused += ef * ef;
      se_odo += eo * eo;
      max_fused = std::max(max_fused, ef);
      if (s.gps) {
        last = s.fix;
        continue;
      }
      ++without_fix;
      max_out_fused = std::max(max_out_fused, ef);
      max_out_hold = std::max(max_out_hold, std::hypot(last.x - s.truth.x, last.y - s.truth.y));
    }
    const double n = static_cast<double>(run.samples.size());
    const double rms_fused = std::sqrt(se_fused / n), rms_odo = std::sqrt(se_odo / n);
    std::printf("seed %llu: rms fused %.3f m, odometry %.2f m; in dropouts (%d s) max fused %.3f m, last fix %.1f m\n",
                static_cast<unsigned long long>(seed), rms_fused, rms_odo, without_fix, max_out_fused, max_out_hold);
    EXPECT_GE(without_fix, 100) << "the injected windows alone are 100 s";
    EXPECT_LT(rms_fused, 0.05 * rms_odo) << "seed " << seed;
    EXPECT_LT(rms_fused, 0.15) << "seed " << seed;
    EXPECT_LT(max_fused, 0.6) << "seed " << seed;
    EXPECT_LT(max_out_fused, 0.05 * max_out_hold) << "seed " << seed;
    // Seed 5 meets three wheel slips within 1.1 s at t = 304 s (0.29 m of motion lost):
    // the next fixes are rejected, then reacquired (gps_reacquire_after).
    EXPECT_EQ(run.final.gps_reacquired, seed == 5 ? 1 : 0) << "seed " << seed;
  }
}

struct NeesSummary {
  double within = 0, above = 0, pooled_within = 0;
  Eigen::Vector3d axes = Eigen::Vector3d::Zero();  ///< mean of e_i^2 / P_ii per axis (1 if consistent)
};

// Monte Carlo consistency (Bar-Shalom et al. 2001, section 5.4): over N runs the
// average NEES at an epoch times N is chi-square with 3N dof; a single run's NEES is
// chi-square with 3 dof. Both are checked against two-sided 95 % bounds.
NeesSummary monte_carlo_nees(const PoseFilterConfig& filter, int runs, std::uint64_t first_seed) {
  std::vector<TourRun> all;
  for (int i = 0; i < runs; ++i) {
    TourSpec spec;
    spec.seed = first_seed + i;
    spec.faults = hw::parse_faults(kDropouts);
    spec.filter = filter;
    all.push_back(drive_tour(spec));
  }
  std::size_t epochs = all[0].samples.size();
  for (const TourRun& r : all) epochs = std::min(epochs, r.samples.size());
  const double lo = chi_square_quantile(3 * runs, 0.025) / runs, hi = chi_square_quantile(3 * runs, 0.975) / runs;
  const double lo1 = chi_square_quantile(3, 0.025), hi1 = chi_square_quantile(3, 0.975);
  NeesSummary out;
  for (std::size_t k = 0; k < epochs; ++k) {
    double mean = 0;
    for (const TourRun& r : all) {
      const TourSample& s = r.samples[k];
      const double v = nees(s.fused, s.truth);
      mean += v / runs;
      out.pooled_within += (v >= lo1 && v <= hi1) ? 1 : 0;
      const Eigen::Vector3d e(s.truth.x - s.fused.x, s.truth.y - s.fused.y, wrap_angle(s.truth.heading - s.fused.heading));
      out.axes += e.cwiseAbs2().cwiseQuotient(s.fused.covariance.diagonal());
    }
    out.within += (mean >= lo && mean <= hi) ? 1 : 0;
    out.above += mean > hi ? 1 : 0;
  }
  const double n = static_cast<double>(epochs * runs);
  out.within /= epochs;
  out.above /= epochs;
  out.pooled_within /= n;
  out.axes /= n;
  std::printf("%d runs x %zu epochs: average NEES within [%.2f, %.2f] at %.1f %% of epochs, above at %.1f %%;"
              " single-run NEES within [%.2f, %.2f] at %.1f %%; mean e^2/P per axis x %.2f y %.2f heading %.2f\n",
              runs, epochs, lo, hi, 100 * out.within, 100 * out.above, lo1, hi1, 100 * out.pooled_within,
              out.axes.x(), out.axes.y(), out.axes.z());
  return out;
}

TEST(PoseFusionTour, NeesIsWithinChiSquareBoundsForMostOfTheTour) {
  // The filter's slip term matched to the simulator's (see effective_slip_max).
  PoseFilterConfig matched;
  matched.odometry.slip_max = effective_slip_max(hw::OdometryModel{}, 1.0, hw::SimConfig{}.control_dt);
  EXPECT_NEAR(matched.odometry.slip_max, 0.153, 0.001);
  // Per time step, a single run's NEES is within its 95 % bounds at 93-94 % of the
  // (run, epoch) pairs for every seed set tried. The 40-run average is more fragile: a slip
  // loses up to 0.1 m within one control step, 10 sigma of the Gaussian the filter keeps
  // for it between two fixes, and one run's slip lifts the average above its bound for the
  // next few epochs. Seeds 101, 301, 401, 501, 601 (+39; VANTAGE_NEES_SEED picks the
  // first) gave 77-85 % of epochs within and 5-16 % above; mean e^2/P per axis 0.9-1.13.
  const char* seed_env = std::getenv("VANTAGE_NEES_SEED");
  const NeesSummary m = monte_carlo_nees(matched, 40, seed_env ? std::strtoull(seed_env, nullptr, 10) : 101);
  EXPECT_GE(m.pooled_within, 0.92);
  EXPECT_GE(m.within, 0.70);
  EXPECT_LE(m.above, 0.20);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(m.axes(i), 1.0, 0.2) << "axis " << i;
  // With the defaults (slips of up to 0.3 m, as hw::OdometryModel states them) the
  // filter is conservative in position.
  const NeesSummary d = monte_carlo_nees(PoseFilterConfig{}, 20, 201);
  EXPECT_LE(d.above, 0.05);
  EXPECT_GE(d.pooled_within, 0.92);
  EXPECT_LT(d.axes.x(), 0.9);
  EXPECT_LT(d.axes.y(), 0.9);
}

TEST(PoseFusionTour, CovarianceGrowsDuringADropoutAndShrinksWhenGpsReturns) {
  TourSpec spec;
  spec.seed = 7;
  spec.faults = hw::parse_faults("gps-off=60:100");
  const TourRun run = drive_tour(spec);
  auto sigma = [](const TourSample& s) { return std::sqrt(s.fused.covariance.topLeftCorner<2, 2>().trace()); };
  const TourSample* before = nullptr;
  const TourSample* end = nullptr;
  double previous = 0;
  for (const TourSample& s : run.samples) {
    if (s.time < 60 && s.gps) before = &s;
    if (s.time < 60 || s.time >= 100) continue;
    ASSERT_FALSE(s.gps) << s.time;
    EXPECT_GE(sigma(s), previous * 0.99) << "t = " << s.time;
    previous = sigma(s);
    end = &s;
  }
  ASSERT_TRUE(before && end);
  std::printf("position sigma %.3f m before the dropout, %.3f m after 40 s without GPS (error %.3f m)\n",
              sigma(*before), sigma(*end), position_error(end->fused.pose(), end->truth));
  EXPECT_GT(sigma(*end), 3 * sigma(*before));
  EXPECT_LT(position_error(end->fused.pose(), end->truth), 3 * sigma(*end));
  // The first fixes after the window pull it back.
  int fixes = 0;
  for (const TourSample& s : run.samples) {
    if (s.time < 100 || !s.gps || ++fixes < 3) continue;
    EXPECT_LT(sigma(s), sigma(*end) / 3) << s.time;
    break;
  }
  EXPECT_EQ(fixes, 3);
}

TEST(PoseFusionTour, ScanPoseCovarianceCoversTheTrueScannerPose) {
  // What the store records: T_world_scan and its 6x6 covariance at each epoch, against
  // the simulator's true scanner pose, error in PoseCovariance's convention.
  const double gate = chi_square_quantile(6, 0.99);
  int inside = 0, total = 0;
  double max_z = 0;
  TourSpec spec;
  spec.seed = 3;
  spec.faults = hw::parse_faults(kDropouts);
  spec.at_epoch = [&](hw::Simulator& sim, PoseFilter& filter) {
    const ScanPoseEstimate s = scan_pose(filter.estimate(), {.mount_height = sim.scanner().mount_height(),
                                                             .ground_z = 0, .z_sigma = 0.3});
    const Pose truth = sim.true_scanner_pose();
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = truth.translation() - s.T_world_scan.translation();
    const Eigen::AngleAxisd r(truth.linear() * s.T_world_scan.linear().transpose());
    e.tail<3>() = r.angle() * r.axis();
    const double v = e.dot(s.covariance.ldlt().solve(e));
    inside += v <= gate;
    ++total;
    max_z = std::max(max_z, std::abs(e.z()));
  };
  drive_tour(spec);
  std::printf("6-DoF scan pose NEES within the 99 %% gate at %d of %d epochs (|z error| <= %.2f m)\n", inside, total, max_z);
  EXPECT_GE(inside, 0.95 * total);
  EXPECT_LT(max_z, 0.3);
}

}  // namespace
}  // namespace vantage::localization::test
