#pragma once
// Targeted candidates for boundary the greedy cover left uncovered (Vantage's answer
// to the seed's small recesses, section 4.1: "we could select viewpoints specifically
// designed to see those areas"). A point M on an uncovered piece is imaged from the
// region that (a) lies in front of the wall inside the grazing cone around its normal,
// (b) is between min and max range from M, and (c) sees M: the visibility polygon of M
// itself. Samples are drawn inside that region exactly (a direction in the cone, then a
// distance short of the first obstacle along it, log-uniform so that near positions in
// small recesses are found), and kept when the robot fits there (free space) and the
// field of view points at M.
//
// Unreachable: a chunk of boundary is unreachable when `dense_tries` samples of its
// midpoint's region find no valid position; the region (a) to (c) is exact, so this
// fails only where the free part of it is tiny (below about 1/dense_tries of the
// cone's angle-range extent) or empty: a wall inside a gap narrower than the robot, or
// nearer to everything than the minimum range.
//
// Deterministic: every uncovered piece draws from its own generator seeded by (seed,
// piece index), whatever the thread count.
#include <cstdint>
#include <optional>
#include <vector>

#include "vantage/planning/constraints.hpp"
#include "vantage/planning/plan_hooks.hpp"
#include "vantage/planning/set_cover.hpp"
#include "vantage/planning/visibility.hpp"

namespace vantage::planning {

struct TargetedOptions {
  double chunk = 0.5;                ///< metres: one target point per chunk of uncovered boundary
  int tries = 64;                    ///< samples of a target's region before trying densely
  int dense_tries = 2048;            ///< samples before the chunk is declared unreachable
  int keep = 2;                      ///< candidates kept per target
  int exchange_tries = 4096;         ///< samples per pair of views in the exchange search
  std::size_t exchange_pairs = 256;  ///< pairs sampled per exchange pass
  /// Names the bad field ("targeted.chunk", ...) in a BadInput Error.
  void validate() const;
};

struct TargetedBatch {
  std::vector<Candidate> candidates;   ///< with their scanned boundary computed
  std::vector<EdgePiece> unreachable;  ///< chunks that no valid position images
  std::size_t targets = 0;             ///< target points sampled
};

/// A candidate that images every piece of `must_see`, drawn in the visibility region of
/// the longest piece's midpoint (as above) and checked against the scanner constraints
/// before its visibility is computed; none after `tries` samples. For the exchange
/// local search (set_cover.hpp). Thread-safe.
std::optional<Candidate> sample_covering(const PlanningScene& scene, const ScannerModel& model,
                                         const std::vector<EdgePiece>& must_see, int tries,
                                         std::uint64_t seed,
                                         SegmentSearch search = SegmentSearch::rtree);

/// Runs in parallel over the pieces (tbb::parallel_for, in the caller's arena).
TargetedBatch targeted_candidates(const PlanningScene& scene, const ScannerModel& model,
                                  const std::vector<EdgePiece>& uncovered,
                                  const TargetedOptions& options, std::uint64_t seed,
                                  const PlanHooks& hooks = {},
                                  SegmentSearch search = SegmentSearch::rtree);

}  // namespace vantage::planning
