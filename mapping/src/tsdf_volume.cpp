// TsdfVolume: configuration, storage and voxel access (tsdf.hpp). The integration is in
// tsdf_integrate.cpp, the meshing in tsdf_mesh.cpp.
#include <cmath>
#include <mutex>

#include "tsdf_impl.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::mapping {

namespace {

bool positive_finite(double v) { return v > 0 && std::isfinite(v); }
bool non_negative_finite(double v) { return v >= 0 && std::isfinite(v); }

void init_vdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

}  // namespace

void TsdfConfig::validate() const {
  if (!positive_finite(voxel_size)) throw bad_input("TsdfConfig.voxel_size must be > 0 metres");
  if (!(truncation >= 1) || !std::isfinite(truncation))
    throw bad_input("TsdfConfig.truncation must be >= 1 voxel (the band must hold the surface's voxels)");
  if (!non_negative_finite(range_reference))
    throw bad_input("TsdfConfig.range_reference must be >= 0 metres (0 = no range weight)");
  if (!(unknown_normal_weight >= 0 && unknown_normal_weight <= 1))
    throw bad_input("TsdfConfig.unknown_normal_weight must be in [0, 1]");
  if (!positive_finite(normal_cell)) throw bad_input("TsdfConfig.normal_cell must be > 0 voxels");
  if (!non_negative_finite(min_range)) throw bad_input("TsdfConfig.min_range must be >= 0 metres");
  if (!non_negative_finite(max_range)) throw bad_input("TsdfConfig.max_range must be >= 0 metres (0 = unlimited)");
  if (max_range > 0 && max_range <= min_range)
    throw bad_input("TsdfConfig.max_range must be greater than min_range (or 0 = unlimited)");
  if (grain == 0) throw bad_input("TsdfConfig.grain must be > 0");
  if (batch == 0) throw bad_input("TsdfConfig.batch must be > 0");
}

void MeshConfig::validate() const {
  if (!non_negative_finite(min_weight)) throw bad_input("MeshConfig.min_weight must be >= 0");
  if (!(adaptivity >= 0 && adaptivity <= 1)) throw bad_input("MeshConfig.adaptivity must be in [0, 1]");
  if (fill_passes < 0 || fill_passes > 8) throw bad_input("MeshConfig.fill_passes must be in [0, 8]");
}

openvdb::math::Transform::Ptr tsdf_transform(double voxel_size) {
  auto t = openvdb::math::Transform::createLinearTransform(voxel_size);
  t->postTranslate(openvdb::Vec3d(0.5 * voxel_size));
  return t;
}

TsdfVolume::TsdfVolume(const TsdfConfig& config) : config_(config), impl_(std::make_unique<Impl>()) {
  config_.validate();
  init_vdb();
  impl_->distance = openvdb::FloatGrid::create(static_cast<float>(config_.truncation_distance()));
  impl_->weight = openvdb::FloatGrid::create(0.0f);
  impl_->distance->setTransform(tsdf_transform(config_.voxel_size));
  impl_->weight->setTransform(tsdf_transform(config_.voxel_size));
  impl_->distance->setName("tsdf_distance");
  impl_->weight->setName("tsdf_weight");
}

TsdfVolume::~TsdfVolume() = default;
TsdfVolume::TsdfVolume(TsdfVolume&&) noexcept = default;
TsdfVolume& TsdfVolume::operator=(TsdfVolume&&) noexcept = default;
TsdfVolume::TsdfVolume(const TsdfVolume& other) : config_(other.config_), impl_(std::make_unique<Impl>()) {
  impl_->distance = other.impl_->distance->deepCopy();
  impl_->weight = other.impl_->weight->deepCopy();
}
TsdfVolume& TsdfVolume::operator=(const TsdfVolume& other) {
  if (this != &other) *this = TsdfVolume(other);
  return *this;
}

Index3 TsdfVolume::index_of(const Eigen::Vector3d& w) const {
  const Eigen::Vector3d s = w / config_.voxel_size;
  return {static_cast<int>(std::floor(s.x())), static_cast<int>(std::floor(s.y())),
          static_cast<int>(std::floor(s.z()))};
}

Eigen::Vector3d TsdfVolume::center_of(const Index3& ijk) const {
  return (ijk.cast<double>().array() + 0.5).matrix() * config_.voxel_size;
}

TsdfVoxel TsdfVolume::voxel(const Index3& ijk) const {
  const openvdb::Coord c(ijk.x(), ijk.y(), ijk.z());
  TsdfVoxel v;
  float w = 0;
  if (!impl_->weight->tree().probeValue(c, w)) return v;
  v.weight = w;
  v.distance = impl_->distance->tree().getValue(c);
  return v;
}

std::uint64_t TsdfVolume::voxel_count() const { return impl_->weight->tree().activeVoxelCount(); }

void TsdfVolume::for_each(const std::function<void(const Index3&, const TsdfVoxel&)>& fn) const {
  openvdb::FloatGrid::ConstAccessor dist = impl_->distance->getConstAccessor();
  for (auto it = impl_->weight->tree().cbeginValueOn(); it; ++it) {
    const openvdb::Coord c = it.getCoord();
    fn(Index3(c.x(), c.y(), c.z()), TsdfVoxel{dist.getValue(c), *it});
  }
}

bool TsdfVolume::operator==(const TsdfVolume& other) const {
  if (config_.voxel_size != other.config_.voxel_size || config_.truncation != other.config_.truncation)
    return false;
  if (voxel_count() != other.voxel_count()) return false;
  openvdb::FloatGrid::ConstAccessor od = other.impl_->distance->getConstAccessor();
  openvdb::FloatGrid::ConstAccessor ow = other.impl_->weight->getConstAccessor();
  openvdb::FloatGrid::ConstAccessor d = impl_->distance->getConstAccessor();
  for (auto it = impl_->weight->tree().cbeginValueOn(); it; ++it) {
    const openvdb::Coord c = it.getCoord();
    float w = 0;
    if (!ow.probeValue(c, w) || w != *it || od.getValue(c) != d.getValue(c)) return false;
  }
  return true;
}

}  // namespace vantage::mapping
