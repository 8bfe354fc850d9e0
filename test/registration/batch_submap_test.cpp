// The batch's submap pass (BatchConfig::submap_neighbors): a scan that half overlaps each
// of four registered scans, too little for any one pair's overlap test, is registered
// against their union, and lands on its true pose.
#include <gtest/gtest.h>

#include <random>

#include "vantage/engine/error.hpp"
#include "vantage/registration/batch.hpp"

namespace vantage::registration {
namespace {

/// A street 40 m long: the ground and walls facing different ways (so that every stretch
/// of it fixes all six degrees of freedom).
struct Street {
  std::mt19937 rng{7};

  /// A surface point with world x in [x0, x1]: ground, the two facades (y = -6, y = 6,
  /// with jogs every 5 m) or a slanted pillar face.
  Eigen::Vector3d sample(double x0, double x1) {
    std::uniform_real_distribution<double> u(0, 1);
    const double x = x0 + (x1 - x0) * u(rng);
    const double z = 8 * u(rng);
    const double jog = std::fmod(x, 10.0) < 5 ? 0.0 : 1.5;
    switch (static_cast<int>(4 * u(rng))) {
      case 0: return {x, -6 + 12 * u(rng), 0};
      case 1: return {x, -6 - jog, z};
      case 2: return {x, 6 + jog, z};
      default: {  // a pillar every 4 m, its face at 45 degrees
        const double c = 4 * std::floor(x / 4) + 2, t = u(rng) - 0.5;
        return {c + t, 3 + t, z};
      }
    }
  }

  /// A scan of the street between x0 and x1 (scanner frame) from `T_world_scan`.
  PointCloud scan(double x0, double x1, const Pose& T_world_scan, int n = 20000) {
    PointCloud c;
    const Pose inv = T_world_scan.inverse();
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3f p = (inv * sample(x0, x1)).cast<float>();
      c.x.push_back(p.x());
      c.y.push_back(p.y());
      c.z.push_back(p.z());
    }
    return c;
  }
};

Pose at(double x, double y, double yaw_deg) {
  Pose T = Pose::Identity();
  T.translation() = Eigen::Vector3d(x, y, 1);
  T.linear() = Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

/// Scans 0-1 see x in [0, 20], 2-3 see [20, 40], scan 4 sees [12, 28]: half of it on each
/// side. The initial poses are off by a few centimetres and a few tenths of a degree.
std::vector<ScanInput> street_scans(std::vector<Pose>& truth) {
  Street street;
  const double ranges[5][2] = {{0, 20}, {0, 20}, {20, 40}, {20, 40}, {12, 28}};
  const double xs[5] = {8, 12, 28, 32, 20};
  std::vector<ScanInput> scans(5);
  PoseCovariance c = PoseCovariance::Zero();
  c.diagonal() << 0.05 * 0.05, 0.05 * 0.05, 0.1 * 0.1, 1e-4, 1e-4, 0.01 * 0.01;
  for (int i = 0; i < 5; ++i) {
    truth.push_back(at(xs[i], 0.5 * (i % 2), 10.0 * i));
    scans[i].id = i + 1;
    scans[i].points = street.scan(ranges[i][0], ranges[i][1], truth.back());
    scans[i].T_world_scan = truth.back() * at(0.03 * (i % 3 - 1), 0.02 * (i % 2), 0.3 * (i % 3 - 1));
    scans[i].T_world_scan.translation().z() = truth.back().translation().z();
    scans[i].covariance = c;
  }
  scans[0].T_world_scan = truth[0];  // the anchor defines the world frame
  scans[0].fixed = true;
  return scans;
}

BatchConfig strict_overlap() {
  BatchConfig cfg;
  cfg.icp = IcpConfig::pyramid(0.5, 3, 0.1);
  cfg.icp.min_inlier_fraction = 0.7;  // a pair of half-overlapping scans fails
  return cfg;
}

TEST(BatchSubmap, AScanNoPairRegistersIsRegisteredAgainstTheUnionOfItsNeighbours) {
  std::vector<Pose> truth;
  const auto scans = street_scans(truth);
  BatchConfig pairs_only = strict_overlap();
  pairs_only.submap_neighbors = 0;
  const BatchResult before = register_batch(scans, pairs_only);
  ASSERT_TRUE(before.ok) << before.message;
  for (int i = 0; i < 4; ++i) EXPECT_EQ(before.quality[i].status, RegistrationStatus::registered) << i << before.message;
  ASSERT_EQ(before.quality[4].status, RegistrationStatus::failed) << before.quality[4].note;
  EXPECT_NE(before.quality[4].note.find("too little overlap"), std::string::npos) << before.quality[4].note;

  const BatchResult after = register_batch(scans, strict_overlap());
  ASSERT_TRUE(after.ok) << after.message;
  ASSERT_EQ(after.quality[4].status, RegistrationStatus::registered) << after.message;
  EXPECT_NE(after.quality[4].note.find("submap of its 4 nearest scans"), std::string::npos) << after.quality[4].note;
  for (int i = 0; i < 5; ++i) {
    EXPECT_LT((after.T_world_scan[i].translation() - truth[i].translation()).norm(), 0.01) << "scan " << i;
    const Eigen::AngleAxisd e(after.T_world_scan[i].rotation() * truth[i].rotation().transpose());
    EXPECT_LT(e.angle(), 0.1 * M_PI / 180) << "scan " << i;
  }
  // Tried for the scan that failed, and for scans 2 and 3: their pair joins them to each
  // other, to no scan of the anchor's group; against that group alone (x in [0, 20]) they
  // overlap nothing. Scan 4's submap edge goes to its nearest scan (3), so two groups stay.
  std::size_t submaps = 0;
  for (const auto& p : after.pairs) submaps += p.submap_scans > 0;
  EXPECT_EQ(submaps, 3u);
  EXPECT_EQ(before.group, (std::vector<int>{0, 0, 1, 1, -1}));
  EXPECT_EQ(after.group, (std::vector<int>{0, 0, 1, 1, 1}));
}

TEST(BatchSubmap, AnIslandThatItsPriorsAlonePlaceIsRegisteredAgainstTheMainGroup) {
  // Every scan sees the whole street. Scans 0-3 stand at x = 0-12 and pair with one
  // another; scans 4 and 5 at x = 26 and 30 pair only with each other (the others are
  // beyond max_pair_distance): an island. Both their initial heights are 0.25 m high, which
  // their pair cannot tell: the priors alone place the island there.
  Street street;
  std::vector<Pose> truth;
  std::vector<ScanInput> scans(6);
  PoseCovariance c = PoseCovariance::Zero();
  c.diagonal() << 0.05 * 0.05, 0.05 * 0.05, 0.3 * 0.3, 1e-4, 1e-4, 0.01 * 0.01;
  const double xs[6] = {0, 4, 8, 12, 26, 30};
  for (int i = 0; i < 6; ++i) {
    truth.push_back(at(xs[i], 0.5 * (i % 2), 10.0 * i));
    scans[i].id = i + 1;
    scans[i].points = street.scan(0, 40, truth.back());
    scans[i].T_world_scan = truth.back() * at(0.03 * (i % 3 - 1), 0.02 * (i % 2), 0.3 * (i % 3 - 1));
    scans[i].T_world_scan.translation().z() = truth.back().translation().z() + (i >= 4 ? 0.25 : 0.0);
    scans[i].covariance = c;
  }
  scans[0].T_world_scan = truth[0];
  scans[0].fixed = true;
  BatchConfig cfg;
  cfg.icp = IcpConfig::pyramid(0.5, 3, 0.1);
  cfg.max_pair_distance = 10;
  BatchConfig pairs_only = cfg;
  pairs_only.submap_neighbors = 0;
  const BatchResult before = register_batch(scans, pairs_only);
  ASSERT_TRUE(before.ok) << before.message;
  EXPECT_EQ(before.group, (std::vector<int>{0, 0, 0, 0, 1, 1})) << before.message;
  for (int i = 4; i < 6; ++i) EXPECT_GT(before.T_world_scan[i].translation().z() - truth[i].translation().z(), 0.1) << i;

  const BatchResult after = register_batch(scans, cfg);
  ASSERT_TRUE(after.ok) << after.message;
  EXPECT_EQ(after.group, (std::vector<int>(6, 0))) << after.message;
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(after.quality[i].status, RegistrationStatus::registered) << i;
    EXPECT_LT((after.T_world_scan[i].translation() - truth[i].translation()).norm(), 0.01) << "scan " << i;
  }
  EXPECT_NE(after.quality[4].note.find("an island joined by the submap"), std::string::npos) << after.quality[4].note;
}

TEST(BatchSubmap, RegisterToSubmapsChecksItsInputs) {
  std::vector<Pose> truth;
  const auto scans = street_scans(truth);
  BatchResult solved;
  solved.ok = true;
  EXPECT_THROW(register_to_submaps(scans, {}, solved, {}), Error);
  BatchConfig bad;
  bad.submap_neighbors = -1;
  EXPECT_THROW(bad.validate(), Error);
}

}  // namespace
}  // namespace vantage::registration
