#pragma once
// Volumetric merge of registered scans (seed, end of section 6: "merging techniques such
// as Curless and Levoy's VripPack system"): a truncated signed-distance field after
// B. Curless and M. Levoy, "A Volumetric Method for Building Complex Models from Range
// Images" (SIGGRAPH 1996), and the mesh of its zero set.
//
// Each measured point p seen from the scanner at o updates the voxels its ray crosses
// within +-T (T = truncation * voxel_size) of p: a voxel with centre c gets a signed
// distance d (positive in front of the surface, in the free space the scanner saw) and a
// weight w, merged by Curless & Levoy's cumulative weighted average (their eq. 3-4):
//   D <- (W D + w d) / (W + w),   W <- W + w.
// C&L measure d along the line of sight to the range surface they triangulate from the
// range image. Points carry no triangulation, so with a normal n at p the range surface
// is p's tangent plane and d = (c - p).n (the distance to it; the same zero crossing, and
// unbiased for voxels beside the ray, which matters where rays are sparse, e.g. at the
// edge of a scan's coverage); without one (or with plane_distance off) d is the
// distance to p along the ray, |p - o| - (c - o).u with u the unit ray.
// The weight is the product of
//  - view angle: |cos| between the ray and the surface normal (C&L section 3: samples
//    seen at grazing angles are less reliable), the normals given with the points or
//    estimated by a plane fit over their neighbours (estimate_normals); where no plane
//    fits, unknown_normal_weight (silhouettes seen edge-on would otherwise write their
//    behind-the-surface band, at full weight, into the free space beside the object);
//  - range: 1 / (1 + (r / range_reference)^2), the noise model of a scanner with a range
//    noise sigma_r and an angular (beam footprint) noise sigma_a: the variance of a
//    sample grows as sigma_r^2 + (r sigma_a)^2, so with range_reference = sigma_r /
//    sigma_a its inverse variance, normalised to 1 at short range, is this weight
//    (10 m: 1 cm range noise, 1 mrad footprint);
//  - drop-off behind the surface (C&L section 3, VripPack's ramp): full weight down to
//    d = -1 voxel, then linearly to zero at d = -T, so that the back of a thin band
//    does not pull the surface of something seen from the other side.
//
// Volume: two OpenVDB FloatGrids (distance, metres; weight) behind a pimpl; a voxel is
// observed when its weight is > 0. Voxel (i, j, k) is centred at (index + 0.5) *
// voxel_size (world frame), as in VoxelGrid.
//
// Parallel and deterministic: one call's samples are summed per voxel in fixed point
// (64-bit integers: w in units of 2^-24, w d / T in units of 2^-24) by every worker
// separately, the sums are added together (integer addition: exact and
// order-independent), and each voxel is then updated once with the whole sum. So the
// result is bit-identical at any thread count and equal to integrate_serial. It runs in
// the caller's task arena (the engine's cpu arena in a job). Integrating a scan in
// chunks (or batches, TsdfConfig::batch), or scans one by one, equals integrating them
// together up to float rounding of the stored average (the running average is
// associative in exact arithmetic), as long as each chunk's normals come out the same.
//
// Incremental: integrate() adds to the existing volume (the mission integrates each
// new scan); extract_mesh() may be called at any time.
//
// Memory: the volume keeps its per-thread integration sums between calls (about 16
// bytes per voxel of the largest batch's band; a scan is often integrated chunk by
// chunk, and fresh memory for every chunk would cost a page fault per 4 KB).
//
// Thread-safety: const methods may run concurrently; integrate() must not run
// alongside any other call on the same volume.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vantage/mapping/mesh.hpp"
#include "vantage/mapping/voxel_grid.hpp"
#include "vantage/storage/point_cloud.hpp"

namespace vantage::mapping {

struct TsdfConfig {
  double voxel_size = 0.05;     ///< metres
  double truncation = 4;        ///< voxels: the band +-truncation * voxel_size around each point
  double range_reference = 10;  ///< metres: range weight 1/(1 + (r/range_reference)^2); 0 = none
  bool angle_weight = true;     ///< weight by |cos(ray, normal)|
  /// View-angle weight of a point whose normal is unknown (no plane fits its neighbours:
  /// isolated points, silhouettes and thin structures seen edge-on), as if grazing.
  double unknown_normal_weight = 0.1;
  bool dropoff = true;          ///< weight ramps to zero behind the surface (see above)
  bool plane_distance = true;   ///< d to the tangent plane when a normal is known (see above)
  double normal_cell = 2;       ///< voxels: cell of the normal estimation (fit over 3x3x3 cells)
  double min_range = 0;         ///< metres: nearer points are skipped
  double max_range = 0;         ///< metres: farther points are skipped; 0 = unlimited
  std::size_t grain = 1024;     ///< points per parallel task
  /// Points whose sums are collected before they are applied (bounds the memory of one
  /// call: about 16 bytes per voxel of a batch's band); the result depends on it only
  /// through float rounding, never on the thread count.
  std::size_t batch = std::size_t{1} << 18;
  /// Names the bad field; throws a BadInput Error.
  void validate() const;
  double truncation_distance() const noexcept { return truncation * voxel_size; }
};

struct TsdfStats {
  std::uint64_t points = 0;          ///< points integrated
  std::uint64_t skipped = 0;         ///< non-finite, or outside [min_range, max_range]
  std::uint64_t updated_voxels = 0;  ///< voxel updates (distinct voxels per batch, summed)
};

struct TsdfVoxel {
  float distance = 0;  ///< metres, in [-T, T]; positive in front of the surface
  float weight = 0;    ///< accumulated weight; 0 = never observed
};

/// Meshing (OpenVDB's volumeToMesh on the zero level of the distance field).
struct MeshConfig {
  /// A voxel whose accumulated weight is below this counts as unseen (Curless & Levoy's
  /// "carving" of low-confidence regions): no surface is made in a cell unless its 8
  /// corner voxels all reach it. One sample of weight 1 (short range, seen head on) is
  /// 1; a voxel of a surface 10 m away seen at 45 degrees gains about 0.35 per ray.
  double min_weight = 0.05;
  double adaptivity = 0;  ///< volumeToMesh's adaptivity, 0 (uniform) to 1 (fewest polygons)
  /// Passes of gap filling before meshing: an unseen voxel midway between two seen ones
  /// (of the 13 opposite pairs around it) takes their mean, so that rays sparser than
  /// the voxels (far from the scanner) still make a closed surface. Exact for planar
  /// surfaces; never extends the seen region outwards. 0 = none.
  int fill_passes = 1;
  /// Names the bad field; throws a BadInput Error.
  void validate() const;
};

class TsdfVolume {
 public:
  /// Validates config (BadInput naming the field).
  explicit TsdfVolume(const TsdfConfig& config = {});
  ~TsdfVolume();
  TsdfVolume(TsdfVolume&&) noexcept;
  TsdfVolume& operator=(TsdfVolume&&) noexcept;
  TsdfVolume(const TsdfVolume& other);
  TsdfVolume& operator=(const TsdfVolume& other);

  const TsdfConfig& config() const noexcept { return config_; }
  double voxel_size() const noexcept { return config_.voxel_size; }
  Index3 index_of(const Eigen::Vector3d& world) const;
  Eigen::Vector3d center_of(const Index3& ijk) const;

  /// Integrates one scan (or a chunk of one): `points` in the world frame, `origin` the
  /// scanner's position in the world frame. Normals (world frame) are used when the
  /// cloud has them, else estimated (estimate_normals). `cancelled` (optional) is
  /// polled between tasks; when it returns true a Cancelled Error is thrown and the
  /// volume holds the batches (TsdfConfig::batch) applied before, whole; with a cloud of
  /// at most one batch it is unchanged. Parallel (TBB, caller's arena), deterministic.
  TsdfStats integrate(const PointCloud& points, const Eigen::Vector3d& origin,
                      const std::function<bool()>& cancelled = {});
  /// The serial reference: the same result, bit for bit, on the calling thread only.
  TsdfStats integrate_serial(const PointCloud& points, const Eigen::Vector3d& origin);

  TsdfVoxel voxel(const Index3& ijk) const;
  /// Observed voxels (weight > 0).
  std::uint64_t voxel_count() const;
  /// Calls fn for every observed voxel, in the tree's order.
  void for_each(const std::function<void(const Index3&, const TsdfVoxel&)>& fn) const;
  /// Same voxel size and truncation, and bit-identical voxels.
  bool operator==(const TsdfVolume& other) const;

  /// The zero isosurface where it is observed with enough weight (MeshConfig); quads
  /// split into triangles along their shorter diagonal. Parallel, deterministic.
  Mesh extract_mesh(const MeshConfig& config = {}) const;

  struct Impl;
  Impl& impl() noexcept { return *impl_; }
  const Impl& impl() const noexcept { return *impl_; }

 private:
  TsdfConfig config_;
  std::unique_ptr<Impl> impl_;
};

/// Unit normals of `points` by a least-squares plane fit (the smallest eigenvector of
/// the covariance) over the points in the 3x3x3 cells of edge `cell` metres around each
/// point's cell, turned to face `origin` (the scanner). Zero where the neighbourhood has
/// fewer than 5 points or is not planar (a line, a blob). Parallel, deterministic.
std::vector<Eigen::Vector3f> estimate_normals(const PointCloud& points, const Eigen::Vector3d& origin,
                                              double cell);

/// The merged point cloud of the model: one point per occupied voxel of `voxel_size`,
/// the centroid of the points added in it. Incremental; the result does not depend on
/// the order of the add() calls except through float rounding. Not thread-safe.
class VoxelDownsampler {
 public:
  /// BadInput unless 0 < voxel_size < inf.
  explicit VoxelDownsampler(double voxel_size);
  ~VoxelDownsampler();
  VoxelDownsampler(VoxelDownsampler&&) noexcept;
  VoxelDownsampler& operator=(VoxelDownsampler&&) noexcept;

  /// Adds the finite points of `points` (xyz only).
  void add(const PointCloud& points);
  /// Occupied voxels (points cloud() will return).
  std::size_t size() const noexcept;
  /// Centroids, sorted by voxel index (z, then y, then x).
  PointCloud cloud() const;

 private:
  struct Impl;
  double voxel_size_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vantage::mapping
