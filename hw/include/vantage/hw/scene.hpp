#pragma once
// The simulated world: a triangle mesh in the world frame (the site map's local frame,
// z up, metres) where every triangle belongs to a SceneObject (a building, a tree, a
// parked vehicle, ...), and Scene, which ray-casts it with Intel Embree 3. Embree stays
// inside hw/src (pimpl); this header carries plain types only.
//
// Thread-safety: a Scene is immutable once built; intersect/occluded may be called
// from any number of threads at once.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "vantage/storage/site_map.hpp"

namespace vantage::hw {

/// What a surface is made of: its colour in the camera, its reflectivity in the
/// scanner, and whether the compass feels it (steel).
enum class Material : std::uint8_t { ground, facade, roof, concrete, bark, foliage, vehicle, mesh };
const char* to_string(Material m) noexcept;

struct SceneObject {
  std::string kind;     ///< "building", "tree", "vehicle", "wall", "overhang", "column", ...
  std::string id;       ///< map feature id or scene-description id
  bool mapped = false;  ///< true when the 2-D site map shows it (buildings, obstacles)
  Material material = Material::facade;
  /// "kind 'id'", how blockages and errors name the object.
  std::string label() const { return kind + " '" + id + "'"; }
};

/// Smooth uneven ground: z = amplitude * mean of four seeded plane waves of the given
/// wavelength (metres). amplitude 0 is flat ground at z = 0.
struct Terrain {
  double amplitude = 0, wavelength = 40;
  double phase[4] = {0, 0, 0, 0};
  double angle[4] = {0, 0.8, 1.6, 2.4};
  double height(double x, double y) const;
};

struct AccessPoint {
  std::string id;
  Eigen::Vector3d position{0, 0, 3};  ///< world, metres
  double power_dbm = -30;             ///< RSSI at 1 m
};

struct SceneMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;  ///< indices into vertices, counter-clockwise seen from outside
  std::vector<std::uint32_t> triangle_object;  ///< per triangle, index into objects
  std::vector<SceneObject> objects;
  Terrain terrain;
  std::vector<AccessPoint> access_points;

  std::uint32_t add_object(SceneObject object);
  std::uint32_t add_vertex(const Eigen::Vector3d& v);
  void add_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t object);
  std::size_t triangle_count() const noexcept { return triangles.size(); }
};

// Primitives, closed and outward-facing, appended to `mesh` as triangles of `object`.
/// Box of `size` (x length, y width, z height) centred at `center`, turned by
/// `heading` (radians) about z.
void add_box(SceneMesh& mesh, std::uint32_t object, const Eigen::Vector3d& center,
             const Eigen::Vector3d& size, double heading = 0);
/// Vertical cylinder from base (its bottom centre) up `height`, `segments` sides.
void add_cylinder(SceneMesh& mesh, std::uint32_t object, const Eigen::Vector3d& base,
                  double radius, double height, int segments = 16);
/// Ellipsoid (a tree crown) with the given semi-axes, a latitude-longitude mesh.
void add_ellipsoid(SceneMesh& mesh, std::uint32_t object, const Eigen::Vector3d& center,
                   const Eigen::Vector3d& radii, int segments = 12);
/// A polygon (with holes) extruded from z0 to z1: walls, a floor and a roof.
void add_prism(SceneMesh& mesh, std::uint32_t object, const Polygon2& polygon, double z0,
               double z1);
/// A square ground grid over [min, max] with `cell` metres per cell, following terrain.
void add_ground(SceneMesh& mesh, std::uint32_t object, const Point2& min, const Point2& max,
                double cell);
/// Triangulates a polygon (ear clipping; holes joined to the outer ring by bridges).
/// Returns index triples into the polygon's vertices: outer ring first, then holes.
std::vector<Eigen::Vector3i> triangulate(const Polygon2& polygon);

struct Ray {
  Eigen::Vector3f origin{0, 0, 0};
  Eigen::Vector3f direction{1, 0, 0};  ///< need not be unit; t is in its units
  float tnear = 0;
  float tfar = std::numeric_limits<float>::infinity();
};

struct Hit {
  float t = std::numeric_limits<float>::infinity();  ///< infinity: no hit
  Eigen::Vector3f normal{0, 0, 1};  ///< unit geometric normal, facing the ray's origin
  std::uint32_t triangle = 0, object = 0;
  bool hit() const noexcept { return t < std::numeric_limits<float>::infinity(); }
};

class Scene {
 public:
  /// Builds the Embree BVH (high quality). Runtime Error when Embree fails; BadInput
  /// when a triangle index is out of range.
  explicit Scene(SceneMesh mesh);
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  const SceneMesh& mesh() const noexcept;
  double ground_height(double x, double y) const { return mesh().terrain.height(x, y); }

  /// First hit along one ray (rtcIntersect1).
  Hit intersect(const Ray& ray) const;
  /// True when anything lies on the ray within [tnear, tfar] (rtcOccluded1).
  bool occluded(const Ray& ray) const;
  /// Up to 16 rays at once (rtcIntersect16, coherent); n in [0, 16].
  void intersect16(const Ray* rays, Hit* hits, int n) const;
  /// Every ray, in packets of 16, in parallel with tbb::parallel_for in the calling
  /// task arena (run it inside Engine::execute). Same result as intersect() per ray.
  void intersect_all(const std::vector<Ray>& rays, std::vector<Hit>& hits) const;
  /// Counts surfaces crossed between a and b (walls of buildings for WiFi), at most `cap`.
  int count_crossings(const Eigen::Vector3d& a, const Eigen::Vector3d& b, int cap = 16) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vantage::hw
