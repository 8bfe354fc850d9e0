// SurfaceDistance (surface_distance.hpp): closest points on the scene by an Embree 3
// point query. Embree finds the triangles whose bounds reach the query sphere; the
// callback computes the exact closest point on each (Ericson 2005, 5.1.5) and shrinks
// the sphere to the best distance so far.
#include "vantage/hw/surface_distance.hpp"

#include <Eigen/Geometry>
#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "vantage/engine/error.hpp"

namespace vantage::hw {

// Ericson's region test over the Voronoi regions of the vertices, edges and face.
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = va + vb + vc;
  if (!(denom > 0)) {  // a degenerate (zero-area) triangle: the nearest of its edges
    Eigen::Vector3d best = a;
    for (const auto& [s, e] : {std::pair{a, b}, std::pair{b, c}, std::pair{a, c}}) {
      const Eigen::Vector3d d = e - s;
      const double l2 = d.squaredNorm();
      const Eigen::Vector3d q = l2 > 0 ? Eigen::Vector3d(s + std::clamp((p - s).dot(d) / l2, 0.0, 1.0) * d) : s;
      if ((q - p).squaredNorm() < (best - p).squaredNorm()) best = q;
    }
    return best;
  }
  return a + ab * (vb / denom) + ac * (vc / denom);
}

namespace {

struct Query {
  const SceneMesh* mesh = nullptr;
  Eigen::Vector3d p{0, 0, 0};
  SurfacePoint best;
  bool found = false;
};

bool on_primitive(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<Query*>(args->userPtr);
  const Eigen::Vector3i& t = q->mesh->triangles[args->primID];
  const auto& v = q->mesh->vertices;
  const Eigen::Vector3d c = closest_point_on_triangle(q->p, v[static_cast<std::size_t>(t[0])].cast<double>(),
                                                v[static_cast<std::size_t>(t[1])].cast<double>(),
                                                v[static_cast<std::size_t>(t[2])].cast<double>());
  const double d = (c - q->p).norm();
  if (!(d < q->best.distance)) return false;
  q->found = true;
  q->best.distance = d;
  q->best.point = c;
  q->best.triangle = args->primID;
  q->best.object = q->mesh->triangle_object[args->primID];
  // Shrink the search to the best distance, rounded up so float rounding never culls
  // an equally near triangle.
  args->query->radius = std::min(args->query->radius, std::nextafter(static_cast<float>(d), HUGE_VALF));
  return true;
}

}  // namespace

struct SurfaceDistance::Impl {
  const SceneMesh* mesh = nullptr;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

SurfaceDistance::SurfaceDistance(const Scene& scene) : impl_(std::make_unique<Impl>()) {
  const SceneMesh& m = scene.mesh();
  impl_->mesh = &m;
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw runtime_failure("embree: cannot create a device");
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_MEDIUM);
  if (!m.triangles.empty()) {
    // Copied into Embree's own buffers: shared ones would need padding past the end
    // (Embree reads the last vertex with a 16-byte load).
    RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), m.vertices.size()));
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(unsigned), m.triangles.size()));
    if (!vb || !ib) {
      rtcReleaseGeometry(geom);
      throw runtime_failure("embree: cannot allocate the point-query buffers");
    }
    for (std::size_t i = 0; i < m.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) vb[3 * i + k] = m.vertices[i][k];
    for (std::size_t i = 0; i < m.triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) ib[3 * i + k] = static_cast<unsigned>(m.triangles[i][k]);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(impl_->scene, geom);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(impl_->scene);
  if (rtcGetDeviceError(impl_->device) != RTC_ERROR_NONE)
    throw runtime_failure("embree: building the point-query BVH failed");
}

SurfaceDistance::~SurfaceDistance() = default;

SurfacePoint SurfaceDistance::closest(const Eigen::Vector3d& p, double max_distance) const {
  if (impl_->mesh->triangles.empty() || !p.allFinite() || !(max_distance > 0)) return SurfacePoint{};
  Query q;
  q.mesh = impl_->mesh;
  q.p = p;
  q.best.distance = max_distance;
  alignas(16) RTCPointQuery query;
  query.x = static_cast<float>(p.x());
  query.y = static_cast<float>(p.y());
  query.z = static_cast<float>(p.z());
  query.time = 0;
  // The query point is rounded to float; widen the sphere by that rounding.
  const double slack = (p - Eigen::Vector3d(query.x, query.y, query.z)).norm() * 2 + 1e-6;
  query.radius = std::isfinite(max_distance) ? static_cast<float>(max_distance + slack) : HUGE_VALF;
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  rtcPointQuery(impl_->scene, &query, &ctx, on_primitive, &q);
  return q.found ? q.best : SurfacePoint{};
}

std::vector<double> SurfaceDistance::distances(const std::vector<Eigen::Vector3f>& points) const {
  std::vector<double> out(points.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 256),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i) out[i] = distance(points[i].cast<double>());
                    });
  return out;
}

double surface_distance(const Scene& scene, const Eigen::Vector3d& p) { return SurfaceDistance(scene).distance(p); }

namespace {

// Weighted statistics; p95 is the smallest distance whose cumulative weight reaches 95 %.
SurfaceError stats(std::vector<double> d, std::vector<double> w) {
  SurfaceError e;
  e.samples = d.size();
  if (d.empty()) return e;
  std::vector<std::size_t> idx(d.size());
  std::iota(idx.begin(), idx.end(), std::size_t{0});
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return d[a] < d[b]; });
  double total = 0, sum = 0, sum2 = 0;
  for (std::size_t i : idx) {
    total += w[i];
    sum += w[i] * d[i];
    sum2 += w[i] * d[i] * d[i];
  }
  if (!(total > 0)) return e;
  e.mean = sum / total;
  e.rms = std::sqrt(sum2 / total);
  e.max = d[idx.back()];
  double acc = 0;
  for (std::size_t i : idx) {
    acc += w[i];
    e.p95 = d[i];
    if (acc >= 0.95 * total) break;
  }
  return e;
}

}  // namespace

SurfaceError surface_error(const SurfaceDistance& truth, const std::vector<Eigen::Vector3f>& points) {
  return stats(truth.distances(points), std::vector<double>(points.size(), 1.0));
}

SurfaceError mesh_surface_error(const SurfaceDistance& truth, const std::vector<Eigen::Vector3f>& vertices,
                                const std::vector<Eigen::Vector3i>& triangles) {
  std::vector<Eigen::Vector3f> centroids(triangles.size());
  std::vector<double> area(triangles.size());
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const Eigen::Vector3f& a = vertices.at(static_cast<std::size_t>(triangles[i][0]));
    const Eigen::Vector3f& b = vertices.at(static_cast<std::size_t>(triangles[i][1]));
    const Eigen::Vector3f& c = vertices.at(static_cast<std::size_t>(triangles[i][2]));
    centroids[i] = (a + b + c) / 3;
    area[i] = 0.5 * (b - a).cast<double>().cross((c - a).cast<double>()).norm();
  }
  return stats(truth.distances(centroids), std::move(area));
}

}  // namespace vantage::hw
