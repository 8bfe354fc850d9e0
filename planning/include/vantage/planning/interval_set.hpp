#pragma once
// Sets of closed intervals along one boundary edge, in metres from the edge's start.
// The greedy set cover (seed section 4.1) keeps one IntervalSet per edge for what is
// already covered; every candidate's visible boundary is a list of EdgePieces.
// Not thread-safe for writes; const methods may be called concurrently.
#include <cstdint>
#include <vector>

namespace vantage::planning {

struct Interval {
  double lo = 0, hi = 0;  ///< metres along the edge, lo <= hi
  double length() const noexcept { return hi - lo; }
};

/// A piece [lo, hi] (metres from the edge's start) of boundary edge `edge`.
struct EdgePiece {
  std::uint32_t edge = 0;
  double lo = 0, hi = 0;
  double length() const noexcept { return hi - lo; }
};

/// Pieces closer than this (metres) are merged; a piece shorter than it is dropped.
inline constexpr double kIntervalEps = 1e-9;

class IntervalSet {
 public:
  /// Adds [lo, hi], merging with the intervals it touches.
  void add(double lo, double hi);
  /// Total length of the set.
  double length() const noexcept;
  /// Length of the part of [lo, hi] that is in the set.
  double covered(double lo, double hi) const noexcept;
  /// Length of the part of [lo, hi] that is not in the set.
  double uncovered(double lo, double hi) const noexcept { return (hi - lo) - covered(lo, hi); }
  /// Appends the parts of [lo, hi] not in the set, as pieces of edge `edge`.
  void gaps(std::uint32_t edge, double lo, double hi, std::vector<EdgePiece>& out) const;
  /// Appends the parts of [lo, hi] in the set, as pieces of edge `edge`.
  void overlaps(std::uint32_t edge, double lo, double hi, std::vector<EdgePiece>& out) const;
  const std::vector<Interval>& intervals() const noexcept { return v_; }
  bool empty() const noexcept { return v_.empty(); }

 private:
  std::vector<Interval> v_;  // sorted, disjoint, gaps > kIntervalEps
};

/// Sorts pieces by (edge, lo) and merges those that overlap or touch.
void normalize_pieces(std::vector<EdgePiece>& pieces);
/// Sum of the pieces' lengths.
double total_length(const std::vector<EdgePiece>& pieces) noexcept;

}  // namespace vantage::planning
