#pragma once
// The three-state voxel model of seed section 5: every voxel is unseen (the
// background), seen-empty or seen-occupied. Sparse: only seen voxels are stored (an
// OpenVDB Int32 tree behind a pimpl, so this header carries no OpenVDB).
//
// Frame and indexing: the grid lives in the world frame (metres). Voxel (i, j, k)
// covers [i, i+1) x [j, j+1) x [k, k+1) times voxel_size; its centre is at
// (index + 0.5) * voxel_size.
//
// Thread-safety: const methods may run concurrently; a mutating method must not run
// alongside any other call on the same grid.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace vantage::mapping {

/// Voxel states, ordered so that merging two observations is their maximum
/// (seen-occupied wins over seen-empty wins over unseen, seed section 5).
enum class VoxelState : std::uint8_t { unseen = 0, empty = 1, occupied = 2 };
const char* to_string(VoxelState s) noexcept;

using Index3 = Eigen::Vector3i;

/// A dense box of voxel states [origin, origin + dims), x fastest (plain data for
/// algorithms that sweep a region, e.g. the next-best-view tally).
struct DenseVolume {
  Index3 origin = Index3::Zero();
  Index3 dims = Index3::Zero();
  double voxel_size = 1.0;
  std::vector<VoxelState> states;

  bool contains(const Index3& ijk) const noexcept {
    return (ijk.array() >= origin.array()).all() && (ijk.array() < (origin + dims).array()).all();
  }
  std::size_t offset(const Index3& ijk) const noexcept {
    const Index3 l = ijk - origin;
    return (static_cast<std::size_t>(l.z()) * static_cast<std::size_t>(dims.y()) +
            static_cast<std::size_t>(l.y())) * static_cast<std::size_t>(dims.x()) +
           static_cast<std::size_t>(l.x());
  }
  /// unseen outside the box.
  VoxelState at(const Index3& ijk) const noexcept {
    return contains(ijk) ? states[offset(ijk)] : VoxelState::unseen;
  }
  void set(const Index3& ijk, VoxelState s) { states[offset(ijk)] = s; }
  std::size_t size() const noexcept { return states.size(); }
};

/// Frontier voxels of seed section 5: unseen voxels inside the box with at least one
/// seen-empty face neighbour inside the box. Sorted by offset (z, y, x).
std::vector<Index3> frontier(const DenseVolume& volume);

class VoxelGrid {
 public:
  /// Throws a BadInput Error unless 0 < voxel_size < inf.
  explicit VoxelGrid(double voxel_size = 1.0);
  ~VoxelGrid();
  VoxelGrid(VoxelGrid&&) noexcept;
  VoxelGrid& operator=(VoxelGrid&&) noexcept;
  VoxelGrid(const VoxelGrid& other);
  VoxelGrid& operator=(const VoxelGrid& other);

  double voxel_size() const noexcept { return voxel_size_; }
  Index3 index_of(const Eigen::Vector3d& world) const;
  Eigen::Vector3d center_of(const Index3& ijk) const;

  VoxelState get(const Index3& ijk) const;
  /// Sets a state as it is (unseen removes the voxel).
  void set(const Index3& ijk, VoxelState state);
  /// state = max(state, s): the merge rule of integration.
  void observe(const Index3& ijk, VoxelState s);
  /// Every voxel becomes max(this, other). Voxel sizes must match (else BadInput).
  void merge(const VoxelGrid& other);

  /// Number of seen voxels (empty + occupied), and of one state.
  std::uint64_t seen_count() const;
  std::uint64_t count(VoxelState s) const;
  /// Index bounds of the seen voxels; false when nothing has been seen.
  bool bounds(Index3& min, Index3& max) const;
  /// Calls fn for every seen voxel, in the tree's order.
  void for_each(const std::function<void(const Index3&, VoxelState)>& fn) const;
  /// Same voxel size and same state everywhere.
  bool operator==(const VoxelGrid& other) const;

  /// The states of the box [min, max] (inclusive) as a dense array.
  DenseVolume to_dense(const Index3& min, const Index3& max) const;

  /// Free-form key/value metadata saved with the grid (e.g. "integrated_scans").
  void set_meta(const std::string& key, const std::string& value);
  std::string meta(const std::string& key) const;

  /// Writes an OpenVDB file (temporary file, then rename): one Int32 grid named
  /// "vantage_states" (0 unseen/background, 1 seen-empty, 2 seen-occupied, only seen
  /// voxels active), a linear transform whose voxel centres are this grid's, and
  /// metadata voxel_size, state_encoding and every set_meta() pair.
  void save(const std::string& path) const;
  /// Reads what save() wrote; throws a BadInput Error naming the file otherwise.
  static VoxelGrid load(const std::string& path);

  struct Impl;
  Impl& impl() noexcept { return *impl_; }
  const Impl& impl() const noexcept { return *impl_; }

 private:
  double voxel_size_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vantage::mapping
