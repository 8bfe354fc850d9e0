#pragma once
// The local search of the TSP solver (tsp.hpp): a closed tour in an array with the
// position of every node, improved by 2-opt and Or-opt moves (segments of 1-3 nodes
// moved elsewhere, possibly reversed) found through neighbour lists, with a queue of
// "active" nodes in place of Bentley's don't-look bits: a node leaves the queue when
// no improving move starts at it and comes back when a move touches one of its tour
// edges. The kick is the double bridge of Martin, Otto and Felten on short segments
// (A B C D -> A C B D, no reversal), which 2-opt and Or-opt cannot undo in one move.
//
// Not thread-safe: one LocalSearch per thread.
#include <cstdint>
#include <vector>

#include "vantage/planning/tsp.hpp"

namespace vantage::planning::detail {

class LocalSearch {
 public:
  /// `k` nearest neighbours per node (ties to the lower index); `locked` is an edge
  /// (u, v) the kick never breaks (the open tour's dummy edge), or (-1, -1).
  LocalSearch(const DistanceMatrix& d, int k, int locked_u = -1, int locked_v = -1);

  /// Sets the tour (a permutation of 0..n-1) and activates every node.
  void set_tour(const std::vector<int>& tour);
  const std::vector<int>& tour() const noexcept { return tour_; }
  /// Tour length, updated by every move (exactly recomputed by set_tour()).
  double length() const noexcept { return length_; }

  /// Applies improving moves until no active node is left.
  void optimise();
  /// A double-bridge kick at a random place; activates the six nodes it touches.
  void kick(std::uint64_t& rng_state);

  /// Saves / restores the tour and its length (for rejecting a kick).
  void save() { saved_tour_ = tour_; saved_length_ = length_; }
  void restore();

 private:
  double dist(int a, int b) const noexcept { return d_(static_cast<std::size_t>(a), static_cast<std::size_t>(b)); }
  int next(int a) const noexcept { return tour_[static_cast<std::size_t>((pos_[static_cast<std::size_t>(a)] + 1) % n_)]; }
  int prev(int a) const noexcept { return tour_[static_cast<std::size_t>((pos_[static_cast<std::size_t>(a)] + n_ - 1) % n_)]; }
  int at(int p) const noexcept { return tour_[static_cast<std::size_t>(((p % n_) + n_) % n_)]; }
  void put(int p, int node) noexcept;
  void activate(int a);
  bool try_two_opt(int a);
  bool try_or_opt(int a);
  /// Reverses the tour from position i forward to position j (the shorter side).
  void reverse(int i, int j);
  /// Moves the segment at positions [i, i+len) between x and its successor y,
  /// reversed or not.
  void move_segment(int i, int len, int x, bool reversed);
  bool locked(int a, int b) const noexcept {
    return (a == locked_u_ && b == locked_v_) || (a == locked_v_ && b == locked_u_);
  }

  const DistanceMatrix& d_;
  int n_;
  double eps_;
  std::vector<std::vector<int>> neighbours_;
  std::vector<int> tour_, pos_;
  std::vector<int> queue_;
  std::size_t queue_head_ = 0;
  std::vector<char> queued_;
  double length_ = 0;
  int locked_u_, locked_v_;
  std::vector<int> saved_tour_;
  double saved_length_ = 0;
};

/// splitmix64: a small, portable, seedable generator (same stream on every platform).
inline std::uint64_t next_random(std::uint64_t& state) noexcept {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace vantage::planning::detail
