#pragma once
// Greedy set cover over boundary length (seed section 4.1): repeatedly take the
// candidate that images the most boundary not yet covered. Gains only shrink as the
// cover grows, so a lazy-greedy priority queue re-evaluates a candidate only when it
// reaches the top with a stale gain.
//
// Overlap (seed section 4.1, last paragraph): when CoverOptions::overlap > 0, every
// view after the first must also image at least `overlap` metres already covered, so
// ICP can register it, and the score weights that overlap in:
//   score = new_length + overlap_weight * overlap_length.
// Not thread-safe; pure functions of their arguments.
#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

#include "vantage/planning/interval_set.hpp"
#include "vantage/storage/site_map.hpp"

namespace vantage::planning {

struct Candidate {
  Point2 position = Point2::Zero();
  std::vector<EdgePiece> pieces;  ///< imaged boundary, sorted by edge and disjoint
  double visible_length = 0;      ///< total length of `pieces`
  bool targeted = false;          ///< drawn by targeted resampling, not uniformly
};

struct CoverOptions {
  double min_gain = 0.01;       ///< metres; stop when no candidate adds more
  double overlap = 0;           ///< metres of already covered boundary a view must see
  double overlap_weight = 0.1;  ///< weight of the overlap in the score (when overlap > 0)
};

struct CoverStep {
  std::size_t candidate = 0;
  double new_length = 0;      ///< metres newly covered by this view
  double overlap_length = 0;  ///< metres it images that earlier views cover
  std::vector<EdgePiece> newly_covered;
};

/// The greedy cover; ties go to the lower candidate index (deterministic).
std::vector<CoverStep> greedy_cover(const std::vector<Candidate>& candidates,
                                    std::size_t edge_count, const CoverOptions& options);

/// Re-evaluates `order` as a sequence of views: each step's new and overlap length.
std::vector<CoverStep> replay_cover(const std::vector<Candidate>& candidates,
                                    const std::vector<std::size_t>& order, std::size_t edge_count);

/// Drops views whose boundary the others cover too, latest first, as long as the total
/// cover is unchanged and every remaining view still meets the overlap rule.
std::vector<CoverStep> prune_redundant(const std::vector<Candidate>& candidates,
                                       const std::vector<CoverStep>& steps, std::size_t edge_count,
                                       const CoverOptions& options);

/// Proposes a new candidate that images every piece of `must_see` (or none); `key`
/// seeds its random choices. Called from several threads at once.
using ReplacementSampler = std::function<std::optional<Candidate>(
    const std::vector<EdgePiece>& must_see, std::uint64_t key)>;

/// 2-for-1 exchange local search after the greedy: while some candidate images
/// everything that only two of the chosen views image, it replaces both (as long as the
/// overlap rule still holds). Candidates come from the pool first, then from `sample`
/// (appended to `candidates`) for at most `sampled_pairs` pairs per pass, those with
/// the least to replace. Pairs are views that image a common edge. Returns the views
/// in greedy order.
std::vector<CoverStep> exchange_pairs(std::vector<Candidate>& candidates,
                                      const std::vector<CoverStep>& steps, std::size_t edge_count,
                                      const CoverOptions& options,
                                      const ReplacementSampler& sample = {},
                                      std::size_t sampled_pairs = 256);

/// Whether the candidate images all of `piece`.
bool images(const Candidate& candidate, const EdgePiece& piece);

/// The union of the steps' newly covered pieces, one IntervalSet per edge.
std::vector<IntervalSet> covered_sets(const std::vector<CoverStep>& steps, std::size_t edge_count);

}  // namespace vantage::planning
