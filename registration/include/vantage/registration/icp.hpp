#pragma once
// Pairwise point-to-plane ICP (seed section 4.3: "existing registration techniques,
// including ICP, when there is sufficient overlap"; Chen and Medioni 1992, Besl and
// McKay 1992). Coarse to fine: each level voxel-downsamples both clouds, takes the
// target's normals from local PCA over its k nearest neighbours, matches each source
// point to its nearest target point (nanoflann k-d tree) within the level's maximum
// distance and takes Gauss-Newton steps on the robust (IRLS) point-to-plane error.
//
// Tangent convention (used by the step, by IcpResult::information and by the pose
// graph, and the same as vantage::PoseCovariance): a perturbation
// xi = (dx, dy, dz, rx, ry, rz) of T_target_source = (R, t) means
//   R' = Exp([rx, ry, rz]) * R,   t' = t + [dx, dy, dz],
// a translation in the target frame (metres) and a small rotation vector about the
// target frame's axes (radians).
//
// Determinism: the normal equations are summed per fixed chunk of source points
// (IcpConfig::chunk_points), each chunk in its own slot, then added in chunk order, so
// the result is bit-identical at any thread count. Parallel loops run in the caller's
// TBB arena (run inside Engine::execute or a cpu job).
//
// Thread-safety: a PreparedCloud is immutable once built; any number of align() calls
// may use it at once.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vantage/storage/point_cloud.hpp"
#include "vantage/storage/pose.hpp"

namespace vantage::registration {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

enum class RobustKernel { none, huber, cauchy };
const char* to_string(RobustKernel k) noexcept;
/// "none" | "huber" | "cauchy"; BadInput naming `what` otherwise.
RobustKernel parse_robust_kernel(const std::string& text, const std::string& what);

/// One level of the coarse-to-fine schedule.
struct IcpLevel {
  double voxel_size = 0.1;    ///< metres; 0 = no downsampling at this level
  double max_distance = 0.3;  ///< metres; farther nearest neighbours are not matched
  int max_iterations = 30;
};

struct IcpConfig {
  /// Coarse to fine. The defaults suit outdoor laser scans (metres) whose initial
  /// guess is off by up to about 0.5 m and 3 degrees (the robot's estimate).
  std::vector<IcpLevel> levels{{0.8, 2.5, 25}, {0.25, 0.75, 25}, {0.08, 0.2, 60}};
  int normal_neighbors = 10;  ///< k of the PCA normals (including the point itself)
  /// Target points whose neighbourhood's second principal spread is below this fraction
  /// of the first get no normal (see preprocess.hpp). Off by default: on simulated street
  /// scans the far ground, seen as single scan rings, is what fixes the height, and
  /// rejecting it (0.05) made the error 8x larger (bench/README.md, ICP section).
  double normal_min_spread = 0;
  RobustKernel kernel = RobustKernel::huber;
  /// Kernel width as a fraction of the level's max_distance (Huber's delta, Cauchy's c).
  double kernel_scale = 0.25;
  double translation_epsilon = 1e-4;  ///< metres: converged when a step moves less ...
  double rotation_epsilon = 1e-5;     ///< radians: ... and turns less than this
  /// Or when the mean robust error changes by less than this fraction between steps.
  double error_epsilon = 1e-6;
  /// A result whose fraction of source points matched at the finest level is below
  /// this is reported as too little overlap (status too_little_overlap).
  double min_inlier_fraction = 0.05;
  std::size_t min_inliers = 30;  ///< fewer matches at any step: failed
  /// Directions of the 6-D step whose eigenvalue of J^T W J (rotations scaled by the mean
  /// lever arm) is below this fraction of the largest are not constrained by the
  /// geometry: they get no step (icp.cpp, Constrained); 0: the full Gauss-Newton step.
  double degeneracy_ratio = 1e-3;
  /// The same threshold for the information matrix: directions below it carry none. Set
  /// higher than the step's: a weak direction is worth following from a guess that is
  /// decimetres off, but its result is not worth more than the robot's own estimate in
  /// a pose graph (bench/README.md, "Real sites").
  double information_ratio = 1e-2;
  /// Residual sigma floor of the information matrix (metres), see IcpResult.
  double information_sigma_floor = 0.002;
  std::size_t chunk_points = 2048;  ///< points per parallel chunk (fixed: determinism)

  /// Names the bad field; throws a BadInput Error.
  void validate() const;
  /// A schedule of `levels` levels ending at `max_distance` (metres) and voxel size
  /// `finest_voxel` (metres; < 0: max_distance / 3; 0: no downsampling, for clouds that
  /// are already sparse), each coarser level three times the next finer one.
  static IcpConfig pyramid(double max_distance, int levels = 3, double finest_voxel = -1);
};

enum class IcpStatus { failed, converged, max_iterations, too_little_overlap };
/// "failed" | "converged" | "max iterations" | "too little overlap"
const char* to_string(IcpStatus s) noexcept;

struct IcpResult {
  IcpStatus status = IcpStatus::failed;
  bool converged = false;  ///< status == converged: the transform can be used
  /// The estimate reached (the initial guess when nothing ran). A caller keeps its own
  /// pose unless converged.
  Pose T_target_source = Pose::Identity();
  int iterations = 0;  ///< Gauss-Newton steps over all levels
  std::size_t source_points = 0, target_points = 0;  ///< at the finest level
  std::size_t inliers = 0;     ///< source points matched at the solution (finest level)
  double inlier_fraction = 0;  ///< inliers / source_points
  double rmse = 0;             ///< metres: point-to-plane RMS over the inliers
  /// Information (inverse covariance) of T_target_source in the tangent convention of
  /// this header: J^T W J / sigma^2 over the inliers at the solution, J the Jacobian of
  /// the point-to-plane residuals, W the kernel's weights, sigma = max(rmse,
  /// IcpConfig::information_sigma_floor). Zero unless converged.
  Matrix6d information = Matrix6d::Zero();
  double time_s = 0;
  std::string message;  ///< what happened, for people
};

/// A cloud made ready for ICP once: per level its downsampled points, PCA normals and
/// k-d tree, in the frame of `T_frame_cloud` applied to the cloud (identity: the cloud's
/// own frame; a scan's T_world_scan: a world-frame model). Use one as the target of
/// many align() calls (incremental registration), or as a source (its points only).
class PreparedCloud {
 public:
  PreparedCloud();  ///< empty: no levels
  /// Throws BadInput when `cloud` is empty or `config` is invalid. With `as_target`
  /// false only the downsampled points are kept (enough for a source: no normals, no trees).
  PreparedCloud(const PointCloud& cloud, const IcpConfig& config,
                const Pose& T_frame_cloud = Pose::Identity(), bool as_target = true);
  ~PreparedCloud();
  PreparedCloud(const PreparedCloud&);
  PreparedCloud& operator=(const PreparedCloud&);
  PreparedCloud(PreparedCloud&&) noexcept;
  PreparedCloud& operator=(PreparedCloud&&) noexcept;

  std::size_t levels() const noexcept;
  bool is_target() const noexcept;  ///< has normals and k-d trees
  std::size_t size(std::size_t level) const;  ///< points at a level
  double voxel_size(std::size_t level) const;
  /// The points of a level (with normals; a normal is NaN where PCA found no plane).
  PointCloud level_cloud(std::size_t level) const;
  BoundingBox bounds() const;  ///< of the finest level

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::shared_ptr<const Impl> impl_;
};

/// Registers `source` to `target` from the initial guess: finds T_target_source. The
/// clouds must have been prepared with the levels of `config` (BadInput otherwise).
IcpResult align(const PreparedCloud& target, const PreparedCloud& source,
                const Pose& T_target_source_init, const IcpConfig& config = {});
/// Convenience: prepares both clouds (the source without normals) and aligns.
IcpResult align(const PointCloud& target, const PointCloud& source,
                const Pose& T_target_source_init, const IcpConfig& config = {});

}  // namespace vantage::registration
