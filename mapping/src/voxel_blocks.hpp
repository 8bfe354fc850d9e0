#pragma once
// A set of marked voxels for one scan integration (integrate.cpp): bitmasks of "seen
// empty" and "seen occupied" per 8^3 block, the blocks laid out exactly as OpenVDB's
// Int32 leaf nodes (bit n = the leaf's linear offset).
//
// Why: a scan's rays cross the same voxels many times over (they all converge on the
// scanner); marking a bit costs a few instructions, where an OpenVDB accessor write
// costs a tree descent. The grid is then written once per distinct voxel, leaf by leaf.
//
// Layout: a dense core of kCore^3 blocks centred on the scanner's block, found by
// subtraction (every ray ends there, crossing many blocks on the way: a hash look-up per
// crossing was a seventh of an integration at coarse voxels), and an open-addressing
// hash table for the blocks outside it. Blocks are addressed by index (stable; a pointer
// into the storage is not, once a block is added).
#include <openvdb/openvdb.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstdint>
#include <vector>

namespace vantage::mapping {

class VoxelBlocks {
 public:
  static constexpr int kLog2 = 3;  // matches openvdb::Int32Tree::LeafNodeType::LOG2DIM
  static_assert(openvdb::Int32Tree::LeafNodeType::LOG2DIM == kLog2);
  static constexpr int kCore = 8;  ///< core blocks per axis (64 voxels)
  static constexpr int kCoreBlocks = kCore * kCore * kCore;

  struct Block {
    openvdb::Coord origin;        // the leaf's origin (multiples of 8)
    std::uint64_t empty[8] = {};  // bit n of the leaf's offset n
    std::uint64_t occupied[8] = {};
  };

  /// The core is centred on the block of `centre` (a voxel, e.g. the scanner's).
  explicit VoxelBlocks(const openvdb::Coord& centre) { reset(centre); }

  /// Empties the set and centres its core on the block of `centre`, keeping its storage
  /// (a set reused across integrations touches no fresh pages).
  void reset(const openvdb::Coord& centre) {
    core_lo_ = core_origin_for(centre);
    slots_.assign(kInitialSlots, -1);
    blocks_.clear();
    blocks_.reserve(kCoreBlocks + kInitialSlots / 2);
    for (int i = 0; i < kCore; ++i)
      for (int j = 0; j < kCore; ++j)
        for (int k = 0; k < kCore; ++k) blocks_.push_back(Block{core_lo_.offsetBy(8 * i, 8 * j, 8 * k)});
  }

  std::size_t size() const noexcept { return blocks_.size(); }
  std::size_t capacity() const noexcept { return blocks_.capacity(); }
  const std::vector<Block>& blocks() const noexcept { return blocks_; }
  /// The first voxel of the core; core block (i, j, k) has index (i * kCore + j) * kCore + k.
  const openvdb::Coord& core_origin() const noexcept { return core_lo_; }
  static openvdb::Coord core_origin_for(const openvdb::Coord& centre) noexcept {
    constexpr int half = 8 * (kCore / 2);
    return {(centre.x() & ~7) - half, (centre.y() & ~7) - half, (centre.z() & ~7) - half};
  }

  /// The index of the block with that origin (multiples of 8), added if new.
  [[gnu::always_inline]] std::int32_t find_or_add(const openvdb::Coord& o) {
    const auto i = static_cast<unsigned>(o.x() - core_lo_.x()) >> kLog2,
               j = static_cast<unsigned>(o.y() - core_lo_.y()) >> kLog2,
               k = static_cast<unsigned>(o.z() - core_lo_.z()) >> kLog2;
    if ((i | j | k) < static_cast<unsigned>(kCore)) return static_cast<std::int32_t>((i * kCore + j) * kCore + k);
    return find_or_add_hashed(o);
  }
  std::uint64_t* empty_words(std::int32_t k) noexcept { return blocks_[static_cast<std::size_t>(k)].empty; }

  /// Marks voxel c seen-empty, or seen-occupied when `occupied`.
  void mark(const openvdb::Coord& c, bool occupied) {
    const openvdb::Coord o(c.x() & ~7, c.y() & ~7, c.z() & ~7);
    Block& b = blocks_[static_cast<std::size_t>(find_or_add(o))];
    const unsigned n = offset(c.x(), c.y(), c.z());
    (occupied ? b.occupied : b.empty)[n >> 6] |= std::uint64_t{1} << (n & 63);
  }
  /// Marks bit n of block k seen-occupied.
  void mark_occupied(std::int32_t k, unsigned n) {
    blocks_[static_cast<std::size_t>(k)].occupied[n >> 6] |= std::uint64_t{1} << (n & 63);
  }
  /// The bit of voxel (x, y, z) in its block: OpenVDB's leaf offset.
  static unsigned offset(int x, int y, int z) noexcept {
    return (static_cast<unsigned>(x & 7) << 6) | (static_cast<unsigned>(y & 7) << 3) | static_cast<unsigned>(z & 7);
  }

  /// Appends the origins of the blocks holding any mark.
  void marked_origins(std::vector<openvdb::Coord>& out) const {
    for (const Block& b : blocks_)
      if (any(b)) out.push_back(b.origin);
  }

  /// this |= other, block by block (the cores must match: same centre block).
  void merge(const VoxelBlocks& other) {
    for (std::size_t k = 0; k < other.blocks_.size(); ++k) {
      const Block& ob = other.blocks_[k];
      Block& b = blocks_[k < kCoreBlocks ? k : static_cast<std::size_t>(find_or_add(ob.origin))];
      for (int w = 0; w < 8; ++w) {
        b.empty[w] |= ob.empty[w];
        b.occupied[w] |= ob.occupied[w];
      }
    }
  }

  /// tree = max(tree, marks): occupied wins over empty wins over unseen (inactive);
  /// voxel c goes to tree coordinate c + offset (a multiple of 8, so blocks stay leaves).
  /// Leaves are found (or made) serially, then written in parallel: distinct blocks are
  /// distinct leaves, so no two tasks write the same node.
  void write_max(openvdb::Int32Tree& tree, int offset) const {
    using Leaf = openvdb::Int32Tree::LeafNodeType;
    std::vector<Leaf*> leaves(blocks_.size(), nullptr);
    {
      openvdb::tree::ValueAccessor<openvdb::Int32Tree> acc(tree);
      for (std::size_t k = 0; k < blocks_.size(); ++k)
        if (any(blocks_[k])) leaves[k] = acc.touchLeaf(blocks_[k].origin.offsetBy(offset));  // untouched core blocks stay out
    }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks_.size(), 256), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t k = r.begin(); k != r.end(); ++k) {
        if (!leaves[k]) continue;
        const Block& b = blocks_[k];
        for (int w = 0; w < 8; ++w) {
          apply(*leaves[k], w, b.occupied[w], 2);
          apply(*leaves[k], w, b.empty[w] & ~b.occupied[w], 1);
        }
      }
    });
  }

 private:
  static constexpr std::size_t kInitialSlots = 1024;

  static bool any(const Block& b) noexcept {
    std::uint64_t bits = 0;
    for (int w = 0; w < 8; ++w) bits |= b.empty[w] | b.occupied[w];
    return bits != 0;
  }

  template <class Leaf>
  static void apply(Leaf& leaf, int w, std::uint64_t bits, int state) {
    while (bits) {
      const auto n = static_cast<openvdb::Index>(w * 64 + __builtin_ctzll(bits));
      bits &= bits - 1;
      if (!leaf.isValueOn(n) || leaf.getValue(n) < state) leaf.setValueOn(n, state);
    }
  }

  static std::size_t hash(const openvdb::Coord& o) {
    const std::uint64_t h = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(o.x())) * 0x9E3779B97F4A7C15ull) ^
                            (static_cast<std::uint64_t>(static_cast<std::uint32_t>(o.y())) * 0xC2B2AE3D27D4EB4Full) ^
                            (static_cast<std::uint64_t>(static_cast<std::uint32_t>(o.z())) * 0x165667B19E3779F9ull);
    return static_cast<std::size_t>(h ^ (h >> 29));
  }

  // Blocks outside the core; the table holds their indices (>= kCoreBlocks).
  [[gnu::noinline]] std::int32_t find_or_add_hashed(const openvdb::Coord& o) {
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t i = hash(o) & mask;; i = (i + 1) & mask) {
      const std::int32_t k = slots_[i];
      if (k < 0) break;
      if (blocks_[static_cast<std::size_t>(k)].origin == o) return k;
    }
    // Not there: add it, keeping the table at most half full.
    if (2 * (blocks_.size() - kCoreBlocks + 1) > slots_.size()) rehash(2 * slots_.size());
    const auto k = static_cast<std::int32_t>(blocks_.size());
    blocks_.push_back(Block{o});
    insert_slot(o, k);
    return k;
  }

  void insert_slot(const openvdb::Coord& o, std::int32_t k) {
    const std::size_t mask = slots_.size() - 1;
    std::size_t i = hash(o) & mask;
    while (slots_[i] >= 0) i = (i + 1) & mask;
    slots_[i] = k;
  }

  void rehash(std::size_t n) {
    slots_.assign(n, -1);
    for (std::size_t k = kCoreBlocks; k < blocks_.size(); ++k)
      insert_slot(blocks_[k].origin, static_cast<std::int32_t>(k));
  }

  openvdb::Coord core_lo_;
  std::vector<Block> blocks_;
  std::vector<std::int32_t> slots_;
};

}  // namespace vantage::mapping
