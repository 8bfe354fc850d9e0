#pragma once
// Building the simulated scene from a site: the 2-D map's buildings and obstacles
// extruded to their height (a seeded random height when the map has none), plus what
// the map does not show, read from a scene description (scene.json) or generated with
// its seed: overhangs and porticoes, trees, low walls, parked vehicles, uneven ground,
// external OBJ/PLY meshes, and WiFi access points on the buildings.
//
// scene.json (every member optional; lengths in metres, angles in degrees):
//   { "seed": 7, "building_height": [6, 24],  "ground": {"amplitude": 0.3, "wavelength": 40},
//     "generate": {"trees": 30, "vehicles": 6, "walls": 4, "overhangs": 0.5},
//     "trees":    [{"id": "oak", "at": [x, y], "trunk_radius": 0.3, "trunk_height": 3,
//                   "crown_radius": 2.5, "crown_height": 3}],
//     "vehicles": [{"id": "van", "at": [x, y], "heading": 30, "size": [4.5, 1.8, 1.5]}],
//     "walls":    [{"id": "w1", "from": [x, y], "to": [x, y], "height": 1, "thickness": 0.3}],
//     "overhangs":[{"building": "b3", "edge": 0, "depth": 3, "height": 4, "thickness": 0.4,
//                   "column_spacing": 4}],
//     "meshes":   [{"id": "statue", "file": "statue.obj", "offset": [x, y, z], "scale": 1,
//                   "heading": 0}],
//     "access_points": [{"id": "ap-lib", "at": [x, y, z], "power": -30}] }
// "overhangs" in "generate" is the fraction of buildings that get one (on their
// longest edge); an overhang with column_spacing > 0 is a portico whose columns stand
// on the ground and block the robot. Without "access_points" every building gets one
// at 3 m on its longest facade. Relative mesh paths are relative to the JSON file.
#include <cstdint>
#include <string>
#include <vector>

#include "vantage/hw/scene.hpp"
#include "vantage/storage/site_map.hpp"

namespace vantage::hw {

struct TreeSpec {
  std::string id;
  Point2 at{0, 0};
  double trunk_radius = 0.3, trunk_height = 3, crown_radius = 2.5, crown_height = 3;
};
struct VehicleSpec {
  std::string id;
  Point2 at{0, 0};
  double heading = 0;  ///< radians
  Eigen::Vector3d size{4.5, 1.8, 1.5};
};
struct WallSpec {
  std::string id;
  Point2 from{0, 0}, to{1, 0};
  double height = 1.0, thickness = 0.3;
};
struct OverhangSpec {
  std::string building;  ///< map feature id
  int edge = -1;         ///< edge index of the outer ring; -1 = the longest edge
  double depth = 3, height = 4, thickness = 0.4;
  double column_spacing = 0;  ///< > 0: a portico with columns (radius 0.25 m)
};
struct MeshSpec {
  std::string id, file;
  Eigen::Vector3d offset{0, 0, 0};
  double scale = 1, heading = 0;
};
struct GenerateSpec {
  int trees = 0, vehicles = 0, walls = 0;
  double overhang_fraction = 0;
};

struct SceneDescription {
  std::uint64_t seed = 1;
  double min_height = 6, max_height = 24;  ///< random building height range
  double ground_amplitude = 0, ground_wavelength = 40;
  GenerateSpec generate;
  std::vector<TreeSpec> trees;
  std::vector<VehicleSpec> vehicles;
  std::vector<WallSpec> walls;
  std::vector<OverhangSpec> overhangs;
  std::vector<MeshSpec> meshes;
  std::vector<AccessPoint> access_points;
  std::string source_path;  ///< the JSON file, for errors and relative mesh paths
};

/// Parses scene.json; BadInput naming the file, the member and the entry index.
SceneDescription read_scene_description(const std::string& path);
SceneDescription parse_scene_description(const std::string& text, const std::string& source);

/// A site as the simulator loads it: `path` is a folder holding site.geojson (and
/// optionally scene.json) or a GeoJSON file (scene.json beside it is used if present).
struct SiteInput {
  SiteMap map;
  SceneDescription scene;
};
SiteInput load_site(const std::string& path);

/// The building or obstacle whose footprint contains p (outer ring, holes ignored), or null.
const MapFeature* obstacle_at(const SiteMap& map, const Point2& p);

/// Everything of the scene as triangles, deterministic for map + description.
SceneMesh build_scene_mesh(const SiteMap& map, const SceneDescription& scene);

/// Reads a triangle mesh (Wavefront OBJ `v`/`f` lines, or ascii PLY with vertex and
/// face elements) as vertices + triangles; BadInput naming the file and line.
void read_mesh_file(const std::string& path, std::vector<Eigen::Vector3f>& vertices,
                    std::vector<Eigen::Vector3i>& triangles);

/// Writes the scene as a binary PLY (vertex x y z, face with vertex_indices and an
/// `object` index), atomically.
void write_scene_ply(const std::string& path, const SceneMesh& mesh);

}  // namespace vantage::hw
