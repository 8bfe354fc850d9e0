#pragma once
// A registration result combined with the robot's own estimate of the same pose: the
// two-node pose graph (a prior edge and an ICP edge) solved in closed form. ICP against
// a model with little structure slides along it (a single wall) and a model built
// from earlier registrations carries their errors, so a result is kept only when it
// agrees with the fused estimate within both uncertainties (chi-square gate), and then
// each contributes by its information: the estimate dominates where it is sure (GPS),
// registration where the estimate has drifted (a GPS dropout).
#include <string>

#include "vantage/storage/scan_store.hpp"

namespace vantage::jobs::mission {

struct FusedPose {
  bool accepted = false;
  Pose T_world_scan = Pose::Identity();
  PoseCovariance covariance = PoseCovariance::Identity();
  double mahalanobis2 = 0;
  std::string note;
};

/// `prior` with covariance `prior_cov` (PoseCovariance convention, world frame) and the
/// ICP result `icp` with information `icp_information` (the same tangent convention).
/// The ICP covariance is floored at `floor_m` metres and `floor_rad` radians.
FusedPose fuse_with_prior(const Pose& prior, const PoseCovariance& prior_cov, const Pose& icp,
                          const PoseCovariance& icp_information, double floor_m = 0.01,
                          double floor_rad = 0.002, double gate_probability = 0.999);

}  // namespace vantage::jobs::mission
