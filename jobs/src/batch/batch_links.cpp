// What became of each link of the batch pipeline (batch_parts.hpp).
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

#include "batch_parts.hpp"

namespace vantage::jobs::batch {

namespace {

using registration::Matrix6d;

// The link's translation sigma (metres): the square root of the largest eigenvalue of the
// translation block of its covariance. A direction the geometry leaves unconstrained has
// no information: infinite then.
double translation_sigma(const Matrix6d& information) {
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(information);
  if (es.info() != Eigen::Success || es.eigenvalues().minCoeff() <= 0) return INFINITY;
  const Matrix6d covariance = es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() *
                              es.eigenvectors().transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> t(covariance.topLeftCorner<3, 3>());
  return std::sqrt(std::max(0.0, t.eigenvalues().maxCoeff()));
}

int rank(const std::string& flag) {
  if (flag == "outlier") return 0;
  if (flag == "weak") return 1;
  if (flag == "good") return 2;
  if (flag == "gated") return 3;
  return 4;
}

}  // namespace

std::vector<BatchLink> classify_links(const registration::BatchResult& b) {
  std::vector<BatchLink> links;
  for (std::size_t k = 0; k < b.pairs.size(); ++k) {
    const auto& icp = b.pairs[k].icp;
    BatchLink l;
    l.pair = k;
    const int edge = k < b.pair_edge.size() ? b.pair_edge[k] : -1;
    if (edge >= 0) {
      const auto e = static_cast<std::size_t>(edge);
      l.edge_error = e < b.graph.edge_error.size() ? b.graph.edge_error[e] : 0;
      l.sigma_m = translation_sigma(icp.information);
      const bool outlier = e < b.graph.edge_outlier.size() && b.graph.edge_outlier[e];
      l.flag = outlier ? "outlier" : icp.inlier_fraction < kWeakOverlap || !std::isfinite(l.sigma_m) ? "weak" : "good";
    } else {
      l.flag = k < b.pair_gated.size() && b.pair_gated[k] ? "gated" : "failed";
    }
    links.push_back(l);
  }
  std::stable_sort(links.begin(), links.end(), [](const BatchLink& a, const BatchLink& c) {
    if (rank(a.flag) != rank(c.flag)) return rank(a.flag) < rank(c.flag);
    return a.edge_error > c.edge_error;
  });
  return links;
}

}  // namespace vantage::jobs::batch
