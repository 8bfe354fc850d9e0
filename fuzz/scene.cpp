// Fuzz target: scene.json (hw/src/scene_description.cpp) with the OBJ and PLY meshes it
// references (hw/src/scene_io.cpp), built into the simulated scene
// (hw/src/site_scene.cpp) around one building.
//
// The input is the scene.json text, optionally followed by a line "%%MESH%%" and the
// bytes of a mesh, written beside scene.json as mesh.obj and as mesh.ply. Mesh entries
// naming any other file are skipped: the target reads only its own input (paths that
// leave the scene's folder are issue 17, section 4). Large generated counts are capped
// so that an execution stays within libFuzzer's timeout.
#include <algorithm>

#include "fuzz_support.hpp"
#include "vantage/hw/site_scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vantage;
  const std::string_view all = fuzz::text_of(data, size);
  constexpr std::string_view kSplit = "\n%%MESH%%\n";
  const std::size_t split = all.find(kSplit);
  const std::string_view json = all.substr(0, split);
  const std::string_view mesh = split == std::string_view::npos ? "" : all.substr(split + kSplit.size());
  const std::string scene_path = fuzz::write_input(json, "scene.json");
  const std::string obj = fuzz::write_input(mesh, "mesh.obj"), ply = fuzz::write_input(mesh, "mesh.ply");
  return fuzz::expect_bad_input_only([&] {
    hw::SceneDescription d = hw::read_scene_description(scene_path);
    std::erase_if(d.meshes, [&](const hw::MeshSpec& m) { return m.file != obj && m.file != ply; });
    const std::size_t objects = d.trees.size() + d.vehicles.size() + d.walls.size() + d.overhangs.size() +
                                d.access_points.size();
    if (objects > 64 || d.meshes.size() > 4) return;
    d.generate.trees = std::min(d.generate.trees, 8);
    d.generate.vehicles = std::min(d.generate.vehicles, 8);
    d.generate.walls = std::min(d.generate.walls, 8);
    SiteMap map;
    MapFeature b;
    b.kind = FeatureKind::building;
    b.id = "b";
    b.height = 10;
    b.polygon.outer = {{0, 0}, {20, 0}, {20, 10}, {0, 10}};
    map.features.push_back(b);
    MapFeature site;
    site.kind = FeatureKind::site;
    site.id = "site";
    site.polygon.outer = {{-50, -50}, {70, -50}, {70, 60}, {-50, 60}};
    map.features.push_back(site);
    hw::build_scene_mesh(map, d);
  });
}
