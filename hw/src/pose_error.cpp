// Pose errors against ground truth (pose_error.hpp).
#include "vantage/hw/pose_error.hpp"

#include <algorithm>
#include <cmath>

namespace vantage::hw {

PoseError pose_error(const Pose& T_true, const Pose& T_est) {
  PoseError e;
  e.translation = (T_est.translation() - T_true.translation()).norm();
  const Eigen::Quaterniond q(T_true.linear().transpose() * T_est.linear());
  e.rotation = 2 * std::atan2(q.vec().norm(), std::abs(q.w()));
  return e;
}

double nearest_rank_percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  q = std::clamp(q, 0.0, 1.0);
  // Nearest rank: the ceil(q n)-th smallest value (1-based), at least the first.
  const auto n = values.size();
  const auto rank = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(q * static_cast<double>(n) - 1e-9)));
  std::nth_element(values.begin(), values.begin() + static_cast<long>(rank - 1), values.end());
  return values[rank - 1];
}

PoseErrorStats summarize_pose_errors(const std::vector<PoseError>& errors) {
  PoseErrorStats s;
  s.count = errors.size();
  if (errors.empty()) return s;
  std::vector<double> t, r;
  for (const PoseError& e : errors) {
    t.push_back(e.translation);
    r.push_back(e.rotation);
    s.mean_translation += e.translation;
    s.mean_rotation += e.rotation;
    s.max_translation = std::max(s.max_translation, e.translation);
    s.max_rotation = std::max(s.max_rotation, e.rotation);
  }
  s.mean_translation /= static_cast<double>(s.count);
  s.mean_rotation /= static_cast<double>(s.count);
  s.p95_translation = nearest_rank_percentile(t, 0.95);
  s.p95_rotation = nearest_rank_percentile(r, 0.95);
  return s;
}

}  // namespace vantage::hw
