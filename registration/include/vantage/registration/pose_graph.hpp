#pragma once
// Pose graph over scans (seed section 4.3 and end of section 6: the robot's estimate
// alone is not enough, registration has to correct it): nodes are the scans'
// T_world_scan, edges the relative poses ICP measured between overlapping scans (with
// their information), priors the robot's own estimates (GPS, odometry) with their
// covariance. Solved with Ceres (Levenberg-Marquardt, sparse Cholesky); Ceres stays in
// the .cpp.
//
// Residuals, in the tangent convention of icp.hpp / vantage::PoseCovariance
// (translation first, then a rotation vector about the left frame's axes):
//   edge (i = target, j = source): e = (t_ij - t_m, Log(R_ij R_m^T)) with
//     (R_ij, t_ij) = T_world_i^-1 T_world_j and (R_m, t_m) the measured T_target_source;
//     cost rho(|L e|^2), L^T L = the edge's information with its covariance floored
//     (PoseGraphConfig), rho the robust loss (Huber or Cauchy, scale in standard
//     deviations) so that one wrong edge cannot bend the map;
//   prior on node i: e = (t_i - t_0, Log(R_i R_0^T)), cost |e|^2 in the metric of the
//     inverse covariance (no robust loss: the estimate's covariance is trusted).
//
// Deterministic (Ceres runs single-threaded here; pose graphs of hundreds of scans
// solve in milliseconds). Thread-safe: no shared state.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vantage/registration/icp.hpp"

namespace vantage::registration {

struct PoseGraphNode {
  std::int64_t id = 0;                   ///< scan id, for messages
  Pose T_world_scan = Pose::Identity();  ///< initial estimate, also the prior's mean
  /// Covariance of T_world_scan (PoseCovariance convention); none: the config's default.
  std::optional<Matrix6d> prior_covariance{};
  bool fixed = false;  ///< held constant (e.g. the scan that defines the world frame)
};

struct PoseGraphEdge {
  std::size_t target = 0, source = 0;        ///< node indices
  Pose T_target_source = Pose::Identity();  ///< measured (ICP)
  Matrix6d information = Matrix6d::Identity();
};

struct PoseGraphConfig {
  /// On edges. Cauchy is solved in two rounds: Huber from the initial poses, then Cauchy
  /// from Huber's solution (graduated robustness), so a wrong edge is all but ignored.
  RobustKernel loss = RobustKernel::cauchy;
  double loss_scale = 3.0;  ///< standard deviations (whitened residual) where the loss bends
  /// Every edge's covariance is at least this (added to the inverse of its information):
  /// ICP's information treats its points as independent and is overconfident.
  double edge_translation_floor = 0.003;  ///< metres (ICP on street scans: 0.5 to 3 mm)
  double edge_rotation_floor = 3e-4;      ///< radians (ICP on street scans: 0.005 to 0.02 deg)
  bool use_priors = true;   ///< priors on every node that is not fixed
  double default_translation_sigma = 1.0;  ///< metres, for nodes without a covariance
  double default_rotation_sigma = 0.05;    ///< radians, for nodes without a covariance
  int max_iterations = 200;
  double function_tolerance = 1e-12;  ///< Ceres' relative cost change to stop at
  /// Names the bad field; throws a BadInput Error.
  void validate() const;
};

struct PoseGraphResult {
  bool ok = false;                   ///< Ceres found a usable solution
  std::vector<Pose> T_world_scan;    ///< per node; the initial poses unless ok
  std::vector<double> edge_error;    ///< per edge, |L^T e| at the solution (standard deviations)
  std::vector<bool> edge_outlier;    ///< per edge, edge_error above the loss scale
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
  double time_s = 0;
  std::string summary;  ///< Ceres' BriefReport
  std::string message;
};

/// Optimises the graph. BadInput for an edge naming a node that does not exist, a
/// non-finite pose, or a covariance / information that is not symmetric positive
/// (semi-)definite (covariances must be positive definite). A graph with no fixed node
/// and priors off fixes node 0 (the gauge).
PoseGraphResult optimize_pose_graph(const std::vector<PoseGraphNode>& nodes,
                                    const std::vector<PoseGraphEdge>& edges,
                                    const PoseGraphConfig& config = {});

}  // namespace vantage::registration
