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
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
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

/// The chosen candidates as a sequence of views in greedy order: each next the one that
/// adds the most (ties to the lower index), every one of them kept.
std::vector<CoverStep> greedy_order(const std::vector<Candidate>& candidates,
                                    const std::vector<std::size_t>& chosen, std::size_t edge_count);

/// Stretches shorter than this (metres) are not asked of smallest_cover.
inline constexpr double kMinAtom = 1e-6;

struct SmallestCoverOptions {
  std::size_t max_swaps = 20000;  ///< of the local search (deterministic: not a time limit)
  std::uint64_t seed = 1;         ///< of its random choices
  /// Steps of the row and column reduction beyond which that reduction is skipped.
  std::size_t reduction_budget = 300'000'000;
};

struct SmallestCoverStats {
  std::size_t views_before = 0, views_after = 0;
  std::size_t atoms = 0;              ///< stretches to image
  std::size_t rows = 0, columns = 0;  ///< of the set-covering problem after the reduction
  double lower_bound = 0;             ///< no cover of those stretches has fewer views
  bool optimal = false;               ///< views_after reached the lower bound
  std::size_t swaps = 0;              ///< of the local search
  double time_s = 0;
  std::string note;
};

/// The fewest candidates found that image every stretch `start` images (each atom between
/// the candidates' piece endpoints longer than kMinAtom): the covering problem reduced,
/// then a row-weighting local search from `start` (smallest_cover.cpp). Returns them in
/// greedy order, or `start` itself when no smaller cover is found. No overlap rule: callers
/// with CoverOptions::overlap > 0 keep their greedy cover.
std::vector<CoverStep> smallest_cover(const std::vector<Candidate>& candidates, const std::vector<CoverStep>& start,
                                      std::size_t edge_count, const SmallestCoverOptions& options = {},
                                      SmallestCoverStats* stats = nullptr);

/// Whether the candidate images all of `piece`.
bool images(const Candidate& candidate, const EdgePiece& piece);

/// The union of the steps' newly covered pieces, one IntervalSet per edge.
std::vector<IntervalSet> covered_sets(const std::vector<CoverStep>& steps, std::size_t edge_count);

}  // namespace vantage::planning
