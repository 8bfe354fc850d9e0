// build_scene_mesh: the site map extruded, plus the scene description's extras.
#include <algorithm>
#include <cmath>
#include <random>

#include "vantage/engine/error.hpp"
#include "vantage/hw/site_scene.hpp"
#include "vantage/storage/polygon2.hpp"
#include "vantage/storage/site_map_io.hpp"

namespace vantage::hw {

namespace {

struct Placer {
  const SiteMap& map;
  Point2 lo, hi;
  std::vector<Point2> taken;
  std::mt19937_64& rng;

  bool free(const Point2& p, double clearance) const {
    for (const MapFeature* f : map.obstacles()) {
      if (in_ring(f->polygon.outer, p) || ring_distance(f->polygon.outer, p) < clearance) return false;
    }
    for (const MapFeature* f : map.of_kind(FeatureKind::site)) {
      if (!f->generated && !in_ring(f->polygon.outer, p)) return false;
    }
    for (const Point2& q : taken) {
      if ((q - p).norm() < clearance + 1.0) return false;
    }
    return true;
  }
  // A seeded free spot, or false after enough tries (a crowded site).
  bool sample(double clearance, Point2& out) {
    std::uniform_real_distribution<double> ux(lo.x(), hi.x()), uy(lo.y(), hi.y());
    for (int i = 0; i < 200; ++i) {
      const Point2 p(ux(rng), uy(rng));
      if (free(p, clearance)) {
        out = p;
        taken.push_back(p);
        return true;
      }
    }
    return false;
  }
};

int longest_edge(const Ring2& ring) {
  int best = 0;
  double len = -1;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const double l = (ring[(i + 1) % ring.size()] - ring[i]).norm();
    if (l > len) {
      len = l;
      best = static_cast<int>(i);
    }
  }
  return best;
}

std::string feature_name(const MapFeature& f) {
  return f.id.empty() ? "feature-" + std::to_string(f.source_index) : f.id;
}

/// The map's buildings and obstacles extruded, each to its height or a seeded one (a
/// block dissolved from several footprints: the block to its lowest part, each taller
/// part on top). Returns the buildings with the height their walls reach everywhere.
std::vector<std::pair<const MapFeature*, double>> add_footprints(SceneMesh& mesh, const SiteMap& map,
                                                                 const SceneDescription& d, double base,
                                                                 std::mt19937_64& rng) {
  std::vector<std::pair<const MapFeature*, double>> buildings;
  std::uniform_real_distribution<double> uh(d.min_height, d.max_height);
  for (const MapFeature* f : map.obstacles()) {
    const bool building = f->kind == FeatureKind::building;
    auto height_of = [&](const std::optional<double>& h) { return h ? *h : building ? uh(rng) : 2.0; };
    const auto obj = mesh.add_object({to_string(f->kind), feature_name(*f), true, Material::facade});
    if (f->parts.empty()) {
      const double h = height_of(f->height);
      add_prism(mesh, obj, f->polygon, base, h);
      if (building) buildings.emplace_back(f, h);
      continue;
    }
    // A block dissolved from several footprints (dissolve_footprints): the block up to its
    // lowest part, each taller part on top of it to its own height, so that the scene's
    // footprint is the block the planner sees and no two walls coincide.
    std::vector<double> heights;
    for (const FootprintPart& part : f->parts) heights.push_back(height_of(part.height));
    const double low = *std::min_element(heights.begin(), heights.end());
    add_prism(mesh, obj, f->polygon, base, low);
    for (std::size_t k = 0; k < f->parts.size(); ++k) {
      if (heights[k] <= low + 1e-6) continue;
      const FootprintPart& part = f->parts[k];
      add_prism(mesh, mesh.add_object({to_string(f->kind), part.id.empty() ? feature_name(*f) : part.id, true,
                                       Material::facade}),
                part.polygon, low, heights[k]);
    }
    if (building) buildings.emplace_back(f, low);
  }
  return buildings;
}

}  // namespace

const MapFeature* obstacle_at(const SiteMap& map, const Point2& p) {
  for (const MapFeature* f : map.obstacles()) {
    if (in_ring(f->polygon.outer, p)) return f;
  }
  return nullptr;
}

SceneMesh build_scene_mesh(const SiteMap& map, const SceneDescription& d) {
  SceneMesh mesh;
  std::mt19937_64 rng(d.seed);
  std::uniform_real_distribution<double> u01(0, 1);
  mesh.terrain.amplitude = d.ground_amplitude;
  mesh.terrain.wavelength = d.ground_wavelength;
  for (double& p : mesh.terrain.phase) p = 2 * M_PI * u01(rng);
  const double base = -d.ground_amplitude - 0.5;  // footings reach below the ground

  Point2 lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const MapFeature& f : map.features) {
    for (const Point2& p : f.polygon.outer) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  if (lo.x() > hi.x()) throw bad_input("the site map has no features", {.file = map.source_path});
  const Point2 margin(40, 40);
  const double extent = std::max(hi.x() - lo.x(), hi.y() - lo.y()) + 80;
  add_ground(mesh, mesh.add_object({"ground", "ground", true, Material::ground}), lo - margin,
             hi + margin, std::max(2.0, extent / 200));

  const std::vector<std::pair<const MapFeature*, double>> buildings = add_footprints(mesh, map, d, base, rng);

  // Overhangs: a slab out from one facade, optionally on columns (a portico).
  std::vector<OverhangSpec> overhangs = d.overhangs;
  for (const auto& [f, h] : buildings) {
    if (u01(rng) >= d.generate.overhang_fraction) continue;
    OverhangSpec o;
    o.building = feature_name(*f);
    o.depth = 2 + 2 * u01(rng);
    o.height = 3.5 + 1.5 * u01(rng);
    o.column_spacing = u01(rng) < 0.5 ? 4.0 : 0.0;
    overhangs.push_back(o);
  }
  for (std::size_t i = 0; i < overhangs.size(); ++i) {
    const OverhangSpec& o = overhangs[i];
    const MapFeature* f = nullptr;
    double bh = 0;
    for (const auto& [g, h] : buildings) {
      if (feature_name(*g) == o.building) {
        f = g;
        bh = h;
      }
    }
    if (!f) {
      throw bad_input("overhangs[" + std::to_string(i) + "]: no building with id '" + o.building + "'",
                      {.file = d.source_path});
    }
    const Ring2& ring = f->polygon.outer;
    if (o.edge >= static_cast<int>(ring.size())) {
      throw bad_input("overhangs[" + std::to_string(i) + "]: building '" + o.building + "' has only " +
                          std::to_string(ring.size()) + " edges", {.file = d.source_path});
    }
    const int e = o.edge < 0 ? longest_edge(ring) : o.edge;
    const Point2 a = ring[e], b = ring[(e + 1) % ring.size()];
    const Point2 dir = (b - a).normalized(), out(dir.y(), -dir.x());  // outward of a CCW ring
    const double len = (b - a).norm() * 0.9;
    const double z = std::min(o.height, bh - o.thickness);
    const Point2 c = (a + b) / 2 + out * (o.depth / 2 - 0.1);
    const auto obj = mesh.add_object({"overhang", o.building + "-overhang", false, Material::concrete});
    add_box(mesh, obj, {c.x(), c.y(), z + o.thickness / 2}, {len, o.depth + 0.2, o.thickness},
            std::atan2(dir.y(), dir.x()));
    if (o.column_spacing > 0) {
      const int n = static_cast<int>(len / o.column_spacing) + 1;
      const auto col = mesh.add_object({"column", o.building + "-portico", false, Material::concrete});
      for (int k = 0; k < n; ++k) {
        const double s = n == 1 ? 0.5 : static_cast<double>(k) / (n - 1);
        const Point2 p = (a + b) / 2 + dir * (s - 0.5) * (len - 0.5) + out * (o.depth - 0.4);
        add_cylinder(mesh, col, {p.x(), p.y(), base}, 0.25, z - base, 12);
      }
    }
  }

  Placer placer{map, lo, hi, {}, rng};
  std::vector<TreeSpec> trees = d.trees;
  for (int i = 0; i < d.generate.trees; ++i) {
    TreeSpec t;
    if (!placer.sample(3.5, t.at)) break;
    t.id = "gen-tree-" + std::to_string(i);
    t.trunk_radius = 0.2 + 0.2 * u01(rng);
    t.trunk_height = 2 + 2 * u01(rng);
    t.crown_radius = 1.5 + 2 * u01(rng);
    t.crown_height = 2.5 + 3 * u01(rng);
    trees.push_back(t);
  }
  for (const TreeSpec& t : trees) {
    const double g = mesh.terrain.height(t.at.x(), t.at.y());
    add_cylinder(mesh, mesh.add_object({"tree", t.id, false, Material::bark}), {t.at.x(), t.at.y(), g - 0.3},
                 t.trunk_radius, t.trunk_height + 0.6, 10);
    add_ellipsoid(mesh, mesh.add_object({"tree", t.id, false, Material::foliage}),
                  {t.at.x(), t.at.y(), g + t.trunk_height + t.crown_height / 2 - 0.3},
                  {t.crown_radius, t.crown_radius, t.crown_height / 2}, 12);
  }
  std::vector<VehicleSpec> vehicles = d.vehicles;
  for (int i = 0; i < d.generate.vehicles; ++i) {
    VehicleSpec v;
    if (!placer.sample(3.0, v.at)) break;
    v.id = "gen-vehicle-" + std::to_string(i);
    v.heading = 2 * M_PI * u01(rng);
    vehicles.push_back(v);
  }
  for (const VehicleSpec& v : vehicles) {
    const double g = mesh.terrain.height(v.at.x(), v.at.y());
    add_box(mesh, mesh.add_object({"vehicle", v.id, false, Material::vehicle}),
            {v.at.x(), v.at.y(), g + v.size.z() / 2 - 0.1}, v.size + Eigen::Vector3d(0, 0, 0.2), v.heading);
  }
  std::vector<WallSpec> walls = d.walls;
  for (int i = 0; i < d.generate.walls; ++i) {
    WallSpec w;
    if (!placer.sample(5.0, w.from)) break;
    const double a = 2 * M_PI * u01(rng);
    w.to = w.from + (3 + 3 * u01(rng)) * Point2(std::cos(a), std::sin(a));
    w.id = "gen-wall-" + std::to_string(i);
    w.height = 0.6 + 0.6 * u01(rng);
    if (!placer.free(w.to, 1.0)) continue;
    walls.push_back(w);
  }
  for (const WallSpec& w : walls) {
    const Point2 c = (w.from + w.to) / 2, dir = w.to - w.from;
    const double g = mesh.terrain.height(c.x(), c.y());
    add_box(mesh, mesh.add_object({"wall", w.id, false, Material::concrete}),
            {c.x(), c.y(), (g + w.height + base) / 2}, {dir.norm(), w.thickness, g + w.height - base},
            std::atan2(dir.y(), dir.x()));
  }
  for (const MeshSpec& m : d.meshes) {
    std::vector<Eigen::Vector3f> vs;
    std::vector<Eigen::Vector3i> ts;
    read_mesh_file(m.file, vs, ts);
    const auto obj = mesh.add_object({"mesh", m.id, false, Material::mesh});
    const std::uint32_t first = static_cast<std::uint32_t>(mesh.vertices.size());
    const double c = std::cos(m.heading), s = std::sin(m.heading);
    for (const Eigen::Vector3f& v : vs) {
      const Eigen::Vector3d p = v.cast<double>() * m.scale;
      const Eigen::Vector3d at = m.offset + Eigen::Vector3d(c * p.x() - s * p.y(), s * p.x() + c * p.y(), p.z());
      if (!at.allFinite() || at.cwiseAbs().maxCoeff() > kMaxLocalCoordinate)
        throw bad_input("mesh '" + m.id + "': vertex " + std::to_string(&v - vs.data()) +
                            " lands beyond the bound of local coordinates (1e7 m) or is not finite",
                        {.file = m.file});
      mesh.add_vertex(at);
    }
    for (const Eigen::Vector3i& t : ts) {
      mesh.add_triangle(first + t[0], first + t[1], first + t[2], obj);
    }
  }

  mesh.access_points = d.access_points;
  if (d.access_points.empty()) {
    for (const auto& [f, h] : buildings) {
      const Ring2& ring = f->polygon.outer;
      const int e = longest_edge(ring);
      const Point2 a = ring[e], b = ring[(e + 1) % ring.size()];
      const Point2 dir = (b - a).normalized();
      const Point2 p = (a + b) / 2 + Point2(dir.y(), -dir.x()) * 0.3;
      mesh.access_points.push_back({"ap-" + feature_name(*f), {p.x(), p.y(), std::min(3.0, h - 0.5)},
                                    -30 - 5 * u01(rng)});
    }
  }
  return mesh;
}

}  // namespace vantage::hw
