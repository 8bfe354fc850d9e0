#pragma once
// Surface coverage against the simulator's ground truth (issue 9, "Quality of the
// result"): the share of the scene's true building-facade area that lies within
// `tolerance` (5 cm) of an acquired point.
//
// What counts as facade: every triangle of a scene object whose kind is in
// FacadeCoverageConfig::kinds ("building": the site map's extruded footprints,
// the walls of closed courtyards included, though a ground robot cannot enter them)
// whose outward normal is within `max_tilt` (10 deg) of horizontal. Roofs, floors and
// the ground are not facade (their normals are vertical); nor are overhangs, columns,
// trees, vehicles or low walls (other kinds).
//
// Patches. Read literally, "every facade point within 5 cm of an acquired point" does
// not measure what was seen: at the seed's 0.2 deg scanner step the samples lie 10-20 cm
// apart on a wall 30-50 m away, so 5 cm discs around them cover only about 25-70 % of a wall
// seen head-on, and the figure would measure the scanner's step, not the views.
// So the facade is cut into small patches, as surface-coverage measures for view
// planning do (Scott, Roth and Rivest, "View planning for automated three-dimensional
// object reconstruction and inspection", ACM Computing Surveys 35(1), 2003: the surface
// is discretised into patches and a patch counts as measured when a sample lands on it). Coplanar wall triangles of one object
// form a facet; the facet's plane carries a grid of `patch_size` x `patch_size` cells
// (u horizontal along the wall, v up the wall, anchored at the facet's lowest, leftmost
// corner) and a patch is a cell's intersection with the facet (exact polygon clipping;
// the two triangles of a wall quad share their cells). A patch is covered once an
// acquired point lies within `tolerance` of its plane and inside its rectangle widened
// by `tolerance` on every side. Points are world-frame, as registered: the measure then
// also penalises registration error, as a real model would suffer it. At an outside
// corner the points of one wall within `tolerance` of the edge also cover the edge
// column of the other wall (they are within 5 cm of it): from one side a box scores
// 25 % plus that column (26.25 % for a 10 m box).
//
// Visible area only. Wall that no outside observer could see is not facade: the
// footings below the (undulating) ground, the part of a wall pressed against an adjacent
// building, the strip behind an overhang slab. Each patch is sampled on a
// visibility_samples^2 grid; a sample offset `visibility_offset` outwards along the
// normal that is under Scene::ground_height or inside any closed scene object other
// than the wall's own (parity of crossings of that object's triangles; the ground and
// imported "mesh" objects, which need not be closed, are never solids) is hidden. A
// patch keeps its clipped area times its visible share, its extent shrinks to its
// visible samples, and a patch with nothing visible is dropped.
//
// Index: a 1 m spatial hash of facets, then arithmetic on the facet's patch grid; about
// 20 ms of CPU per 435k-point scan and 0.5 s to build for the quad's 37,000 m^2
// (bench/README.md, "Facade coverage").
//
// Thread-safety: construction and add() run tbb::parallel_for in the calling task
// arena (run them inside Engine::execute); results are identical at any thread count.
// One thread at a time may call add(); const members may be called concurrently when no
// add() runs.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vantage/hw/scene.hpp"
#include "vantage/storage/point_cloud.hpp"
#include "vantage/storage/pose.hpp"

namespace vantage::hw {

struct FacadeCoverageConfig {
  double patch_size = 0.25;  ///< metres, edge of a patch along and up the wall
  double tolerance = 0.05;   ///< metres, how far a point may lie from a patch
  /// Radians: a triangle is a wall when its normal is within this of horizontal (10 deg).
  double max_tilt = 0.17453292519943295;
  double visibility_offset = 0.05;  ///< metres outwards for the hidden-wall test
  int visibility_samples = 4;       ///< per patch edge: 4 x 4 samples per patch
  std::vector<std::string> kinds{"building"};  ///< SceneObject::kind values that have facades
  /// BadInput naming the field: patch_size in [0.01, 10] m, tolerance in [0, patch_size],
  /// max_tilt in [0, 45 deg], visibility_offset in [0, 1] m, visibility_samples in
  /// [1, 16], kinds not empty.
  void validate() const;
};

/// One patch of true facade. Its rectangle is origin + s u + t v with |s| <= half_u,
/// |t| <= half_v, v = normal x u (up the wall); floats, world frame, metres.
struct FacadePatch {
  Eigen::Vector3f origin{0, 0, 0};  ///< centre of the rectangle (on the wall's plane)
  Eigen::Vector3f normal{1, 0, 0};  ///< unit, outwards
  Eigen::Vector3f u{0, 1, 0};       ///< unit, horizontal, in the plane
  float half_u = 0, half_v = 0;     ///< metres
  Eigen::Vector3f centre{0, 0, 0};  ///< centroid of the visible part (for figures)
  double area = 0;                  ///< visible area, m^2
  std::uint32_t object = 0;         ///< index into SceneMesh::objects
  Eigen::Vector3f v() const { return normal.cross(u); }
};

/// Coverage of one facade object (a building).
struct BuildingCoverage {
  std::uint32_t object = 0;  ///< index into SceneMesh::objects
  std::string id;            ///< SceneObject::id (the map feature id)
  double facade_area = 0, covered_area = 0;  ///< m^2
  std::size_t patches = 0, covered_patches = 0;
  double covered_fraction() const { return facade_area > 0 ? covered_area / facade_area : 0; }
};

/// What one add() changed.
struct CoverageUpdate {
  std::size_t points = 0;            ///< points looked at
  std::size_t points_on_facade = 0;  ///< points that lie on some patch
  std::size_t newly_covered = 0;     ///< patches covered for the first time
  double newly_covered_area = 0;     ///< m^2
};

class FacadeCoverage {
 public:
  /// Cuts the scene's facades into patches and indexes them (a spatial hash). BadInput
  /// from config.validate(); a scene without facades gives facade_area() == 0.
  explicit FacadeCoverage(const Scene& scene, FacadeCoverageConfig config = {});
  ~FacadeCoverage();
  FacadeCoverage(FacadeCoverage&&) noexcept;
  FacadeCoverage& operator=(FacadeCoverage&&) noexcept;

  /// Marks the patches these points cover; points are in the world frame. Non-finite
  /// points are ignored. Adding the same points again changes nothing.
  CoverageUpdate add(const PointCloud& points_world);
  /// The same for points in another frame: p_world = T_world_points * p.
  CoverageUpdate add(const PointCloud& points, const Pose& T_world_points);
  /// Forgets every covered patch.
  void reset();

  double facade_area() const noexcept;   ///< m^2 of visible true facade
  double covered_area() const noexcept;  ///< m^2 covered so far
  double covered_fraction() const noexcept;  ///< covered / facade, 0 without facade
  std::size_t patch_count() const noexcept;
  std::size_t covered_patch_count() const noexcept;
  const std::vector<FacadePatch>& patches() const noexcept;
  bool covered(std::size_t patch) const;
  /// One entry per facade object with patches, in scene object order.
  std::vector<BuildingCoverage> by_building() const;
  /// Centres of the patches not yet covered, world frame, with their normals (write it
  /// with write_points for a figure or a debugging session).
  PointCloud uncovered_centres() const;
  const FacadeCoverageConfig& config() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vantage::hw
