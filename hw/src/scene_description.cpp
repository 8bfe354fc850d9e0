// scene.json parsing and site loading (site_scene.hpp).
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "vantage/engine/error.hpp"
#include "vantage/hw/site_scene.hpp"
#include "vantage/storage/json_limits.hpp"
#include "vantage/storage/site_map_io.hpp"

namespace vantage::hw {

namespace {

using nlohmann::json;
constexpr double kDeg = M_PI / 180;

struct Reader {
  std::string source;
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw bad_input(where + ": " + what, {.file = source});
  }
  double number(const json& j, const char* key, double fallback, const std::string& where,
                double lo = -1e300, double hi = 1e300) const {
    if (!j.contains(key)) return fallback;
    const json& v = j.at(key);
    if (!v.is_number()) fail(where, std::string("'") + key + "' must be a number");
    const double x = v.get<double>();
    if (!std::isfinite(x) || x < lo || x > hi) {
      std::ostringstream s;
      s << "'" << key << "' = " << x << " is out of range [" << lo << ", " << hi << "]";
      fail(where, s.str());
    }
    return x;
  }
  // A count or index: a whole number in [lo, hi]. static_cast<int>(number(...)) read
  // "trees": 2.7 as 2 and "edge": 1.5 as edge 1 (issue 17).
  std::int64_t integer(const json& j, const char* key, std::int64_t fallback, const std::string& where,
                       std::int64_t lo, std::int64_t hi) const {
    const double x = number(j, key, static_cast<double>(fallback), where, static_cast<double>(lo),
                            static_cast<double>(hi));
    if (x != std::floor(x)) {
      std::ostringstream s;
      s << "'" << key << "' = " << x << " is not a whole number";
      fail(where, s.str());
    }
    if (j.contains(key) && j.at(key).is_number_unsigned()) return static_cast<std::int64_t>(j.at(key).get<std::uint64_t>());
    if (j.contains(key) && j.at(key).is_number_integer()) return j.at(key).get<std::int64_t>();
    return static_cast<std::int64_t>(x);
  }
  std::vector<double> numbers(const json& j, const char* key, std::size_t n,
                              const std::string& where, bool required) const {
    if (!j.contains(key)) {
      if (required) fail(where, std::string("missing '") + key + "'");
      return {};
    }
    const json& v = j.at(key);
    if (!v.is_array() || v.size() != n) {
      fail(where, std::string("'") + key + "' must be an array of " + std::to_string(n) + " numbers");
    }
    std::vector<double> out;
    for (const json& e : v) {
      if (!e.is_number() || !std::isfinite(e.get<double>())) {
        fail(where, std::string("'") + key + "' holds a value that is not a finite number");
      }
      out.push_back(e.get<double>());
    }
    return out;
  }
  // Positions, metres in the map's local frame: bounded as map vertices are
  // (kMaxLocalCoordinate), for the grids built over the scene.
  std::vector<double> position(const json& j, const char* key, std::size_t n, const std::string& where,
                               bool required) const {
    auto v = numbers(j, key, n, where, required);
    for (double x : v)
      if (std::abs(x) > kMaxLocalCoordinate)
        fail(where, std::string("'") + key + "' holds " + std::to_string(x) +
                        ", beyond the bound of local coordinates (1e7 m)");
    return v;
  }
  Point2 point(const json& j, const char* key, const std::string& where) const {
    const auto v = position(j, key, 2, where, true);
    return {v[0], v[1]};
  }
  std::string id(const json& j, const std::string& fallback, const std::string& where) const {
    if (!j.contains("id")) return fallback;
    if (!j.at("id").is_string()) fail(where, "'id' must be a string");
    return j.at("id").get<std::string>();
  }
  const json& list(const json& root, const char* key) const {
    static const json empty = json::array();
    if (!root.contains(key)) return empty;
    if (!root.at(key).is_array()) fail(key, "must be an array");
    return root.at(key);
  }
};

std::string entry(const char* list, std::size_t i) {
  return std::string(list) + "[" + std::to_string(i) + "]";
}

/// A file that scene.json references, resolved below the scene's own folder `base`
/// (issue 17: a scene from someone else must not make Vantage read /dev/zero, which
/// hung it, or /etc/shadow). An absolute path, one whose `..` climbs out of the folder,
/// or one that reaches outside it through a symbolic link is bad input naming the key.
std::string file_below(const Reader& r, const std::filesystem::path& base, const std::string& name,
                       const std::string& key) {
  namespace fs = std::filesystem;
  const fs::path f(name);
  if (name.empty()) r.fail(key, "is empty");
  const std::string why = "the path '" + name + "' leaves the scene's folder; a referenced file must lie below it";
  if (f.is_absolute() || f.has_root_name() || f.has_root_directory()) r.fail(key, why + " (an absolute path)");
  const fs::path normal = f.lexically_normal();
  if (!normal.empty() && *normal.begin() == "..") r.fail(key, why);
  const fs::path full = base / f;
  std::error_code ec;
  if (fs::exists(full, ec)) {
    const fs::path real = fs::weakly_canonical(full, ec), folder = fs::weakly_canonical(base.empty() ? "." : base, ec);
    const fs::path rel = real.lexically_relative(folder);
    if (!ec && (rel.empty() || *rel.begin() == ".."))
      r.fail(key, why + " (through a symbolic link to " + real.string() + ")");
  }
  return full.string();
}

}  // namespace

SceneDescription parse_scene_description(const std::string& text, const std::string& source) {
  Reader r{source};
  check_json_depth(text, source);
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number like 1e99999
    throw bad_input(std::string("not valid JSON: ") + e.what(), {.file = source});
  }
  if (!root.is_object()) r.fail("scene", "the top level must be a JSON object");
  SceneDescription d;
  d.source_path = source;
  d.seed = static_cast<std::uint64_t>(r.integer(root, "seed", 1, "seed", 0, 1000000000000000000));
  if (auto h = r.numbers(root, "building_height", 2, "building_height", false); !h.empty()) {
    if (!(h[0] > 0 && h[1] >= h[0])) r.fail("building_height", "must be [min, max] with 0 < min <= max");
    d.min_height = h[0];
    d.max_height = h[1];
  }
  if (root.contains("ground")) {
    const json& g = root.at("ground");
    if (!g.is_object()) r.fail("ground", "must be an object");
    d.ground_amplitude = r.number(g, "amplitude", 0, "ground", 0, 10);
    d.ground_wavelength = r.number(g, "wavelength", 40, "ground", 1, 1e6);
  }
  if (root.contains("generate")) {
    const json& g = root.at("generate");
    if (!g.is_object()) r.fail("generate", "must be an object");
    d.generate.trees = static_cast<int>(r.integer(g, "trees", 0, "generate", 0, 100000));
    d.generate.vehicles = static_cast<int>(r.integer(g, "vehicles", 0, "generate", 0, 100000));
    d.generate.walls = static_cast<int>(r.integer(g, "walls", 0, "generate", 0, 100000));
    d.generate.overhang_fraction = r.number(g, "overhangs", 0, "generate", 0, 1);
  }
  const json& trees = r.list(root, "trees");
  for (std::size_t i = 0; i < trees.size(); ++i) {
    const std::string w = entry("trees", i);
    TreeSpec t;
    t.id = r.id(trees[i], "tree-" + std::to_string(i), w);
    t.at = r.point(trees[i], "at", w);
    t.trunk_radius = r.number(trees[i], "trunk_radius", t.trunk_radius, w, 0.01, 10);
    t.trunk_height = r.number(trees[i], "trunk_height", t.trunk_height, w, 0.1, 100);
    t.crown_radius = r.number(trees[i], "crown_radius", t.crown_radius, w, 0.1, 50);
    t.crown_height = r.number(trees[i], "crown_height", t.crown_height, w, 0.1, 100);
    d.trees.push_back(t);
  }
  const json& vehicles = r.list(root, "vehicles");
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    const std::string w = entry("vehicles", i);
    VehicleSpec v;
    v.id = r.id(vehicles[i], "vehicle-" + std::to_string(i), w);
    v.at = r.point(vehicles[i], "at", w);
    v.heading = r.number(vehicles[i], "heading", 0, w) * kDeg;
    if (auto s = r.numbers(vehicles[i], "size", 3, w, false); !s.empty()) {
      if (s[0] <= 0 || s[1] <= 0 || s[2] <= 0) r.fail(w, "'size' must be positive");
      v.size = {s[0], s[1], s[2]};
    }
    d.vehicles.push_back(v);
  }
  const json& walls = r.list(root, "walls");
  for (std::size_t i = 0; i < walls.size(); ++i) {
    const std::string w = entry("walls", i);
    WallSpec s;
    s.id = r.id(walls[i], "wall-" + std::to_string(i), w);
    s.from = r.point(walls[i], "from", w);
    s.to = r.point(walls[i], "to", w);
    if ((s.to - s.from).norm() < 0.01) r.fail(w, "'from' and 'to' are the same point");
    s.height = r.number(walls[i], "height", s.height, w, 0.05, 50);
    s.thickness = r.number(walls[i], "thickness", s.thickness, w, 0.01, 10);
    d.walls.push_back(s);
  }
  const json& overhangs = r.list(root, "overhangs");
  for (std::size_t i = 0; i < overhangs.size(); ++i) {
    const std::string w = entry("overhangs", i);
    const json& o = overhangs[i];
    OverhangSpec s;
    if (!o.contains("building") || !o.at("building").is_string()) r.fail(w, "missing 'building' (a feature id)");
    s.building = o.at("building").get<std::string>();
    s.edge = static_cast<int>(r.integer(o, "edge", -1, w, -1, 1000000));
    s.depth = r.number(o, "depth", s.depth, w, 0.1, 50);
    s.height = r.number(o, "height", s.height, w, 0.5, 200);
    s.thickness = r.number(o, "thickness", s.thickness, w, 0.05, 10);
    s.column_spacing = r.number(o, "column_spacing", 0, w, 0, 1000);
    d.overhangs.push_back(s);
  }
  const std::filesystem::path base = std::filesystem::path(source).parent_path();
  const json& meshes = r.list(root, "meshes");
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    const std::string w = entry("meshes", i);
    MeshSpec m;
    m.id = r.id(meshes[i], "mesh-" + std::to_string(i), w);
    if (!meshes[i].contains("file") || !meshes[i].at("file").is_string()) r.fail(w, "missing 'file'");
    m.file = file_below(r, base, meshes[i].at("file").get<std::string>(), w + ".file");
    if (auto o = r.position(meshes[i], "offset", 3, w, false); !o.empty()) m.offset = {o[0], o[1], o[2]};
    m.scale = r.number(meshes[i], "scale", 1, w, 1e-6, 1e6);
    m.heading = r.number(meshes[i], "heading", 0, w) * kDeg;
    d.meshes.push_back(m);
  }
  const json& aps = r.list(root, "access_points");
  for (std::size_t i = 0; i < aps.size(); ++i) {
    const std::string w = entry("access_points", i);
    AccessPoint a;
    a.id = r.id(aps[i], "ap-" + std::to_string(i), w);
    const auto p = r.position(aps[i], "at", 3, w, true);
    a.position = {p[0], p[1], p[2]};
    a.power_dbm = r.number(aps[i], "power", a.power_dbm, w, -100, 30);
    d.access_points.push_back(a);
  }
  return d;
}

SceneDescription read_scene_description(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw bad_input("cannot open the scene description", {.file = path});
  std::ostringstream s;
  s << in.rdbuf();
  return parse_scene_description(s.str(), path);
}

SiteInput load_site(const std::string& path) {
  namespace fs = std::filesystem;
  fs::path map_path = path, scene_path;
  if (fs::is_directory(path)) {
    map_path = fs::path(path) / "site.geojson";
    if (!fs::exists(map_path)) throw bad_input("the site folder has no site.geojson", {.file = path});
  } else if (!fs::exists(path)) {
    throw bad_input("no such site file or folder", {.file = path});
  }
  scene_path = map_path.parent_path() / "scene.json";
  SiteInput site;
  site.map = read_site_map(map_path.string());
  if (fs::exists(scene_path)) {
    site.scene = read_scene_description(scene_path.string());
  }
  return site;
}

}  // namespace vantage::hw
