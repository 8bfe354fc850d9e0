#pragma once
// The views chosen so far and, per edge, which of them image it: lets pruning and the
// exchange search ask "what do only these views image?" by looking at the few edges
// involved instead of replaying the whole cover (private header).
#include <cstddef>
#include <utility>
#include <vector>

#include "vantage/planning/set_cover.hpp"

namespace vantage::planning {

class CoverState {
 public:
  CoverState(const std::vector<Candidate>& candidates, std::size_t edge_count,
             std::vector<std::size_t> selection);

  const std::vector<std::size_t>& selection() const noexcept { return sel_; }
  bool selected(std::size_t c) const noexcept { return c < in_.size() && in_[c]; }

  /// The boundary that views a and b (b may equal a) image and no other chosen view does.
  std::vector<EdgePiece> only(std::size_t a, std::size_t b) const;
  /// A stretch of boundary that exactly one (a == b) or exactly two chosen views image.
  struct RareAtom {
    EdgePiece piece;
    std::size_t a, b;
  };
  /// Every such stretch, by edge (one pass over the cover).
  std::vector<RareAtom> rare_atoms() const;
  /// Pairs of chosen views (a before b in the selection) that image a common edge.
  std::vector<std::pair<std::size_t, std::size_t>> neighbour_pairs() const;

  void remove(std::size_t c);
  /// Puts c in a's place and removes b.
  void replace(std::size_t a, std::size_t b, std::size_t c);

 private:
  // Calls f(lo, hi, views, count) for each stretch of edge e between piece endpoints of
  // the chosen views, with the first two views (of `count`) that image it.
  template <class F>
  void atoms_of(std::uint32_t e, F&& f) const;
  void link(std::size_t c);
  void unlink(std::size_t c);

  const std::vector<Candidate>& cands_;  // may grow; indices stay valid
  std::vector<std::size_t> sel_;
  std::vector<char> in_;
  std::vector<std::vector<std::size_t>> on_edge_;
};

}  // namespace vantage::planning
