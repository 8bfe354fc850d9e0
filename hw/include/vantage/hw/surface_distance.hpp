#pragma once
// Ground truth for models: the distance from a point to the nearest true surface of the
// simulated scene, by an Embree 3 point query (rtcPointQuery) over the scene's
// triangles with an exact closest-point-on-triangle test (Ericson, "Real-Time Collision
// Detection", 2005, section 5.1.5). Tests and the mission's quality figures measure a
// mesh or a point cloud against it ("the mesh lies within 2 cm (mean) of the scene's
// true surfaces", issue 7).
//
// Thread-safety: a SurfaceDistance is immutable once built; every query may run from
// any number of threads at once.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "vantage/hw/scene.hpp"

namespace vantage::hw {

struct SurfacePoint {
  Eigen::Vector3d point{0, 0, 0};  ///< the closest point on the scene (world frame)
  double distance = std::numeric_limits<double>::infinity();  ///< metres; inf: none in range
  std::uint32_t triangle = 0;  ///< index into SceneMesh::triangles
  std::uint32_t object = 0;    ///< index into SceneMesh::objects
};

class SurfaceDistance {
 public:
  /// Builds a BVH over `scene`'s triangles (the scene's own BVH is for rays). `scene`
  /// must outlive this object. Runtime Error when Embree fails. Run it inside the
  /// engine's arena (Embree builds with TBB).
  explicit SurfaceDistance(const Scene& scene);
  ~SurfaceDistance();
  SurfaceDistance(const SurfaceDistance&) = delete;
  SurfaceDistance& operator=(const SurfaceDistance&) = delete;

  /// The closest surface point within max_distance of p (distance inf when none).
  SurfacePoint closest(const Eigen::Vector3d& p,
                       double max_distance = std::numeric_limits<double>::infinity()) const;
  double distance(const Eigen::Vector3d& p) const { return closest(p).distance; }
  /// Distances of many points, in parallel (tbb::parallel_for in the calling arena).
  std::vector<double> distances(const std::vector<Eigen::Vector3f>& points) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The point of triangle (a, b, c) closest to p (exact; a degenerate triangle counts as
/// its edges).
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// One-off distance to the nearest surface of `scene` (builds a BVH per call: use
/// SurfaceDistance for more than a few points).
double surface_distance(const Scene& scene, const Eigen::Vector3d& p);

/// Statistics of distances to the true surface, metres.
struct SurfaceError {
  std::size_t samples = 0;
  double mean = 0, rms = 0, p95 = 0, max = 0;
};

/// Over the given points (e.g. a mesh's vertices or a merged cloud), each counted once.
SurfaceError surface_error(const SurfaceDistance& truth, const std::vector<Eigen::Vector3f>& points);

/// Over a triangle mesh, area-weighted: every triangle's centroid counts with its area,
/// so dense and sparse parts of a mesh weigh as the surface they cover (mean, rms and
/// p95 are weighted; max is over the centroids).
SurfaceError mesh_surface_error(const SurfaceDistance& truth, const std::vector<Eigen::Vector3f>& vertices,
                                const std::vector<Eigen::Vector3i>& triangles);

}  // namespace vantage::hw
