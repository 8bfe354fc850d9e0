#include "vantage/storage/point_cloud.hpp"

namespace vantage {

void PointCloud::reserve(std::size_t n, bool intensity_too, bool normals_too, bool time_too) {
  x.reserve(n);
  if (time_too) time.reserve(n);
  y.reserve(n);
  z.reserve(n);
  if (intensity_too) intensity.reserve(n);
  if (normals_too) {
    nx.reserve(n);
    ny.reserve(n);
    nz.reserve(n);
  }
}

void PointCloud::clear() {
  for (auto* v : {&x, &y, &z, &intensity, &nx, &ny, &nz, &time}) v->clear();
}

void PointCloud::append(const PointCloud& other, std::size_t begin, std::size_t end) {
  auto copy = [&](std::vector<float>& dst, const std::vector<float>& src) {
    dst.insert(dst.end(), src.begin() + static_cast<std::ptrdiff_t>(begin),
               src.begin() + static_cast<std::ptrdiff_t>(end));
  };
  copy(x, other.x);
  copy(y, other.y);
  copy(z, other.z);
  if (other.has_intensity()) copy(intensity, other.intensity);
  if (other.has_time()) copy(time, other.time);
  if (other.has_normals()) {
    copy(nx, other.nx);
    copy(ny, other.ny);
    copy(nz, other.nz);
  }
}

bool PointCloud::consistent() const noexcept {
  const std::size_t n = x.size();
  if (y.size() != n || z.size() != n) return false;
  if (!intensity.empty() && intensity.size() != n) return false;
  if (!time.empty() && time.size() != n) return false;
  if (nx.size() != ny.size() || nx.size() != nz.size()) return false;
  return nx.empty() || nx.size() == n;
}

BoundingBox BoundingBox::of(const PointCloud& cloud) {
  BoundingBox box;
  for (std::size_t i = 0; i < cloud.size(); ++i) box.extend(cloud.point(i).cast<double>());
  return box;
}

}  // namespace vantage
