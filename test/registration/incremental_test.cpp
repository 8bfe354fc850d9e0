// Incremental registration as the mission uses it: each new scan, whose fused pose is
// off by up to 0.5 m and 3 deg, registers against the model of the scans before it; a
// scan with no overlap keeps its pose and is flagged failed.
#include <gtest/gtest.h>

#include "sim_fixture.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/registration/incremental.hpp"

namespace vantage::registration {
namespace {

using namespace test;

TEST(Incremental, EachScanRegistersAgainstTheModelOfThoseBefore) {
  const Pose truth[] = {scan_pose(54, 53, 0.1), scan_pose(78, 53, 1.0), scan_pose(102, 53, -2.0),
                        scan_pose(102, 77, 0.5), scan_pose(198, 149, 0.0), scan_pose(78, 101, 3.0)};
  const Pose err[] = {Pose::Identity(),
                      perturbation(0.5, {1, -0.6, 0.1}, 3, {0.2, 0.1, 1}),
                      perturbation(0.5, {-0.3, 1, -0.2}, 3, {1, 0.3, 0.5}),
                      perturbation(0.4, {0.5, 0.5, 0.1}, 2, {0, 0, 1}),
                      perturbation(0.5, {1, 1, 0}, 3, {0, 0, 1}),
                      perturbation(0.5, {-1, 0.2, 0}, 3, {0.1, -0.2, 1})};
  IncrementalRegistrar reg;
  std::size_t points = 0;
  for (int i = 0; i < 6; ++i) {
    const Pose init = truth[i] * err[i];
    const IncrementalOutcome o = reg.add(i + 1, scan_at(truth[i], 300 + i), init);
    EXPECT_EQ(o.first, i == 0);
    if (i == 4) {  // across the site: nothing of the model near it
      EXPECT_EQ(o.quality.status, RegistrationStatus::failed);
      EXPECT_NE(o.quality.note.find("too little overlap"), std::string::npos) << o.quality.note;
      EXPECT_EQ(o.T_world_scan.matrix(), init.matrix());
    } else {
      EXPECT_EQ(o.quality.status, RegistrationStatus::registered) << i << ": " << o.quality.note;
      EXPECT_LT(translation_error(o.T_world_scan, truth[i]), 0.02) << i;
      EXPECT_LT(rotation_error_deg(o.T_world_scan, truth[i]), 0.1) << i;
    }
    EXPECT_EQ(o.quality.reference, 0);
    EXPECT_GT(o.model_points, points);  // failed scans join the model too (add_failed)
    points = o.model_points;
  }
  EXPECT_EQ(reg.scans(), 6u);
  EXPECT_EQ(reg.model().size(), reg.model_points());
}

TEST(Incremental, FailedScansCanBeKeptOutOfTheModel) {
  IncrementalConfig c;
  c.add_failed = false;
  IncrementalRegistrar reg(c);
  reg.add_registered(1, scan_at(scan_pose(54, 53, 0), 1), scan_pose(54, 53, 0));
  const std::size_t before = reg.model_points();
  const IncrementalOutcome o = reg.add(2, scan_at(scan_pose(198, 149, 0), 2), scan_pose(198, 149, 0));
  EXPECT_EQ(o.quality.status, RegistrationStatus::failed);
  EXPECT_EQ(reg.model_points(), before);
  EXPECT_THROW(reg.add(3, PointCloud{}, Pose::Identity()), Error);
  c.model_voxel = -1;
  EXPECT_THROW(IncrementalRegistrar{c}, Error);
}

}  // namespace
}  // namespace vantage::registration
