// The three-state grid on an OpenVDB Int32 tree (seed section 5), its merge rule and its
// .vdb file format. The only other OpenVDB translation unit is integrate.cpp.
#include "vdb_impl.hpp"

#include <openvdb/io/File.h>
#include <openvdb/io/Stream.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <mutex>

#include "vantage/engine/error.hpp"
#include "vantage/storage/atomic_file.hpp"

namespace vantage::mapping {

namespace {
constexpr const char* kGridName = "vantage_states";
constexpr const char* kMetaPrefix = "vantage:";
constexpr const char* kEncoding = "0=unseen (background, inactive), 1=seen-empty, 2=seen-occupied";

void init_vdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}
}  // namespace

const char* to_string(VoxelState s) noexcept {
  switch (s) {
    case VoxelState::unseen: return "unseen";
    case VoxelState::empty: return "seen-empty";
    case VoxelState::occupied: return "seen-occupied";
  }
  return "?";
}

void merge_max(openvdb::Int32Tree& dst, const openvdb::Int32Tree& src) {
  Accessor acc(dst);
  for (auto leaf = src.cbeginLeaf(); leaf; ++leaf) {
    auto* out = acc.touchLeaf(leaf->origin());
    for (auto v = leaf->cbeginValueOn(); v; ++v) {
      const auto n = v.pos();
      if (!out->isValueOn(n) || out->getValue(n) < *v) out->setValueOn(n, std::max(out->getValue(n), *v));
    }
  }
}

VoxelGrid::VoxelGrid(double voxel_size) : voxel_size_(voxel_size), impl_(std::make_unique<Impl>()) {
  if (!(voxel_size > 0) || !std::isfinite(voxel_size))
    throw bad_input("voxel size must be a positive number of metres, got " + std::to_string(voxel_size));
}
VoxelGrid::~VoxelGrid() = default;
VoxelGrid::VoxelGrid(VoxelGrid&&) noexcept = default;
VoxelGrid& VoxelGrid::operator=(VoxelGrid&&) noexcept = default;
VoxelGrid::VoxelGrid(const VoxelGrid& other)
    : voxel_size_(other.voxel_size_), impl_(std::make_unique<Impl>()) {
  impl_->grid = other.impl_->grid->deepCopy();
  impl_->meta = other.impl_->meta;
}
VoxelGrid& VoxelGrid::operator=(const VoxelGrid& other) {
  if (this != &other) *this = VoxelGrid(other);
  return *this;
}

Index3 VoxelGrid::index_of(const Eigen::Vector3d& w) const {
  const Eigen::Vector3d s = w / voxel_size_;
  return {static_cast<int>(std::floor(s.x())), static_cast<int>(std::floor(s.y())),
          static_cast<int>(std::floor(s.z()))};
}
Eigen::Vector3d VoxelGrid::center_of(const Index3& ijk) const {
  return (ijk.cast<double>().array() + 0.5).matrix() * voxel_size_;
}

VoxelState VoxelGrid::get(const Index3& ijk) const {
  return static_cast<VoxelState>(impl_->grid->tree().getValue(to_coord(ijk)));
}
void VoxelGrid::set(const Index3& ijk, VoxelState state) {
  if (state == VoxelState::unseen)
    impl_->grid->tree().setValueOff(to_coord(ijk), 0);
  else
    impl_->grid->tree().setValueOn(to_coord(ijk), static_cast<int>(state));
}
void VoxelGrid::observe(const Index3& ijk, VoxelState s) {
  if (s > get(ijk)) set(ijk, s);
}
void VoxelGrid::merge(const VoxelGrid& other) {
  if (other.voxel_size_ != voxel_size_)
    throw bad_input("cannot merge voxel grids of different voxel sizes");
  merge_max(impl_->grid->tree(), other.impl_->grid->tree());
}

std::uint64_t VoxelGrid::seen_count() const { return impl_->grid->tree().activeVoxelCount(); }
std::uint64_t VoxelGrid::count(VoxelState s) const {
  if (s == VoxelState::unseen) return 0;
  std::uint64_t n = 0;
  for (auto v = impl_->grid->tree().cbeginValueOn(); v; ++v) n += (*v == static_cast<int>(s));
  return n;
}
bool VoxelGrid::bounds(Index3& min, Index3& max) const {
  if (impl_->grid->tree().activeVoxelCount() == 0) return false;
  const openvdb::CoordBBox b = impl_->grid->evalActiveVoxelBoundingBox();
  min = from_coord(b.min());
  max = from_coord(b.max());
  return true;
}
void VoxelGrid::for_each(const std::function<void(const Index3&, VoxelState)>& fn) const {
  for (auto v = impl_->grid->tree().cbeginValueOn(); v; ++v) fn(from_coord(v.getCoord()), static_cast<VoxelState>(*v));
}
bool VoxelGrid::operator==(const VoxelGrid& other) const {
  const auto& a = impl_->grid->tree();
  const auto& b = other.impl_->grid->tree();
  if (voxel_size_ != other.voxel_size_ || a.activeVoxelCount() != b.activeVoxelCount()) return false;
  ConstAccessor acc(b);
  for (auto v = a.cbeginValueOn(); v; ++v) {
    int w = 0;
    if (!acc.probeValue(v.getCoord(), w) || w != *v) return false;
  }
  return true;
}

DenseVolume VoxelGrid::to_dense(const Index3& min, const Index3& max) const {
  DenseVolume out;
  out.origin = min;
  out.dims = (max - min).array() + 1;
  out.voxel_size = voxel_size_;
  if ((out.dims.array() <= 0).any()) throw bad_input("empty box for a dense voxel volume");
  const double n = double(out.dims.x()) * out.dims.y() * out.dims.z();
  if (n > 8e9) throw bad_input("dense voxel volume too large (" + std::to_string(n) + " voxels)");
  out.states.assign(static_cast<std::size_t>(n), VoxelState::unseen);
  const openvdb::CoordBBox box(to_coord(min), to_coord(max));
  for (auto leaf = impl_->grid->tree().cbeginLeaf(); leaf; ++leaf) {
    if (!box.hasOverlap(leaf->getNodeBoundingBox())) continue;
    for (auto v = leaf->cbeginValueOn(); v; ++v) {
      const openvdb::Coord c = v.getCoord();
      if (box.isInside(c)) out.states[out.offset(from_coord(c))] = static_cast<VoxelState>(*v);
    }
  }
  return out;
}

void VoxelGrid::set_meta(const std::string& key, const std::string& value) { impl_->meta[key] = value; }
std::string VoxelGrid::meta(const std::string& key) const {
  const auto it = impl_->meta.find(key);
  return it == impl_->meta.end() ? std::string() : it->second;
}

void VoxelGrid::save(const std::string& path) const {
  init_vdb();
  openvdb::Int32Grid::Ptr out = impl_->grid->copy();  // shares the tree
  out->setName(kGridName);
  // VDB puts voxel centres at coordinate * size; ours are at (index + 0.5) * size, and
  // coordinate = index + kIndexOffset.
  auto xform = openvdb::math::Transform::createLinearTransform(voxel_size_);
  xform->postTranslate(openvdb::Vec3d((0.5 - kIndexOffset) * voxel_size_));
  out->setTransform(xform);
  out->setGridClass(openvdb::GRID_UNKNOWN);
  out->insertMeta("voxel_size", openvdb::DoubleMetadata(voxel_size_));
  out->insertMeta("state_encoding", openvdb::StringMetadata(kEncoding));
  out->insertMeta("index_offset", openvdb::Int32Metadata(kIndexOffset));
  for (const auto& [k, v] : impl_->meta) out->insertMeta(kMetaPrefix + k, openvdb::StringMetadata(v));
  // Through write_file_atomically: io::File's std::ofstream lets a full disk pass
  // unnoticed (a truncated .vdb put in place). io::Stream writes the same format
  // without grid offsets, which io::File reads (all grids at open).
  write_file_atomically(path, [&](std::ostream& os) {
    try {
      openvdb::io::Stream(os).write({out});
    } catch (const std::exception& e) {
      if (os.bad()) return;  // a failed write: write_file_atomically names its cause
      throw bad_input(std::string("cannot write voxel grid: ") + e.what(), {.file = path});
    }
  });
}

VoxelGrid VoxelGrid::load(const std::string& path) {
  init_vdb();
  openvdb::GridBase::Ptr base;
  try {
    openvdb::io::File file(path);
    file.open();
    if (file.hasGrid(kGridName)) base = file.readGrid(kGridName);
    file.close();
  } catch (const std::exception& e) {
    throw bad_input(std::string("not a readable VDB file: ") + e.what(), {.file = path});
  }
  auto grid = openvdb::gridPtrCast<openvdb::Int32Grid>(base);
  if (!grid) throw bad_input(std::string("no Int32 grid named ") + kGridName, {.file = path});
  const auto size = grid->getMetadata<openvdb::DoubleMetadata>("voxel_size");
  if (!size) throw bad_input("grid has no voxel_size metadata", {.file = path});
  if (!(size->value() > 0) || !std::isfinite(size->value()))
    throw bad_input("damaged grid metadata 'voxel_size': " + std::to_string(size->value()) +
                        " is not a positive number of metres",
                    {.file = path});
  VoxelGrid out(size->value());
  for (auto v = grid->tree().cbeginValueOn(); v; ++v)
    if (*v < 1 || *v > 2) throw bad_input("voxel state out of range", {.file = path});
  for (auto m = grid->beginMeta(); m != grid->endMeta(); ++m) {
    const std::string& key = m->first;
    if (key.rfind(kMetaPrefix, 0) == 0) out.impl_->meta[key.substr(8)] = m->second->str();
  }
  grid->setTransform(openvdb::math::Transform::createLinearTransform(1.0));
  // Files written before the index offset store index i at coordinate i: move them.
  const auto offset = grid->getMetadata<openvdb::Int32Metadata>("index_offset");
  const int file_offset = offset ? offset->value() : 0;
  // Bounded so that moving the leaves cannot overflow (only 0 and kIndexOffset were written).
  if (file_offset % 8 != 0 || file_offset < -(1 << 20) || file_offset > (1 << 20))
    throw bad_input("damaged grid metadata 'index_offset': " + std::to_string(file_offset) +
                        " is not a multiple of 8 within +-2^20",
                    {.file = path});
  if (file_offset != kIndexOffset) {
    const int d = kIndexOffset - file_offset;
    Accessor acc(out.impl_->grid->tree());
    for (auto leaf = grid->tree().cbeginLeaf(); leaf; ++leaf) {
      auto* moved = acc.touchLeaf(leaf->origin().offsetBy(d));
      for (auto v = leaf->cbeginValueOn(); v; ++v) moved->setValueOn(v.pos(), *v);
    }
    return out;
  }
  out.impl_->grid = grid;
  return out;
}

}  // namespace vantage::mapping
