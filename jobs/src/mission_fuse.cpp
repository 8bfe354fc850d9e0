#include "mission_fuse.hpp"

#include <cmath>
#include <cstdio>

#include <Eigen/Eigenvalues>

#include "vantage/localization/pose_types.hpp"

namespace vantage::jobs::mission {

FusedPose fuse_with_prior(const Pose& prior, const PoseCovariance& prior_cov, const Pose& icp,
                          const PoseCovariance& icp_information, double floor_m, double floor_rad,
                          double gate_probability) {
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  FusedPose out;
  // ICP's covariance, never sharper than the floor (its residuals are correlated).
  // Directions ICP does not constrain (icp.cpp: a street canyon's axis) carry no
  // information: a variance of 1e6 there, the inverse elsewhere.
  PoseCovariance icp_cov = PoseCovariance::Zero();
  const Eigen::SelfAdjointEigenSolver<PoseCovariance> eig(0.5 * (icp_information + icp_information.transpose()));
  const double top = eig.eigenvalues().maxCoeff();
  for (int k = 0; k < 6; ++k) {
    const double l = eig.eigenvalues()[k];
    const double var = l > 1e-7 * std::max(top, 1e-300) && l > 0 ? 1 / l : 1e6;
    icp_cov += var * eig.eigenvectors().col(k) * eig.eigenvectors().col(k).transpose();
  }
  for (int k = 0; k < 6; ++k) icp_cov(k, k) += std::pow(k < 3 ? floor_m : floor_rad, 2);
  // The difference in the convention R = Exp(r) R_prior, t = t_prior + d.
  Vector6d delta;
  delta.head<3>() = icp.translation() - prior.translation();
  const Eigen::AngleAxisd aa(icp.rotation() * prior.rotation().transpose());
  delta.tail<3>() = aa.angle() * aa.axis();
  const PoseCovariance S = prior_cov + icp_cov;
  out.mahalanobis2 = delta.dot(S.ldlt().solve(delta));
  const double gate = localization::chi_square_quantile(6, gate_probability);
  char buf[160];
  std::snprintf(buf, sizeof buf, "%.3f m, %.2f deg from the fused pose (Mahalanobis^2 %.1f, gate %.1f)",
                delta.head<3>().norm(), delta.tail<3>().norm() * 180 / M_PI, out.mahalanobis2, gate);
  out.note = buf;
  if (!(out.mahalanobis2 <= gate)) return out;
  // Kalman form of the information-weighted mean: x = K delta, P = (I - K) P_prior.
  const PoseCovariance K = prior_cov * S.inverse();
  const Vector6d x = K * delta;
  out.T_world_scan = Pose::Identity();
  const Eigen::Vector3d r = x.tail<3>();
  const Eigen::Matrix3d R = r.norm() > 0 ? Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix()
                                         : Eigen::Matrix3d::Identity();
  out.T_world_scan.linear() = R * prior.rotation();
  out.T_world_scan.translation() = prior.translation() + x.head<3>();
  out.covariance = (PoseCovariance::Identity() - K) * prior_cov;
  out.covariance = 0.5 * (out.covariance + out.covariance.transpose()).eval();
  out.accepted = true;
  return out;
}

}  // namespace vantage::jobs::mission
