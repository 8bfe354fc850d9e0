// Mesh primitives of the simulated scene and polygon triangulation for roofs.
#include <cmath>

#include "vantage/hw/scene.hpp"

namespace vantage::hw {

std::uint32_t SceneMesh::add_object(SceneObject object) {
  objects.push_back(std::move(object));
  return static_cast<std::uint32_t>(objects.size() - 1);
}

std::uint32_t SceneMesh::add_vertex(const Eigen::Vector3d& v) {
  vertices.push_back(v.cast<float>());
  return static_cast<std::uint32_t>(vertices.size() - 1);
}

void SceneMesh::add_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c,
                             std::uint32_t object) {
  triangles.emplace_back(static_cast<int>(a), static_cast<int>(b), static_cast<int>(c));
  triangle_object.push_back(object);
}

void add_box(SceneMesh& mesh, std::uint32_t object, const Eigen::Vector3d& center,
             const Eigen::Vector3d& size, double heading) {
  const double c = std::cos(heading), s = std::sin(heading);
  std::uint32_t v[8];
  for (int i = 0; i < 8; ++i) {
    const double lx = ((i & 1) ? 0.5 : -0.5) * size.x();
    const double ly = ((i & 2) ? 0.5 : -0.5) * size.y();
    const double lz = ((i & 4) ? 0.5 : -0.5) * size.z();
    v[i] = mesh.add_vertex(center + Eigen::Vector3d(c * lx - s * ly, s * lx + c * ly, lz));
  }
  // Faces as quads of corner bits, counter-clockwise seen from outside.
  static const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                  {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    mesh.add_triangle(v[f[0]], v[f[1]], v[f[2]], object);
    mesh.add_triangle(v[f[0]], v[f[2]], v[f[3]], object);
  }
}

void add_cylinder(SceneMesh& mesh, std::uint32_t object, const Eigen::Vector3d& base,
                  double radius, double height, int segments) {
  const std::uint32_t bottom = mesh.add_vertex(base);
  const std::uint32_t top = mesh.add_vertex(base + Eigen::Vector3d(0, 0, height));
  std::vector<std::uint32_t> lo(segments), hi(segments);
  for (int i = 0; i < segments; ++i) {
    const double a = 2 * M_PI * i / segments;
    const Eigen::Vector3d p = base + Eigen::Vector3d(radius * std::cos(a), radius * std::sin(a), 0);
    lo[i] = mesh.add_vertex(p);
    hi[i] = mesh.add_vertex(p + Eigen::Vector3d(0, 0, height));
  }
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    mesh.add_triangle(lo[i], lo[j], hi[j], object);
    mesh.add_triangle(lo[i], hi[j], hi[i], object);
    mesh.add_triangle(top, hi[i], hi[j], object);
    mesh.add_triangle(bottom, lo[j], lo[i], object);
  }
}

void add_ellipsoid(SceneMesh& mesh, std::uint32_t object, const Eigen::Vector3d& center,
                   const Eigen::Vector3d& radii, int segments) {
  const int rings = std::max(2, segments / 2);
  const std::uint32_t south = mesh.add_vertex(center - Eigen::Vector3d(0, 0, radii.z()));
  const std::uint32_t north = mesh.add_vertex(center + Eigen::Vector3d(0, 0, radii.z()));
  std::vector<std::uint32_t> grid;  // (rings - 1) x segments, south to north
  for (int r = 1; r < rings; ++r) {
    const double lat = -M_PI / 2 + M_PI * r / rings;
    for (int i = 0; i < segments; ++i) {
      const double lon = 2 * M_PI * i / segments;
      grid.push_back(mesh.add_vertex(
          center + Eigen::Vector3d(radii.x() * std::cos(lat) * std::cos(lon),
                                   radii.y() * std::cos(lat) * std::sin(lon),
                                   radii.z() * std::sin(lat))));
    }
  }
  auto at = [&](int r, int i) { return grid[r * segments + (i % segments)]; };
  for (int i = 0; i < segments; ++i) {
    mesh.add_triangle(south, at(0, i + 1), at(0, i), object);
    mesh.add_triangle(north, at(rings - 2, i), at(rings - 2, i + 1), object);
    for (int r = 0; r + 1 < rings - 1; ++r) {
      mesh.add_triangle(at(r, i), at(r, i + 1), at(r + 1, i + 1), object);
      mesh.add_triangle(at(r, i), at(r + 1, i + 1), at(r + 1, i), object);
    }
  }
}

namespace {

double cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

bool segments_cross(const Point2& a, const Point2& b, const Point2& c, const Point2& d) {
  const double d1 = cross(c, d, a), d2 = cross(c, d, b), d3 = cross(a, b, c), d4 = cross(a, b, d);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

bool inside_triangle(const Point2& p, const Point2& a, const Point2& b, const Point2& c) {
  return cross(a, b, p) > 0 && cross(b, c, p) > 0 && cross(c, a, p) > 0;
}

}  // namespace

std::vector<Eigen::Vector3i> triangulate(const Polygon2& polygon) {
  std::vector<Point2> pts(polygon.outer.begin(), polygon.outer.end());
  std::vector<int> loop(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) loop[i] = static_cast<int>(i);
  // Join each hole to the loop by a bridge from its vertex of largest x to the
  // nearest loop vertex the bridge can reach without crossing any edge.
  std::vector<std::vector<int>> holes;
  for (const Ring2& h : polygon.holes) {
    std::vector<int> ids;
    for (const Point2& p : h) {
      ids.push_back(static_cast<int>(pts.size()));
      pts.push_back(p);
    }
    holes.push_back(ids);
  }
  auto blocked = [&](int a, int b) {
    auto test_ring = [&](const std::vector<int>& ring) {
      for (std::size_t i = 0; i < ring.size(); ++i) {
        if (segments_cross(pts[a], pts[b], pts[ring[i]], pts[ring[(i + 1) % ring.size()]])) return true;
      }
      return false;
    };
    if (test_ring(loop)) return true;
    for (const auto& h : holes) {
      if (test_ring(h)) return true;
    }
    return false;
  };
  for (const auto& hole : holes) {
    std::size_t hi = 0;
    for (std::size_t i = 1; i < hole.size(); ++i) {
      if (pts[hole[i]].x() > pts[hole[hi]].x()) hi = i;
    }
    std::size_t best = loop.size();
    double best_d = 1e300;
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const double d = (pts[loop[i]] - pts[hole[hi]]).squaredNorm();
      if (d < best_d && !blocked(hole[hi], loop[i])) {
        best = i;
        best_d = d;
      }
    }
    if (best == loop.size()) continue;  // no bridge (degenerate input): roof has the hole filled
    std::vector<int> splice;
    for (std::size_t k = 0; k <= hole.size(); ++k) splice.push_back(hole[(hi + k) % hole.size()]);
    splice.push_back(loop[best]);
    loop.insert(loop.begin() + static_cast<long>(best) + 1, splice.begin(), splice.end());
  }
  std::vector<Eigen::Vector3i> out;
  while (loop.size() >= 3) {
    const std::size_t n = loop.size();
    std::size_t ear = n, fallback = 0;
    double fallback_area = -1e300;
    for (std::size_t i = 0; i < n && ear == n; ++i) {
      const int a = loop[(i + n - 1) % n], b = loop[i], c = loop[(i + 1) % n];
      const double area2 = cross(pts[a], pts[b], pts[c]);
      if (area2 > fallback_area) {
        fallback_area = area2;
        fallback = i;
      }
      if (area2 <= 0) continue;
      bool empty = true;
      for (int v : loop) {
        if (pts[v] == pts[a] || pts[v] == pts[b] || pts[v] == pts[c]) continue;
        if (inside_triangle(pts[v], pts[a], pts[b], pts[c])) {
          empty = false;
          break;
        }
      }
      if (empty) ear = i;
    }
    if (ear == n) ear = fallback;  // numerically degenerate remainder: clip anyway
    const int a = loop[(ear + n - 1) % n], b = loop[ear], c = loop[(ear + 1) % n];
    if (cross(pts[a], pts[b], pts[c]) > 0) out.emplace_back(a, b, c);
    loop.erase(loop.begin() + static_cast<long>(ear));
  }
  return out;
}

void add_prism(SceneMesh& mesh, std::uint32_t object, const Polygon2& polygon, double z0,
               double z1) {
  auto walls = [&](const Ring2& ring) {
    for (std::size_t i = 0; i < ring.size(); ++i) {
      const Point2& p = ring[i];
      const Point2& q = ring[(i + 1) % ring.size()];
      const auto a = mesh.add_vertex({p.x(), p.y(), z0}), b = mesh.add_vertex({q.x(), q.y(), z0});
      const auto c = mesh.add_vertex({q.x(), q.y(), z1}), d = mesh.add_vertex({p.x(), p.y(), z1});
      mesh.add_triangle(a, b, c, object);
      mesh.add_triangle(a, c, d, object);
    }
  };
  walls(polygon.outer);
  for (const Ring2& h : polygon.holes) walls(h);
  std::vector<Point2> pts(polygon.outer.begin(), polygon.outer.end());
  for (const Ring2& h : polygon.holes) pts.insert(pts.end(), h.begin(), h.end());
  std::vector<std::uint32_t> lo, hi;
  for (const Point2& p : pts) {
    lo.push_back(mesh.add_vertex({p.x(), p.y(), z0}));
    hi.push_back(mesh.add_vertex({p.x(), p.y(), z1}));
  }
  for (const Eigen::Vector3i& t : triangulate(polygon)) {
    mesh.add_triangle(hi[t[0]], hi[t[1]], hi[t[2]], object);
    mesh.add_triangle(lo[t[0]], lo[t[2]], lo[t[1]], object);
  }
}

void add_ground(SceneMesh& mesh, std::uint32_t object, const Point2& min, const Point2& max,
                double cell) {
  const int nx = std::max(1, static_cast<int>(std::ceil((max.x() - min.x()) / cell)));
  const int ny = std::max(1, static_cast<int>(std::ceil((max.y() - min.y()) / cell)));
  const std::uint32_t first = static_cast<std::uint32_t>(mesh.vertices.size());
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const double x = min.x() + (max.x() - min.x()) * i / nx;
      const double y = min.y() + (max.y() - min.y()) * j / ny;
      mesh.add_vertex({x, y, mesh.terrain.height(x, y)});
    }
  }
  auto id = [&](int i, int j) { return first + static_cast<std::uint32_t>(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      mesh.add_triangle(id(i, j), id(i + 1, j), id(i + 1, j + 1), object);
      mesh.add_triangle(id(i, j), id(i + 1, j + 1), id(i, j + 1), object);
    }
  }
}

}  // namespace vantage::hw
