#pragma once
// A set of marked voxels for one scan integration (integrate.cpp): bitmasks of "seen
// empty" and "seen occupied" per 8^3 block, the blocks laid out exactly as OpenVDB's
// Int32 leaf nodes (bit n = the leaf's linear offset), in an open-addressing hash table.
//
// Why: a scan's rays cross the same voxels many times over (they all converge on the
// scanner); marking a bit costs a few instructions (the last block is cached, since a
// ray's consecutive voxels mostly share one), where an OpenVDB accessor write costs a
// tree descent. The grid is then written once per distinct voxel, leaf by leaf.
#include <openvdb/openvdb.h>

#include <cstdint>
#include <vector>

namespace vantage::mapping {

class VoxelBlocks {
 public:
  static constexpr int kLog2 = 3;  // matches openvdb::Int32Tree::LeafNodeType::LOG2DIM
  static_assert(openvdb::Int32Tree::LeafNodeType::LOG2DIM == kLog2);

  struct Block {
    openvdb::Coord origin;        // the leaf's origin (multiples of 8)
    std::uint64_t empty[8] = {};  // bit n of the leaf's offset n
    std::uint64_t occupied[8] = {};
  };

  VoxelBlocks() : slots_(kInitialSlots, -1) { blocks_.reserve(kInitialSlots / 2); }

  std::size_t size() const noexcept { return blocks_.size(); }

  /// Marks voxel c seen-empty, or seen-occupied when `occupied`.
  void mark(const openvdb::Coord& c, bool occupied) {
    const openvdb::Coord o(c.x() & ~7, c.y() & ~7, c.z() & ~7);
    if (last_ < 0 || blocks_[static_cast<std::size_t>(last_)].origin != o) last_ = find_or_add(o);
    Block& b = blocks_[static_cast<std::size_t>(last_)];
    const unsigned n = (static_cast<unsigned>(c.x() & 7) << 6) | (static_cast<unsigned>(c.y() & 7) << 3) |
                       static_cast<unsigned>(c.z() & 7);
    (occupied ? b.occupied : b.empty)[n >> 6] |= std::uint64_t{1} << (n & 63);
  }

  /// The "empty" words of the block with that origin (multiples of 8), added if new;
  /// valid until the next call that adds a block.
  std::uint64_t* empty_words(const openvdb::Coord& origin) {
    return blocks_[static_cast<std::size_t>(last_ = find_or_add(origin))].empty;
  }
  /// The block that empty_words() last returned (block indices stay valid).
  std::int32_t last_block() const noexcept { return last_; }
  /// Marks bit n of block k seen-occupied.
  void mark_occupied(std::int32_t k, unsigned n) {
    blocks_[static_cast<std::size_t>(k)].occupied[n >> 6] |= std::uint64_t{1} << (n & 63);
  }

  /// this |= other, block by block.
  void merge(const VoxelBlocks& other) {
    for (const Block& ob : other.blocks_) {
      Block& b = blocks_[static_cast<std::size_t>(find_or_add(ob.origin))];
      for (int w = 0; w < 8; ++w) {
        b.empty[w] |= ob.empty[w];
        b.occupied[w] |= ob.occupied[w];
      }
    }
    last_ = -1;
  }

  /// tree = max(tree, marks): occupied wins over empty wins over unseen (inactive).
  void write_max(openvdb::Int32Tree& tree) const {
    openvdb::tree::ValueAccessor<openvdb::Int32Tree> acc(tree);
    for (const Block& b : blocks_) {
      auto* leaf = acc.touchLeaf(b.origin);
      for (int w = 0; w < 8; ++w) {
        apply(*leaf, w, b.occupied[w], 2);
        apply(*leaf, w, b.empty[w] & ~b.occupied[w], 1);
      }
    }
  }

 private:
  static constexpr std::size_t kInitialSlots = 1024;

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

  std::int32_t find_or_add(const openvdb::Coord& o) {
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t i = hash(o) & mask;; i = (i + 1) & mask) {
      const std::int32_t k = slots_[i];
      if (k < 0) break;
      if (blocks_[static_cast<std::size_t>(k)].origin == o) return k;
    }
    // Not there: add it, keeping the table at most half full.
    if (2 * (blocks_.size() + 1) > slots_.size()) rehash(2 * slots_.size());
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
    for (std::size_t k = 0; k < blocks_.size(); ++k) insert_slot(blocks_[k].origin, static_cast<std::int32_t>(k));
  }

  std::vector<Block> blocks_;
  std::vector<std::int32_t> slots_;
  std::int32_t last_ = -1;
};

}  // namespace vantage::mapping
