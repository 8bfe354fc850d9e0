#pragma once
// Pose errors of registered scans against the simulator's ground truth (issue 9,
// "Quality of the result"). Both poses are T_world_scan (scanner frame to world frame).
//   translation error: |t_est - t_true|, metres (where the scanner was put);
//   rotation error: the angle of R_true^T R_est, radians (what turned the scan, in any
//   axis), from the quaternion (2 atan2(|q.vec|, |q.w|)), exact near zero where
//   acos((trace - 1) / 2) loses half its digits.
// Pure functions, thread-safe.
#include <cstddef>
#include <vector>

#include "vantage/storage/pose.hpp"

namespace vantage::hw {

struct PoseError {
  double translation = 0;  ///< metres
  double rotation = 0;     ///< radians
  double rotation_deg() const { return rotation * 57.29577951308232; }
};

PoseError pose_error(const Pose& T_world_scan_true, const Pose& T_world_scan_estimated);

/// Summary over scans. p95 is the nearest-rank 95th percentile (the smallest value with
/// at least 95 % of the errors at or below it). All zero when `errors` is empty.
struct PoseErrorStats {
  std::size_t count = 0;
  double mean_translation = 0, p95_translation = 0, max_translation = 0;  ///< metres
  double mean_rotation = 0, p95_rotation = 0, max_rotation = 0;           ///< radians
};

PoseErrorStats summarize_pose_errors(const std::vector<PoseError>& errors);

/// Nearest-rank percentile q in [0, 1] of `values` (0 when empty); used for the model
/// error too.
double nearest_rank_percentile(std::vector<double> values, double q);

}  // namespace vantage::hw
