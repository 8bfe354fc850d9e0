// Facade patches: group a scene's wall triangles into planar facets, clip them against
// a patch grid on each facet's plane, and keep the part of each patch that an outside
// observer could see (facade_coverage.hpp gives the definitions and the reasons).
#include "facade_patches.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

namespace vantage::hw::detail {

namespace {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Box3 {
  Vec3 lo = Vec3::Constant(kInf), hi = Vec3::Constant(-kInf);
  void extend(const Vec3& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  Box3 grown(double r) const {
    Box3 g;
    g.lo = (lo.array() - r).matrix();
    g.hi = (hi.array() + r).matrix();
    return g;
  }
  bool intersects(const Box3& o) const {
    return (lo.array() <= o.hi.array()).all() && (o.lo.array() <= hi.array()).all();
  }
  bool contains(const Vec3& p) const { return (lo.array() <= p.array()).all() && (p.array() <= hi.array()).all(); }
};

// A closed scene object for the hidden-wall test: its box and its triangles.
struct Solid {
  std::uint32_t object = 0;
  Box3 box;
  std::vector<std::uint32_t> triangles;
};

// Coplanar wall triangles of one object; (U, V, n) is right-handed with U horizontal
// and V up the wall, so a triangle counter-clockwise seen from outside stays
// counter-clockwise in (u, v). Local coordinates start at the facet's lowest corner.
struct Facet {
  std::uint32_t object = 0;
  Vec3 normal_sum = Vec3::Zero();
  double offset_sum = 0, area = 0;
  Vec3 n = Vec3::UnitX(), U = Vec3::UnitY(), V = Vec3::UnitZ();
  double d = 0, u0 = 0, v0 = 0, u1 = 0, v1 = 0;  // local extent [0, u1] x [0, v1]
  Box3 box;
  std::vector<std::uint32_t> triangles;
  std::vector<std::uint32_t> solids;  // indices of solids near the facet
  Vec3 world(double u, double v) const { return d * n + (u0 + u) * U + (v0 + v) * V; }
};

// A convex polygon in facet coordinates: a triangle clipped by a cell (<= 7 corners).
struct Poly {
  std::array<Vec2, 10> p;
  int n = 0;
};

// Sutherland-Hodgman against one side of an axis-aligned line: keep sign*(x[axis]-b) >= 0.
Poly clip(const Poly& in, int axis, double b, double sign) {
  Poly out;
  for (int i = 0; i < in.n; ++i) {
    const Vec2& a = in.p[i];
    const Vec2& c = in.p[(i + 1) % in.n];
    const double da = sign * (a[axis] - b), dc = sign * (c[axis] - b);
    if (da >= 0) out.p[out.n++] = a;
    if ((da >= 0) != (dc >= 0)) out.p[out.n++] = a + (c - a) * (da / (da - dc));
  }
  return out;
}

struct Piece {
  std::int64_t i = 0, j = 0;  // cell
  Poly poly;
  double area = 0;
  Vec2 centroid = Vec2::Zero();
};

// Shoelace area and centroid.
void measure(Piece& piece) {
  double a2 = 0, cx = 0, cy = 0;
  const Poly& q = piece.poly;
  for (int k = 0; k < q.n; ++k) {
    const Vec2& a = q.p[k];
    const Vec2& b = q.p[(k + 1) % q.n];
    const double c = a.x() * b.y() - b.x() * a.y();
    a2 += c;
    cx += (a.x() + b.x()) * c;
    cy += (a.y() + b.y()) * c;
  }
  piece.area = std::abs(a2) / 2;
  piece.centroid = std::abs(a2) > 0 ? Vec2(cx / (3 * a2), cy / (3 * a2)) : q.p[0];
}

bool in_convex(const Poly& q, const Vec2& x) {
  bool pos = false, neg = false;
  for (int k = 0; k < q.n; ++k) {
    const Vec2 e = q.p[(k + 1) % q.n] - q.p[k], r = x - q.p[k];
    const double c = e.x() * r.y() - e.y() * r.x();
    if (c > 1e-12) pos = true;
    if (c < -1e-12) neg = true;
  }
  return !(pos && neg);
}

Vec3 vertex(const SceneMesh& m, int k) { return m.vertices[static_cast<std::size_t>(k)].cast<double>(); }

// Inside test by the parity of crossings of a ray in a fixed, generic direction (chosen
// off every axis and diagonal so that it does not run along the scene's edges).
bool inside(const SceneMesh& m, const Solid& s, const Vec3& q) {
  if (!s.box.contains(q)) return false;
  static const Vec3 dir = Vec3(0.2113, 0.3457, 0.9143).normalized();
  int crossings = 0;
  for (std::uint32_t t : s.triangles) {
    const Eigen::Vector3i& tri = m.triangles[t];
    const Vec3 a = vertex(m, tri[0]), e1 = vertex(m, tri[1]) - a, e2 = vertex(m, tri[2]) - a;
    const Vec3 pv = dir.cross(e2);
    const double det = e1.dot(pv);
    if (std::abs(det) < 1e-14) continue;
    const Vec3 tv = q - a;
    const double u = tv.dot(pv) / det;
    if (u < 0 || u > 1) continue;
    const Vec3 qv = tv.cross(e1);
    const double v = dir.dot(qv) / det;
    if (v < 0 || u + v > 1) continue;
    if (e2.dot(qv) / det > 0) ++crossings;
  }
  return crossings % 2 == 1;
}

std::vector<Solid> solids_of(const SceneMesh& m) {
  std::vector<Solid> solids(m.objects.size());
  for (std::size_t o = 0; o < solids.size(); ++o) solids[o].object = static_cast<std::uint32_t>(o);
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    Solid& s = solids[m.triangle_object[t]];
    s.triangles.push_back(static_cast<std::uint32_t>(t));
    for (int k = 0; k < 3; ++k) s.box.extend(vertex(m, m.triangles[t][k]));
  }
  // The ground is an open sheet (handled by ground_height) and imported meshes need not
  // be closed: neither can tell inside from outside by parity.
  std::erase_if(solids, [&](const Solid& s) {
    const std::string& kind = m.objects[s.object].kind;
    return s.triangles.empty() || kind == "ground" || kind == "mesh";
  });
  return solids;
}

std::vector<Facet> facets_of(const SceneMesh& m, const FacadeCoverageConfig& c) {
  std::vector<bool> facade(m.objects.size(), false);
  for (std::size_t o = 0; o < m.objects.size(); ++o) {
    facade[o] = std::find(c.kinds.begin(), c.kinds.end(), m.objects[o].kind) != c.kinds.end();
  }
  const double max_nz = std::sin(c.max_tilt);
  std::vector<Facet> facets;
  // Plane key: object, normal to 1e-3 and offset to 1 mm. The two triangles of a wall
  // quad agree far closer than that (float vertices), so they share one facet.
  std::map<std::tuple<std::uint32_t, long, long, long, long>, std::size_t> index;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const std::uint32_t obj = m.triangle_object[t];
    if (!facade[obj]) continue;
    const Eigen::Vector3i& tri = m.triangles[t];
    const Vec3 a = vertex(m, tri[0]), b = vertex(m, tri[1]), cc = vertex(m, tri[2]);
    Vec3 n = (b - a).cross(cc - a);
    const double area = n.norm() / 2;
    if (area < 1e-9) continue;
    n /= 2 * area;
    if (std::abs(n.z()) > max_nz) continue;  // roof, floor or a slope: not a wall
    const double d = n.dot((a + b + cc) / 3);
    const auto key = std::make_tuple(obj, std::lround(n.x() * 1e3), std::lround(n.y() * 1e3),
                                     std::lround(n.z() * 1e3), std::lround(d * 1e3));
    auto [it, fresh] = index.try_emplace(key, facets.size());
    if (fresh) {
      facets.emplace_back();
      facets.back().object = obj;
    }
    Facet& f = facets[it->second];
    f.triangles.push_back(static_cast<std::uint32_t>(t));
    f.normal_sum += area * n;
    f.offset_sum += area * d;
    f.area += area;
  }
  for (Facet& f : facets) {
    f.n = f.normal_sum.normalized();
    f.d = f.offset_sum / f.area;
    f.U = Vec3::UnitZ().cross(f.n).normalized();
    f.V = f.n.cross(f.U);
    f.u0 = f.v0 = kInf;
    f.u1 = f.v1 = -kInf;
    for (std::uint32_t t : f.triangles) {
      for (int k = 0; k < 3; ++k) {
        const Vec3 p = vertex(m, m.triangles[t][k]);
        f.u0 = std::min(f.u0, f.U.dot(p));
        f.v0 = std::min(f.v0, f.V.dot(p));
        f.u1 = std::max(f.u1, f.U.dot(p));
        f.v1 = std::max(f.v1, f.V.dot(p));
        f.box.extend(p);
      }
    }
    f.u1 -= f.u0;
    f.v1 -= f.v0;
  }
  return facets;
}

// The patches of one facet, cells row-major (v, then u); grid.cells (ni x nj) gets the
// index of each cell's patch within `out`.
void patches_of(const Scene& scene, const Facet& f, const std::vector<Solid>& solids,
                const FacadeCoverageConfig& c, const FacetGrid& grid, std::vector<FacadePatch>& out,
                std::vector<std::uint32_t>& cells) {
  const SceneMesh& m = scene.mesh();
  const double s = c.patch_size;
  std::vector<Piece> pieces;
  for (std::uint32_t t : f.triangles) {
    Poly tri;
    for (int k = 0; k < 3; ++k) {
      const Vec3 p = vertex(m, m.triangles[t][k]);
      tri.p[tri.n++] = Vec2(f.U.dot(p) - f.u0, f.V.dot(p) - f.v0);
    }
    Vec2 lo = tri.p[0].cwiseMin(tri.p[1]).cwiseMin(tri.p[2]);
    Vec2 hi = tri.p[0].cwiseMax(tri.p[1]).cwiseMax(tri.p[2]);
    const auto i0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor(lo.x() / s)));
    const auto i1 = std::min(grid.ni - 1, static_cast<std::int64_t>(std::floor(hi.x() / s)));
    const auto j0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor(lo.y() / s)));
    const auto j1 = std::min(grid.nj - 1, static_cast<std::int64_t>(std::floor(hi.y() / s)));
    for (std::int64_t j = j0; j <= j1; ++j) {
      const Poly row = clip(clip(tri, 1, j * s, 1), 1, (j + 1) * s, -1);
      if (row.n < 3) continue;
      for (std::int64_t i = i0; i <= i1; ++i) {
        Piece piece;
        piece.i = i;
        piece.j = j;
        piece.poly = clip(clip(row, 0, i * s, 1), 0, (i + 1) * s, -1);
        if (piece.poly.n < 3) continue;
        measure(piece);
        if (piece.area > 1e-10) pieces.push_back(piece);
      }
    }
  }
  std::stable_sort(pieces.begin(), pieces.end(),
                   [](const Piece& a, const Piece& b) { return std::tie(a.j, a.i) < std::tie(b.j, b.i); });

  const double amplitude = std::abs(m.terrain.amplitude);
  const int k = c.visibility_samples;
  std::vector<std::uint32_t> near;
  std::vector<Vec2> samples;
  for (std::size_t b = 0; b < pieces.size();) {
    std::size_t e = b;
    double area = 0;
    Vec2 centroid = Vec2::Zero(), lo = Vec2::Constant(kInf), hi = Vec2::Constant(-kInf);
    for (; e < pieces.size() && pieces[e].i == pieces[b].i && pieces[e].j == pieces[b].j; ++e) {
      area += pieces[e].area;
      centroid += pieces[e].area * pieces[e].centroid;
      for (int q = 0; q < pieces[e].poly.n; ++q) {
        lo = lo.cwiseMin(pieces[e].poly.p[q]);
        hi = hi.cwiseMax(pieces[e].poly.p[q]);
      }
    }
    centroid /= area;
    Box3 box;
    box.extend(f.world(lo.x(), lo.y()));
    box.extend(f.world(hi.x(), hi.y()));
    box.extend(f.world(lo.x(), hi.y()));
    box.extend(f.world(hi.x(), lo.y()));
    box = box.grown(c.visibility_offset + 1e-6);
    near.clear();
    for (std::uint32_t si : f.solids) {
      if (solids[si].object != f.object && solids[si].box.intersects(box)) near.push_back(si);
    }
    const bool ground = box.lo.z() <= amplitude + 1e-9;
    double visible = 1;
    Vec2 vis_centroid = centroid, vlo = lo, vhi = hi;
    if (ground || !near.empty()) {
      // Hidden-wall test on a k x k grid of the cell, samples outside the facet dropped.
      samples.clear();
      const double step = s / k;
      for (int jj = 0; jj < k; ++jj) {
        for (int ii = 0; ii < k; ++ii) {
          const Vec2 x(pieces[b].i * s + (ii + 0.5) * step, pieces[b].j * s + (jj + 0.5) * step);
          for (std::size_t q = b; q < e; ++q) {
            if (in_convex(pieces[q].poly, x)) {
              samples.push_back(x);
              break;
            }
          }
        }
      }
      const bool sliver = samples.empty();
      if (sliver) samples.push_back(centroid);
      std::size_t seen = 0;
      Vec2 sum = Vec2::Zero(), slo = Vec2::Constant(kInf), shi = Vec2::Constant(-kInf);
      for (const Vec2& x : samples) {
        const Vec3 q = f.world(x.x(), x.y()) + c.visibility_offset * f.n;
        bool hidden = ground && q.z() < scene.ground_height(q.x(), q.y());
        for (std::size_t n = 0; n < near.size() && !hidden; ++n) hidden = inside(m, solids[near[n]], q);
        if (hidden) continue;
        ++seen;
        sum += x;
        slo = slo.cwiseMin(x);
        shi = shi.cwiseMax(x);
      }
      visible = static_cast<double>(seen) / static_cast<double>(samples.size());
      if (seen > 0) {
        vis_centroid = sum / static_cast<double>(seen);
        if (!sliver && seen < samples.size()) {
          // The extent shrinks to the visible samples (half a sample step around them).
          vlo = lo.cwiseMax((slo.array() - step / 2).matrix());
          vhi = hi.cwiseMin((shi.array() + step / 2).matrix());
        }
      }
    }
    if (visible > 0) {
      FacadePatch p;
      const Vec2 mid = (vlo + vhi) / 2;
      p.origin = f.world(mid.x(), mid.y()).cast<float>();
      p.normal = f.n.cast<float>();
      p.u = f.U.cast<float>();
      p.half_u = static_cast<float>((vhi.x() - vlo.x()) / 2);
      p.half_v = static_cast<float>((vhi.y() - vlo.y()) / 2);
      p.centre = f.world(vis_centroid.x(), vis_centroid.y()).cast<float>();
      p.area = area * visible;
      p.object = f.object;
      cells[static_cast<std::size_t>(pieces[b].j * grid.ni + pieces[b].i)] = static_cast<std::uint32_t>(out.size());
      out.push_back(p);
    }
    b = e;
  }
}

}  // namespace

FacadeLayout build_facade_layout(const Scene& scene, const FacadeCoverageConfig& c) {
  const SceneMesh& m = scene.mesh();
  const std::vector<Solid> solids = solids_of(m);
  std::vector<Facet> facets = facets_of(m, c);
  FacadeLayout out;
  out.facets.resize(facets.size());
  std::size_t cells = 0;
  for (std::size_t i = 0; i < facets.size(); ++i) {
    Facet& f = facets[i];
    const Box3 reach = f.box.grown(c.visibility_offset + 1e-3);
    for (std::size_t k = 0; k < solids.size(); ++k) {
      if (solids[k].box.intersects(reach)) f.solids.push_back(static_cast<std::uint32_t>(k));
    }
    FacetGrid& g = out.facets[i];
    g = {f.n, f.U, f.V, f.d, f.u0, f.v0};
    g.ni = static_cast<std::int64_t>(std::floor(f.u1 / c.patch_size)) + 1;
    g.nj = static_cast<std::int64_t>(std::floor(f.v1 / c.patch_size)) + 1;
    g.first = cells;
    cells += static_cast<std::size_t>(g.ni * g.nj);
  }
  out.cells.assign(cells, FacadeLayout::kNoPatch);
  std::vector<std::vector<FacadePatch>> per(facets.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, facets.size(), 1),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i) {
                        const FacetGrid& g = out.facets[i];
                        std::vector<std::uint32_t> local(static_cast<std::size_t>(g.ni * g.nj),
                                                         FacadeLayout::kNoPatch);
                        patches_of(scene, facets[i], solids, c, g, per[i], local);
                        std::copy(local.begin(), local.end(), out.cells.begin() + static_cast<long>(g.first));
                      }
                    });
  std::size_t total = 0;
  for (std::size_t i = 0; i < facets.size(); ++i) {
    out.facets[i].first_patch = total;
    out.facets[i].patch_count = per[i].size();
    total += per[i].size();
  }
  out.patches.reserve(total);
  for (auto& p : per) out.patches.insert(out.patches.end(), p.begin(), p.end());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, facets.size(), 1),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i) {
                        const FacetGrid& g = out.facets[i];
                        for (std::size_t k = g.first; k < g.first + static_cast<std::size_t>(g.ni * g.nj); ++k) {
                          if (out.cells[k] != FacadeLayout::kNoPatch) {
                            out.cells[k] += static_cast<std::uint32_t>(g.first_patch);
                          }
                        }
                      }
                    });
  return out;
}

}  // namespace vantage::hw::detail
