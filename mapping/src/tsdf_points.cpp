// VoxelDownsampler (tsdf.hpp): the merged, voxel-downsampled point cloud of the model.
// Each point's offset inside its voxel is summed in fixed point (64-bit integers in
// units of voxel_size * 2^-24), so the centroids are the same whatever the order in
// which scans and chunks are added.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "vantage/engine/error.hpp"
#include "vantage/mapping/tsdf.hpp"

namespace vantage::mapping {

namespace {

constexpr double kScale = 16777216.0;  // 2^24

struct Key {
  std::int32_t x = 0, y = 0, z = 0;
  bool operator==(const Key&) const = default;
};
struct KeyHash {
  std::size_t operator()(const Key& k) const noexcept {
    const std::uint64_t h = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.x)) * 0x9E3779B97F4A7C15ull) ^
                            (static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.y)) * 0xC2B2AE3D27D4EB4Full) ^
                            (static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.z)) * 0x165667B19E3779F9ull);
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};
struct Sum {
  std::int64_t x = 0, y = 0, z = 0, n = 0;
};

}  // namespace

struct VoxelDownsampler::Impl {
  std::unordered_map<Key, Sum, KeyHash> cells;
};

VoxelDownsampler::VoxelDownsampler(double voxel_size) : voxel_size_(voxel_size), impl_(std::make_unique<Impl>()) {
  if (!(voxel_size > 0) || !std::isfinite(voxel_size))
    throw bad_input("point downsampling: the voxel size must be > 0 metres, got " + std::to_string(voxel_size));
}
VoxelDownsampler::~VoxelDownsampler() = default;
VoxelDownsampler::VoxelDownsampler(VoxelDownsampler&&) noexcept = default;
VoxelDownsampler& VoxelDownsampler::operator=(VoxelDownsampler&&) noexcept = default;

void VoxelDownsampler::add(const PointCloud& points) {
  const double inv = 1.0 / voxel_size_;
  constexpr double lim = 2.0e9;  // voxel indices must fit an int32
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double v[3] = {points.x[i] * inv, points.y[i] * inv, points.z[i] * inv};
    if (!(std::abs(v[0]) < lim && std::abs(v[1]) < lim && std::abs(v[2]) < lim)) continue;  // NaN too
    const double f[3] = {std::floor(v[0]), std::floor(v[1]), std::floor(v[2])};
    Sum& s = impl_->cells[Key{static_cast<std::int32_t>(f[0]), static_cast<std::int32_t>(f[1]),
                              static_cast<std::int32_t>(f[2])}];
    s.x += std::llround((v[0] - f[0]) * kScale);
    s.y += std::llround((v[1] - f[1]) * kScale);
    s.z += std::llround((v[2] - f[2]) * kScale);
    ++s.n;
  }
}

std::size_t VoxelDownsampler::size() const noexcept { return impl_->cells.size(); }

PointCloud VoxelDownsampler::cloud() const {
  std::vector<std::pair<Key, Sum>> cells(impl_->cells.begin(), impl_->cells.end());
  std::sort(cells.begin(), cells.end(), [](const auto& a, const auto& b) {
    return std::tie(a.first.z, a.first.y, a.first.x) < std::tie(b.first.z, b.first.y, b.first.x);
  });
  PointCloud pc;
  pc.reserve(cells.size(), false, false);
  for (const auto& [k, s] : cells) {
    const double n = static_cast<double>(s.n) * kScale;
    pc.x.push_back(static_cast<float>((k.x + s.x / n) * voxel_size_));
    pc.y.push_back(static_cast<float>((k.y + s.y / n) * voxel_size_));
    pc.z.push_back(static_cast<float>((k.z + s.z / n) * voxel_size_));
  }
  return pc;
}

}  // namespace vantage::mapping
