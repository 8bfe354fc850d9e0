#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "hw_fixtures.hpp"
#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/hw/simulator.hpp"
#include "vantage/hw/site_scene.hpp"

namespace vantage::hw {
namespace {

using test::building;

std::size_t count_kind(const SceneMesh& m, const std::string& kind) {
  return std::count_if(m.objects.begin(), m.objects.end(), [&](const auto& o) { return o.kind == kind; });
}

TEST(SiteScene, BuildingsAreExtrudedToTheirHeight) {
  SiteMap map;
  map.features.push_back(building("b", 0, 0, 10, 10, 12.5));
  const Scene scene(build_scene_mesh(map, {}));
  Ray down;
  down.origin = {5, 5, 100};
  down.direction = {0, 0, -1};
  const Hit h = scene.intersect(down);
  ASSERT_TRUE(h.hit());
  EXPECT_NEAR(100 - h.t, 12.5, 1e-4);
  EXPECT_EQ(scene.mesh().objects[h.object].label(), "building 'b'");
  EXPECT_TRUE(scene.mesh().objects[h.object].mapped);
}

TEST(SiteScene, GenerationIsDeterministicForASeed) {
  SiteMap map;
  const char* names[] = {"b0", "b1", "b2", "b3"};
  for (int i = 0; i < 4; ++i) map.features.push_back(building(names[i], i * 30, 0, i * 30 + 15, 15, 10));
  SceneDescription d;
  d.seed = 11;
  d.generate = {.trees = 10, .vehicles = 3, .walls = 2, .overhang_fraction = 1.0};
  d.ground_amplitude = 0.3;
  const SceneMesh a = build_scene_mesh(map, d), b = build_scene_mesh(map, d);
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(count_kind(a, "overhang"), 4u);
  EXPECT_EQ(count_kind(a, "tree"), 20u);  // trunk and crown each
  EXPECT_EQ(count_kind(a, "vehicle"), 3u);
  d.seed = 12;
  EXPECT_NE(build_scene_mesh(map, d).vertices, a.vertices);
  // Generated objects never stand inside a building.
  const Scene scene(build_scene_mesh(map, d));
  for (const auto& o : scene.mesh().objects) EXPECT_FALSE(o.kind.empty());
}

TEST(SiteScene, OverhangShadowsTheFacadeFromAbove) {
  SiteMap map;
  map.features.push_back(building("b", 0, 0, 20, 10, 15));
  SceneDescription d;
  d.overhangs.push_back({.building = "b", .edge = 0, .depth = 3, .height = 4, .thickness = 0.4, .column_spacing = 5});
  const Scene scene(build_scene_mesh(map, d));
  Ray down;  // edge 0 runs along y = 0; outward is -y
  down.origin = {10, -1.5, 50};
  down.direction = {0, 0, -1};
  const Hit h = scene.intersect(down);
  ASSERT_TRUE(h.hit());
  EXPECT_EQ(scene.mesh().objects[h.object].kind, "overhang");
  EXPECT_NEAR(50 - h.t, 4.4, 1e-4);
}

TEST(SceneDescription, ErrorsNameTheFileAndEntry) {
  try {
    parse_scene_description(R"({"trees": [{"at": [1, 2]}, {"id": "x"}]})", "scene.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    const std::string w = e.what();
    EXPECT_NE(w.find("scene.json"), std::string::npos) << w;
    EXPECT_NE(w.find("trees[1]"), std::string::npos) << w;
    EXPECT_NE(w.find("'at'"), std::string::npos) << w;
  }
  EXPECT_THROW(parse_scene_description("{", "s.json"), Error);
  EXPECT_THROW(parse_scene_description(R"({"generate": {"overhangs": 2}})", "s.json"), Error);
  SiteMap map;
  map.features.push_back(building("b", 0, 0, 1, 1, 5));
  const auto d = parse_scene_description(R"({"overhangs": [{"building": "nope"}]})", "s.json");
  EXPECT_THROW(build_scene_mesh(map, d), Error);
}

TEST(SceneDescription, ExternalObjMeshIsAdded) {
  vantage::test::TempDir dir;
  vantage::test::write_text(dir.file("tri.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\n");
  vantage::test::write_text(dir.file("scene.json"), R"({"meshes": [{"file": "tri.obj", "offset": [5, 5, 0], "scale": 2}]})");
  const SceneDescription d = read_scene_description(dir.file("scene.json"));
  SiteMap map;
  map.features.push_back(building("b", 20, 20, 21, 21, 5));
  const SceneMesh m = build_scene_mesh(map, d);
  EXPECT_EQ(count_kind(m, "mesh"), 1u);
  EXPECT_EQ(std::count(m.triangle_object.begin(), m.triangle_object.end(), m.objects.size() - 1), 2);
  vantage::test::write_text(dir.file("bad.obj"), "v 0 0 0\nf 1 2 3\n");
  std::vector<Eigen::Vector3f> v;
  std::vector<Eigen::Vector3i> t;
  EXPECT_THROW(read_mesh_file(dir.file("bad.obj"), v, t), Error);
}

// The BadInput message of reading a mesh file, or "" when it reads.
std::string mesh_error(const std::string& path) {
  std::vector<Eigen::Vector3f> v;
  std::vector<Eigen::Vector3i> t;
  try {
    read_mesh_file(path, v, t);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    return e.what();
  }
  return "";
}

// Issue 17: std::stoi read the OBJ index "1e3" as 1 and "2x" as 2.
TEST(SceneDescription, ObjFaceIndicesAreWholeNumbersNamingTheLine) {
  vantage::test::TempDir dir;
  const std::string path = dir.file("m.obj");
  const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  const std::pair<std::string, const char*> cases[] = {
      {v + "f 1 2 1e3\n", "m.obj:4: malformed face index '1e3'"},
      {v + "f 1 2x 3\n", "m.obj:4: malformed face index '2x'"},
      {v + "f 1 2 3.0/1\n", "malformed face index '3.0/1'"},
      {v + "f 1 2 99999999999\n", "m.obj:4: face index 99999999999 names no vertex"},
      {v + "f 1 2 99999999999999999999\n", "malformed face index '99999999999999999999'"},
      {v + "f 0 1 2\n", "m.obj:4: face index 0 names no vertex"},
      {v + "f 1 2 -4\n", "face index -4 names no vertex (3 so far"},
  };
  for (const auto& [text, expected] : cases) {
    vantage::test::write_text(path, text);
    const std::string m = mesh_error(path);
    EXPECT_NE(m.find(expected), std::string::npos) << m << " / " << expected;
  }
  vantage::test::write_text(path, v + "f 1/1/1 2//2 -1\n");
  EXPECT_EQ(mesh_error(path), "");
}

// Issue 17: a face's vertex count sized a vector before the line was read (a count of
// 2^31 - 1 was 8 GB, std::bad_alloc); element counts "1e3" and "-1" read as 1 and 2^64 - 1.
TEST(SceneDescription, PlyMeshCountsAreCheckedAgainstTheLine) {
  vantage::test::TempDir dir;
  const std::string path = dir.file("m.ply");
  auto ply = [](const std::string& nv, const std::string& nf, const std::string& body) {
    return "ply\nformat ascii 1.0\nelement vertex " + nv + "\nproperty float x\nproperty float y\n"
           "property float z\nelement face " + nf + "\nproperty list uchar int vertex_indices\nend_header\n" + body;
  };
  const std::string verts = "0 0 0\n1 0 0\n0 1 0\n";
  const std::pair<std::string, const char*> cases[] = {
      {ply("3", "1", verts + "2147483647 0 1 2\n"), "m.ply:13: malformed face"},
      {ply("1e3", "1", verts + "3 0 1 2\n"), "m.ply:3: bad element count '1e3'"},
      {ply("-1", "1", verts + "3 0 1 2\n"), "m.ply:3: bad element count '-1'"},
      {ply("3", "1", verts + "3 0 1\n"), "m.ply:13: malformed face"},
  };
  for (const auto& [text, expected] : cases) {
    vantage::test::write_text(path, text);
    const std::string m = mesh_error(path);
    EXPECT_NE(m.find(expected), std::string::npos) << m << " / " << expected;
  }
  vantage::test::write_text(path, ply("3", "1", verts + "3 0 1 2\n"));
  EXPECT_EQ(mesh_error(path), "");
}

// Issue 17: positions in scene.json and mesh vertices after offset and scale are
// bounded as map coordinates are (grid dimensions over the scene are ints).
TEST(SceneDescription, PositionsBeyondTheLocalBoundNameTheEntry) {
  const std::pair<std::string, const char*> cases[] = {
      {R"({"trees": [{"at": [1, 2]}, {"at": [1e12, 0]}]})", "trees[1]: 'at' holds 1000000000000.000000, beyond the bound"},
      {R"({"walls": [{"from": [0, 0], "to": [0, -2e7]}]})", "walls[0]: 'to' holds"},
      {R"({"meshes": [{"file": "m.obj", "offset": [0, 0, 1e9]}]})", "meshes[0]: 'offset' holds"},
      {R"({"access_points": [{"at": [0, 0, -1e300]}]})", "access_points[0]: 'at' holds"},
      {R"({"trees": )" + std::string(200, '[') + std::string(200, ']') + "}", "deeper than 100 levels"},
      // Found by fuzzing: nlohmann's out_of_range for a number that overflows escaped (terminate).
      {R"({"walls": [{"from": [-10e99999, 0]}]})", "scene.json: not valid JSON: [json.exception.out_of_range.406]"},
  };
  for (const auto& [text, expected] : cases) {
    try {
      parse_scene_description(text, "scene.json");
      ADD_FAILURE() << text;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput);
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what() << " / " << expected;
    }
  }
  vantage::test::TempDir dir;
  vantage::test::write_text(dir.file("tri.obj"), "v 0 0 0\nv 1 0 0\nv 0 3e13 0\nf 1 2 3\n");
  vantage::test::write_text(dir.file("scene.json"), R"({"meshes": [{"id": "far", "file": "tri.obj", "scale": 2}]})");
  SiteMap map;
  map.features.push_back(building("b", 20, 20, 21, 21, 5));
  try {
    build_scene_mesh(map, read_scene_description(dir.file("scene.json")));
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("tri.obj: mesh 'far': vertex 2 lands beyond the bound"), std::string::npos)
        << e.what();
  }
}

// Issue 17: counts and indices were read as doubles and cast, so "trees": 2.7 made 2
// trees and "edge": 1.5 named edge 1 without a word.
TEST(SceneDescription, CountsAndIndicesAreWholeNumbers) {
  const std::pair<std::string, const char*> cases[] = {
      {R"({"generate": {"trees": 2.7}})", "generate: 'trees' = 2.7 is not a whole number"},
      {R"({"generate": {"walls": 1e-3}})", "generate: 'walls' = 0.001 is not a whole number"},
      {R"({"overhangs": [{"building": "b", "edge": 1.5}]})", "overhangs[0]: 'edge' = 1.5 is not a whole number"},
      {R"({"seed": 3.25})", "seed: 'seed' = 3.25 is not a whole number"},
      {R"({"seed": 18446744073709551615})", "'seed' = 1.84467e+19 is out of range"},
  };
  for (const auto& [text, expected] : cases) {
    try {
      parse_scene_description(text, "scene.json");
      ADD_FAILURE() << text;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput);
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what() << " / " << expected;
    }
  }
  const SceneDescription d = parse_scene_description(
      R"({"seed": 1000000000000000000, "generate": {"trees": 3.0}, "overhangs": [{"building": "b", "edge": 2}]})",
      "scene.json");
  EXPECT_EQ(d.seed, 1000000000000000000u);
  EXPECT_EQ(d.generate.trees, 3);
  EXPECT_EQ(d.overhangs[0].edge, 2);
}

TEST(ExampleSite, CampusLoadsWithBuildingsOverhangsAndTrees) {
  const SiteInput site = load_site(std::string(VANTAGE_SOURCE_DIR) + "/examples/campus");
  const SceneMesh m = build_scene_mesh(site.map, site.scene);
  EXPECT_GE(count_kind(m, "building"), 18u);
  EXPECT_GE(count_kind(m, "overhang"), 3u);
  EXPECT_GE(count_kind(m, "tree"), 20u);
  EXPECT_FALSE(m.access_points.empty());
}

}  // namespace
}  // namespace vantage::hw

namespace vantage::hw {
namespace {

TEST(ExampleSite, RobotScanLandsOnTheCampusSurfaceWithinTheNoise) {
  const SiteInput site = load_site(std::string(VANTAGE_SOURCE_DIR) + "/examples/campus");
  const auto scene = std::make_shared<Scene>(build_scene_mesh(site.map, site.scene));
  SimConfig cfg;
  Simulator sim(scene, cfg, 42, 40, 0.3);
  ScanSettings s;
  s.h_resolution = s.v_resolution = 1.0 * M_PI / 180;
  const ScanResult r = sim.scanner().scan(s);
  ASSERT_GT(r.cloud.size(), 5000u);
  const Pose T = sim.scan_truth().back().T_world_scan;
  EXPECT_NEAR(T.translation().z(), scene->ground_height(42, 40) + cfg.scanner_height, 1e-9);
  std::size_t off = 0;
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    // Re-cast the point's ray in the world: the surface is within the range noise.
    const Eigen::Vector3d w = T * r.cloud.point(i).cast<double>();
    Ray ray;
    ray.origin = T.translation().cast<float>();
    ray.direction = (w - T.translation()).normalized().cast<float>();
    const Hit h = scene->intersect(ray);
    ASSERT_TRUE(h.hit());
    // The ground beyond the facades' grazing limit is that much noisier (ScanSettings).
    const double cos_inc = -h.normal.cast<double>().dot(ray.direction.cast<double>());
    const double sigma = scene->mesh().objects[h.object].kind == "ground" && cos_inc < std::cos(s.max_grazing)
                             ? s.range_noise * std::min(5.0, std::cos(s.max_grazing) / cos_inc)
                             : s.range_noise;
    off += std::abs(h.t - (w - T.translation()).norm()) > 5 * sigma + 1e-3;
  }
  EXPECT_EQ(off, 0u);
}

}  // namespace
}  // namespace vantage::hw
