// Pose-graph optimisation with Ceres (pose_graph.hpp). Each node is a unit quaternion
// (Eigen order x, y, z, w, on EigenQuaternionManifold) and a translation.
#include "vantage/registration/pose_graph.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "vantage/engine/error.hpp"

namespace vantage::registration {

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Symmetric square root of a symmetric positive semi-definite matrix: S with S^T S = M.
/// Returns false when M is not symmetric PSD (or, with `definite`, not PD).
bool sqrt_psd(const Matrix6d& M, Matrix6d& S, bool definite) {
  if (!M.allFinite() || !M.isApprox(M.transpose(), 1e-9)) return false;
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(0.5 * (M + M.transpose()));
  const Vector6d ev = es.eigenvalues();
  const double tol = 1e-12 * std::max(1.0, ev.cwiseAbs().maxCoeff());
  if (ev.minCoeff() < -tol || (definite && ev.minCoeff() <= 0)) return false;
  S = es.eigenvectors() * ev.cwiseMax(0.0).cwiseSqrt().asDiagonal() * es.eigenvectors().transpose();
  return true;
}

/// (t_a - t_b, Log(R_a R_b^T)) for quaternion/translation pairs, any scalar type.
template <typename T>
void tangent_difference(const Eigen::Quaternion<T>& qa, const Eigen::Matrix<T, 3, 1>& ta,
                        const Eigen::Quaternion<T>& qb, const Eigen::Matrix<T, 3, 1>& tb, T* e) {
  const Eigen::Quaternion<T> dq = qa * qb.conjugate();
  const T wxyz[4] = {dq.w(), dq.x(), dq.y(), dq.z()};
  for (int k = 0; k < 3; ++k) e[k] = ta[k] - tb[k];
  ceres::QuaternionToAngleAxis(wxyz, e + 3);
}

struct EdgeCost {
  Eigen::Quaterniond q_m;
  Eigen::Vector3d t_m;
  Matrix6d L;  // whitening: |L e|^2 = e^T information e
  template <typename T>
  bool operator()(const T* qi, const T* ti, const T* qj, const T* tj, T* res) const {
    const Eigen::Map<const Eigen::Quaternion<T>> Qi(qi), Qj(qj);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> Ti(ti), Tj(tj);
    const Eigen::Quaternion<T> Qi_inv = Qi.conjugate();
    const Eigen::Quaternion<T> q_pred = Qi_inv * Qj;
    const Eigen::Matrix<T, 3, 1> t_pred = Qi_inv * (Tj - Ti);
    T e[6];
    tangent_difference<T>(q_pred, t_pred, q_m.cast<T>(), t_m.cast<T>(), e);
    const Eigen::Map<const Eigen::Matrix<T, 6, 1>> ev(e);
    Eigen::Map<Eigen::Matrix<T, 6, 1>> out(res);
    out = L.cast<T>() * ev;
    return true;
  }
};

struct PriorCost {
  Eigen::Quaterniond q0;
  Eigen::Vector3d t0;
  Matrix6d L;
  template <typename T>
  bool operator()(const T* q, const T* t, T* res) const {
    const Eigen::Map<const Eigen::Quaternion<T>> Q(q);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> Tt(t);
    T e[6];
    tangent_difference<T>(Q, Eigen::Matrix<T, 3, 1>(Tt), q0.cast<T>(), t0.cast<T>(), e);
    const Eigen::Map<const Eigen::Matrix<T, 6, 1>> ev(e);
    Eigen::Map<Eigen::Matrix<T, 6, 1>> out(res);
    out = L.cast<T>() * ev;
    return true;
  }
};

/// The information of a measurement whose covariance is at least `floor` (F):
/// (I^-1 + F)^-1 written as I (1 + F I)^-1, defined for a singular I too. ICP's J^T J
/// counts every point as independent and claims sub-millimetre precision; the floor
/// keeps edges comparable, so that a robust loss in sigmas treats them alike.
Matrix6d floored(const Matrix6d& info, const Matrix6d& floor) {
  if (floor.isZero()) return info;
  const Matrix6d M = info * (Matrix6d::Identity() + floor * info).inverse();
  return 0.5 * (M + M.transpose());
}

struct NodeState {
  Eigen::Quaterniond q;
  Eigen::Vector3d t;
};

Pose to_pose(const NodeState& s) {
  Pose T = Pose::Identity();
  T.linear() = s.q.normalized().toRotationMatrix();
  T.translation() = s.t;
  return T;
}

}  // namespace

void PoseGraphConfig::validate() const {
  auto bad = [](const std::string& field, const std::string& rule, double v) {
    throw bad_input("PoseGraphConfig." + field + " must be " + rule + ", got " + std::to_string(v));
  };
  if (!(loss_scale > 0) || !std::isfinite(loss_scale)) bad("loss_scale", "> 0", loss_scale);
  if (!(default_translation_sigma > 0) || !std::isfinite(default_translation_sigma))
    bad("default_translation_sigma", "> 0 metres", default_translation_sigma);
  if (!(default_rotation_sigma > 0) || !std::isfinite(default_rotation_sigma))
    bad("default_rotation_sigma", "> 0 radians", default_rotation_sigma);
  if (max_iterations < 1) bad("max_iterations", ">= 1", max_iterations);
  if (!(edge_translation_floor >= 0) || !std::isfinite(edge_translation_floor))
    bad("edge_translation_floor", ">= 0 metres", edge_translation_floor);
  if (!(edge_rotation_floor >= 0) || !std::isfinite(edge_rotation_floor))
    bad("edge_rotation_floor", ">= 0 radians", edge_rotation_floor);
  if (!(function_tolerance >= 0)) bad("function_tolerance", ">= 0", function_tolerance);
}

PoseGraphResult optimize_pose_graph(const std::vector<PoseGraphNode>& nodes, const std::vector<PoseGraphEdge>& edges,
                                    const PoseGraphConfig& config) {
  const auto start = std::chrono::steady_clock::now();
  config.validate();
  PoseGraphResult result;
  for (const auto& n : nodes) result.T_world_scan.push_back(n.T_world_scan);
  result.edge_error.assign(edges.size(), 0.0);
  result.edge_outlier.assign(edges.size(), false);
  if (nodes.empty()) {
    result.message = "empty pose graph";
    return result;
  }
  std::vector<NodeState> state(nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const Pose& T = nodes[i].T_world_scan;
    if (!T.matrix().allFinite())
      throw bad_input("pose graph: the initial pose is not finite", {.scan = nodes[i].id});
    state[i] = {Eigen::Quaterniond(T.rotation()).normalized(), T.translation()};
  }
  ceres::Problem::Options popts;
  popts.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(popts);
  ceres::EigenQuaternionManifold quaternion_manifold;
  for (auto& s : state) {
    problem.AddParameterBlock(s.q.coeffs().data(), 4, &quaternion_manifold);
    problem.AddParameterBlock(s.t.data(), 3);
  }
  std::vector<EdgeCost> edge_costs;
  edge_costs.reserve(edges.size());
  std::vector<ceres::LossFunctionWrapper*> losses;  // owned by the problem
  Matrix6d floor = Matrix6d::Zero();
  floor.diagonal().head<3>().setConstant(config.edge_translation_floor * config.edge_translation_floor);
  floor.diagonal().tail<3>().setConstant(config.edge_rotation_floor * config.edge_rotation_floor);
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const auto& e = edges[k];
    if (e.target >= nodes.size() || e.source >= nodes.size() || e.target == e.source)
      throw bad_input("pose graph: edge " + std::to_string(k) + " joins nodes " + std::to_string(e.target) + " and " +
                      std::to_string(e.source) + " of " + std::to_string(nodes.size()));
    Matrix6d L;
    if (!e.T_target_source.matrix().allFinite() || !sqrt_psd(e.information, L, false) ||
        !sqrt_psd(floored(e.information, floor), L, false))
      throw bad_input("pose graph: edge " + std::to_string(k) + " (scan " + std::to_string(nodes[e.source].id) +
                      " to " + std::to_string(nodes[e.target].id) +
                      ") has a non-finite pose or an information matrix that is not symmetric positive semi-definite");
    edge_costs.push_back({Eigen::Quaterniond(e.T_target_source.rotation()).normalized(), e.T_target_source.translation(), L});
    // Ceres' losses take the squared norm: scale a is where rho bends, in sigmas. Cauchy
    // starts from Huber's solution (below), so the wrapper's loss is swapped later.
    ceres::LossFunctionWrapper* loss = nullptr;
    if (config.loss != RobustKernel::none) {
      loss = new ceres::LossFunctionWrapper(new ceres::HuberLoss(config.loss_scale), ceres::TAKE_OWNERSHIP);
      losses.push_back(loss);
    }
    auto* cost = new ceres::AutoDiffCostFunction<EdgeCost, 6, 4, 3, 4, 3>(new EdgeCost(edge_costs.back()));
    problem.AddResidualBlock(cost, loss, state[e.target].q.coeffs().data(), state[e.target].t.data(),
                             state[e.source].q.coeffs().data(), state[e.source].t.data());
  }
  bool any_fixed = false;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].fixed) {
      any_fixed = true;
      problem.SetParameterBlockConstant(state[i].q.coeffs().data());
      problem.SetParameterBlockConstant(state[i].t.data());
      continue;
    }
    if (!config.use_priors) continue;
    Matrix6d cov = Matrix6d::Zero();
    if (nodes[i].prior_covariance) {
      cov = *nodes[i].prior_covariance;
    } else {
      cov.diagonal().head<3>().setConstant(config.default_translation_sigma * config.default_translation_sigma);
      cov.diagonal().tail<3>().setConstant(config.default_rotation_sigma * config.default_rotation_sigma);
    }
    Matrix6d S;
    if (!sqrt_psd(cov, S, true))
      throw bad_input("pose graph: the covariance of the initial pose is not symmetric positive definite",
                      {.scan = nodes[i].id});
    const Matrix6d L = S.inverse();  // (S^-1)^T S^-1 = cov^-1, S symmetric
    auto* cost = new ceres::AutoDiffCostFunction<PriorCost, 6, 4, 3>(new PriorCost{state[i].q, state[i].t, L});
    problem.AddResidualBlock(cost, nullptr, state[i].q.coeffs().data(), state[i].t.data());
  }
  if (!any_fixed && !config.use_priors) {
    problem.SetParameterBlockConstant(state[0].q.coeffs().data());
    problem.SetParameterBlockConstant(state[0].t.data());
  }
  ceres::Solver::Options opts;
  opts.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  opts.max_num_iterations = config.max_iterations;
  opts.function_tolerance = config.function_tolerance;
  opts.gradient_tolerance = 1e-14;
  opts.parameter_tolerance = 1e-12;
  opts.num_threads = 1;  // the engine owns threads; and single-threaded is deterministic
  opts.logging_type = ceres::SILENT;
  opts.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(opts, &problem, &summary);
  result.iterations = static_cast<int>(summary.iterations.size()) - 1;
  result.initial_cost = summary.initial_cost;
  result.summary = summary.BriefReport();
  // Graduated robustness: Huber (convex in each residual) brings the graph near the
  // answer from drifted estimates; Cauchy, which all but ignores an edge far beyond its
  // scale, then lets the consistent majority win against a wrong edge (Black and
  // Rangarajan 1996 on graduated robust estimation).
  if (config.loss == RobustKernel::cauchy && summary.IsSolutionUsable()) {
    for (auto* l : losses) l->Reset(new ceres::CauchyLoss(config.loss_scale), ceres::TAKE_OWNERSHIP);
    ceres::Solve(opts, &problem, &summary);
    result.iterations += static_cast<int>(summary.iterations.size()) - 1;
    result.summary = "Huber, then Cauchy: " + summary.BriefReport();
  }
  result.final_cost = summary.final_cost;
  result.ok = summary.IsSolutionUsable();
  if (result.ok) {
    for (std::size_t i = 0; i < nodes.size(); ++i) result.T_world_scan[i] = to_pose(state[i]);
    std::size_t outliers = 0;
    for (std::size_t k = 0; k < edges.size(); ++k) {
      double r[6];
      const auto& e = edges[k];
      const auto& c = edge_costs[k];
      c(state[e.target].q.coeffs().data(), state[e.target].t.data(), state[e.source].q.coeffs().data(),
        state[e.source].t.data(), r);
      result.edge_error[k] = Eigen::Map<const Vector6d>(r).norm();
      result.edge_outlier[k] = config.loss != RobustKernel::none && result.edge_error[k] > config.loss_scale;
      outliers += result.edge_outlier[k];
    }
    char buf[200];
    std::snprintf(buf, sizeof buf, "pose graph: %zu nodes, %zu edges (%zu beyond the loss scale), %d iterations",
                  nodes.size(), edges.size(), outliers, result.iterations);
    result.message = buf;
  } else {
    result.message = "pose graph: Ceres found no usable solution: " + summary.message;
  }
  result.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace vantage::registration
