// Scene: the Embree 3 BVH over a SceneMesh (one triangle geometry for the whole scene,
// so a hit's primID indexes SceneMesh::triangles directly).
#include "vantage/hw/scene.hpp"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

#include "vantage/engine/error.hpp"

namespace vantage::hw {

const char* to_string(Material m) noexcept {
  switch (m) {
    case Material::ground: return "ground";
    case Material::facade: return "facade";
    case Material::roof: return "roof";
    case Material::concrete: return "concrete";
    case Material::bark: return "bark";
    case Material::foliage: return "foliage";
    case Material::vehicle: return "vehicle";
    case Material::mesh: return "mesh";
  }
  return "?";
}

double Terrain::height(double x, double y) const {
  if (amplitude == 0) return 0;
  const double k = 2 * M_PI / wavelength;
  double s = 0;
  for (int i = 0; i < 4; ++i) {
    s += std::sin(k * (x * std::cos(angle[i]) + y * std::sin(angle[i])) + phase[i]);
  }
  return amplitude * s / 4;
}

struct Scene::Impl {
  SceneMesh mesh;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  Hit to_hit(float tfar, unsigned geom, unsigned prim, float nx, float ny, float nz,
             const Eigen::Vector3f& dir) const {
    Hit h;
    if (geom == RTC_INVALID_GEOMETRY_ID) return h;
    h.t = tfar;
    Eigen::Vector3f n(nx, ny, nz);
    n.normalize();
    if (n.dot(dir) > 0) n = -n;
    h.normal = n;
    h.triangle = prim;
    h.object = mesh.triangle_object[prim];
    return h;
  }
};

namespace {
void fill(RTCRayHit& rh, const Ray& r) {
  rh.ray.org_x = r.origin.x();
  rh.ray.org_y = r.origin.y();
  rh.ray.org_z = r.origin.z();
  rh.ray.dir_x = r.direction.x();
  rh.ray.dir_y = r.direction.y();
  rh.ray.dir_z = r.direction.z();
  rh.ray.tnear = r.tnear;
  rh.ray.tfar = r.tfar;
  rh.ray.time = 0;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}
}  // namespace

Scene::Scene(SceneMesh mesh) : impl_(std::make_unique<Impl>()) {
  impl_->mesh = std::move(mesh);
  const SceneMesh& m = impl_->mesh;
  if (m.triangle_object.size() != m.triangles.size()) {
    throw bad_input("scene mesh: triangle_object has " + std::to_string(m.triangle_object.size()) +
                    " entries for " + std::to_string(m.triangles.size()) + " triangles");
  }
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const int v = m.triangles[i][k];
      if (v < 0 || static_cast<std::size_t>(v) >= m.vertices.size()) {
        throw bad_input("scene mesh: triangle " + std::to_string(i) + " names vertex " +
                        std::to_string(v) + " of " + std::to_string(m.vertices.size()));
      }
    }
    if (m.triangle_object[i] >= m.objects.size()) {
      throw bad_input("scene mesh: triangle " + std::to_string(i) + " has no object");
    }
  }
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw runtime_failure("embree: cannot create a device");
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  if (!m.triangles.empty()) {
    RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.vertices.size()));
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), m.triangles.size()));
    if (!vb || !ib) {
      rtcReleaseGeometry(geom);
      throw runtime_failure("embree: cannot allocate the scene buffers");
    }
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
      for (int k = 0; k < 3; ++k) vb[3 * i + k] = m.vertices[i][k];
    }
    for (std::size_t i = 0; i < m.triangles.size(); ++i) {
      for (int k = 0; k < 3; ++k) ib[3 * i + k] = static_cast<unsigned>(m.triangles[i][k]);
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometry(impl_->scene, geom);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(impl_->scene);
  if (rtcGetDeviceError(impl_->device) != RTC_ERROR_NONE) {
    throw runtime_failure("embree: building the scene failed");
  }
}

Scene::~Scene() = default;

const SceneMesh& Scene::mesh() const noexcept { return impl_->mesh; }

Hit Scene::intersect(const Ray& ray) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  fill(rh, ray);
  rtcIntersect1(impl_->scene, &ctx, &rh);
  return impl_->to_hit(rh.ray.tfar, rh.hit.geomID, rh.hit.primID, rh.hit.Ng_x, rh.hit.Ng_y,
                       rh.hit.Ng_z, ray.direction);
}

bool Scene::occluded(const Ray& ray) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  fill(rh, ray);
  rtcOccluded1(impl_->scene, &ctx, &rh.ray);
  return rh.ray.tfar < 0;
}

void Scene::intersect16(const Ray* rays, Hit* hits, int n) const {
  if (n <= 0) return;
  alignas(64) RTCRayHit16 p;
  alignas(64) int valid[16];
  for (int i = 0; i < 16; ++i) {
    valid[i] = i < n ? -1 : 0;
    const Ray& r = rays[i < n ? i : 0];
    p.ray.org_x[i] = r.origin.x();
    p.ray.org_y[i] = r.origin.y();
    p.ray.org_z[i] = r.origin.z();
    p.ray.dir_x[i] = r.direction.x();
    p.ray.dir_y[i] = r.direction.y();
    p.ray.dir_z[i] = r.direction.z();
    p.ray.tnear[i] = r.tnear;
    p.ray.tfar[i] = r.tfar;
    p.ray.time[i] = 0;
    p.ray.mask[i] = 0xFFFFFFFFu;
    p.ray.id[i] = static_cast<unsigned>(i);
    p.ray.flags[i] = 0;
    p.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    p.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcIntersect16(valid, impl_->scene, &ctx, &p);
  for (int i = 0; i < n; ++i) {
    hits[i] = impl_->to_hit(p.ray.tfar[i], p.hit.geomID[i], p.hit.primID[i], p.hit.Ng_x[i],
                            p.hit.Ng_y[i], p.hit.Ng_z[i], rays[i].direction);
  }
}

void Scene::intersect_all(const std::vector<Ray>& rays, std::vector<Hit>& hits) const {
  hits.resize(rays.size());
  const std::size_t packets = (rays.size() + 15) / 16;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, packets, 64),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t p = r.begin(); p != r.end(); ++p) {
                        const std::size_t b = p * 16;
                        const int n = static_cast<int>(std::min<std::size_t>(16, rays.size() - b));
                        intersect16(rays.data() + b, hits.data() + b, n);
                      }
                    });
}

int Scene::count_crossings(const Eigen::Vector3d& a, const Eigen::Vector3d& b, int cap) const {
  Ray r;
  r.origin = a.cast<float>();
  r.direction = (b - a).cast<float>();
  const float len = r.direction.norm();
  if (len <= 0) return 0;
  const float eps = 1e-3f / len;  // 1 mm past each surface
  int count = 0;
  r.tnear = 0;
  r.tfar = 1;
  while (count < cap) {
    const Hit h = intersect(r);
    if (!h.hit()) break;
    ++count;
    r.tnear = h.t + eps;
    if (r.tnear >= 1) break;
  }
  return count;
}

}  // namespace vantage::hw
