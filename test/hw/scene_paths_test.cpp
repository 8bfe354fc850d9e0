// Hostile files (issue 17, section 4): scene.json names meshes by path, and a scene from
// someone else must not make Vantage read outside the scene's folder (an absolute
// /dev/zero mesh hung the simulator). Paths resolve below the folder only; one that
// leaves it is bad input (exit 2) naming the key and saying so.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/hw/site_scene.hpp"

namespace vantage::hw {
namespace {

using vantage::test::TempDir;
using vantage::test::write_text;

const char* kTriangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
const std::string kSite = R"({"type": "FeatureCollection", "features": [
 {"type": "Feature", "id": "hall", "properties": {"kind": "building", "height": 12},
  "geometry": {"type": "Polygon", "coordinates": [[[10, -5], [20, -5], [20, 5], [10, 5], [10, -5]]]}}]})";

std::string scene_with_mesh(const std::string& file) {
  return R"({"meshes": [{"id": "m", "file": ")" + file + R"("}]})";
}

/// The message of the BadInput Error reading `path` gives, or "" when it reads.
std::string scene_error(const std::string& path) {
  try {
    read_scene_description(path);
    return "";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
    return e.what();
  }
}

TEST(ScenePaths, AMeshPathThatLeavesTheScenesFolderIsRejectedNamingTheKey) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "site" / "meshes");
  write_text(dir.file("outside.obj"), kTriangle);
  write_text(dir.file("site/meshes/inside.obj"), kTriangle);
  const std::string leaves = "meshes[0].file: the path '";
  const std::pair<std::string, std::string> cases[] = {
      {"/dev/zero", "'/dev/zero' leaves the scene's folder; a referenced file must lie below it (an absolute path)"},
      {dir.file("outside.obj"), "leaves the scene's folder; a referenced file must lie below it (an absolute path)"},
      {"../outside.obj", "'../outside.obj' leaves the scene's folder; a referenced file must lie below it"},
      {"meshes/../../outside.obj", "'meshes/../../outside.obj' leaves the scene's folder"},
      {"", "meshes[0].file: is empty"},
  };
  const std::string scene = dir.file("site/scene.json");
  for (const auto& [file, expected] : cases) {
    write_text(scene, scene_with_mesh(file));
    const std::string got = scene_error(scene);
    EXPECT_NE(got.find(expected), std::string::npos) << "file '" << file << "': " << got;
    EXPECT_NE(got.find("scene.json: "), std::string::npos) << got;
    if (!file.empty()) {
      EXPECT_NE(got.find(leaves), std::string::npos) << got;
    }
  }
  // Below the folder, with or without a `..` that stays inside, it reads.
  for (const std::string file : {"meshes/inside.obj", "meshes/../meshes/inside.obj", "./meshes/inside.obj"}) {
    write_text(scene, scene_with_mesh(file));
    EXPECT_EQ(scene_error(scene), "") << file;
  }
}

TEST(ScenePaths, ASymbolicLinkOutOfTheFolderAndADeviceAreRejected) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "site");
  write_text(dir.file("outside.obj"), kTriangle);
  std::filesystem::create_symlink(dir.path() / "outside.obj", dir.path() / "site" / "link.obj");
  std::filesystem::create_symlink("/dev/zero", dir.path() / "site" / "zero.obj");
  const std::string scene = dir.file("site/scene.json");
  for (const std::string link : {"link.obj", "zero.obj"}) {
    write_text(scene, scene_with_mesh(link));
    const std::string got = scene_error(scene);
    EXPECT_NE(got.find("meshes[0].file: the path '" + link + "' leaves the scene's folder"), std::string::npos) << got;
    EXPECT_NE(got.find("through a symbolic link"), std::string::npos) << got;
  }
  // A device below the folder (a link that stays in /dev is out of it anyway): the mesh
  // reader refuses anything but a regular file, so that nothing can make it read forever.
  std::vector<Eigen::Vector3f> v;
  std::vector<Eigen::Vector3i> t;
  try {
    read_mesh_file("/dev/zero", v, t);
    ADD_FAILURE() << "/dev/zero was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/zero: the mesh is not a regular file"), std::string::npos) << e.what();
  }
}

TEST(ScenePaths, TheSimulatorRejectsADevZeroMeshAtOnceWithExitTwo) {
  TempDir dir;
  write_text(dir.file("site.geojson"), kSite);
  write_text(dir.file("scene.json"), scene_with_mesh("/dev/zero"));
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = vantage::test::run_vantage("sim scene " + dir.path().string() + " -o " + dir.file("scene.ply"));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 20.0);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("scene.json: meshes[0].file: the path '/dev/zero' leaves the scene's folder"), std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("scene.ply")));
  const auto m = vantage::test::run_vantage("mission " + dir.path().string() + " -o " + dir.file("out"));
  EXPECT_EQ(m.exit_code, 2) << m.err;
  EXPECT_NE(m.err.find("meshes[0].file: the path '/dev/zero' leaves the scene's folder"), std::string::npos) << m.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("out")));
}

}  // namespace
}  // namespace vantage::hw
