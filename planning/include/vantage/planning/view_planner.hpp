#pragma once
// Stage 1 of Vantage (seed section 4.1, DESIGN.md "The two stages"): initial views from
// the 2-D site map by randomized art-gallery planning (González-Baños and Latombe):
//  1. `samples` candidate positions uniform in free space (seeded; the same at any
//     thread count),
//  2. per candidate, the exact visible obstacle boundary (rotational sweep) clipped by
//     the scanner's range, grazing-angle, facing and field-of-view constraints,
//  3. greedy set cover over boundary length, with the overlap rule for registration,
//  4. targeted resampling of what is still uncovered and a new cover, for a few rounds,
//  5. pruning of views the others make redundant,
//  6. the fewest views found that image the same boundary (a local search).
// Lengths are metres, angles radians, positions in the map's local frame.
//
// Thread-safety: plan_initial_views() may run concurrently on different inputs; it runs
// its parallel loops with tbb::parallel_for in the caller's task arena (the engine's
// when called from a job).
#include <cstdint>
#include <string>
#include <vector>

#include "vantage/planning/constraints.hpp"
#include "vantage/planning/plan_hooks.hpp"
#include "vantage/planning/set_cover.hpp"
#include "vantage/planning/targeted_sampling.hpp"
#include "vantage/planning/visibility.hpp"
#include "vantage/storage/site_map.hpp"

namespace vantage::planning {

struct InitialViewConfig {
  std::size_t samples = 1000;  ///< uniform candidates (the seed uses 200 and 1000)
  std::uint64_t seed = 1;      ///< of every random choice
  ScannerModel scanner;
  double robot_radius = 0.5;  ///< metres; free space is shrunk by it
  double overlap = 0;         ///< metres already covered each later view must image
  /// Weight of the overlap in the greedy score when overlap > 0 (set_cover.hpp); in
  /// [0, 1] so that scores only decrease and lazy greedy stays exact.
  double overlap_weight = 0.1;
  double min_gain = 0.01;   ///< metres; the cover stops when no view adds more
  int targeted_rounds = 3;  ///< rounds of targeted resampling (0: the seed's method)
  TargetedOptions targeted;
  /// After the cover: drop views the others make redundant and replace pairs of views
  /// by one candidate where possible (set_cover.hpp).
  bool improve = true;
  /// Then the fewest candidates found that image what that cover images (set_cover.hpp,
  /// smallest_cover; 5-10 % fewer views than the greedy cover on street maps). Skipped
  /// with an overlap rule.
  bool smallest_cover = true;
  SmallestCoverOptions smallest;
  /// `all`: every visibility sweep (uniform, targeted, exchange) takes every segment of
  /// the map, the benchmark's brute-force baseline; free-space and line-of-sight tests
  /// keep their R-trees. Same result either way.
  SegmentSearch search = SegmentSearch::rtree;

  /// Throws a BadInput Error naming the field (e.g. "samples", "scanner.fov").
  void validate() const;
};

struct PlannedView {
  Point2 position = Point2::Zero();
  double new_length = 0;           ///< metres of boundary this view adds, in this order
  double visible_length = 0;       ///< metres it images in all (constraints applied)
  double overlap_length = 0;       ///< metres it images that earlier views cover
  bool targeted = false;           ///< from targeted resampling
  std::vector<EdgePiece> covered;  ///< the pieces it adds (seed Fig. 5 colours)
};

struct InitialViewResult {
  bool success = false;                ///< false until planning finished
  std::vector<PlannedView> views;      ///< in order of selection
  std::vector<BoundaryEdge> boundary;  ///< the edges the pieces refer to
  double boundary_length = 0;          ///< metres
  double covered_length = 0;           ///< metres
  double unreachable_length = 0;       ///< metres no free position images
  double coverage = 0;                 ///< covered / boundary
  double reachable_coverage = 0;       ///< covered / (boundary - unreachable)
  std::vector<EdgePiece> unreachable;  ///< pieces no free position images
  std::vector<EdgePiece> uncovered;    ///< reachable pieces left uncovered
  std::size_t candidates = 0;          ///< evaluated in all
  std::size_t random_candidates = 0;
  std::size_t targeted_candidates = 0;
  std::size_t targets = 0;  ///< target points of targeted resampling
  int rounds = 0;           ///< targeted rounds run
  double time_s = 0, visibility_time_s = 0, cover_time_s = 0, targeted_time_s = 0;
  SmallestCoverStats smallest;  ///< of smallest_cover, when it ran (views_before > 0)

  /// One line: views, coverage, reachable coverage, candidates, time.
  std::string brief_report() const;
};

/// Plans the initial views of `map`. Throws BadInput for an invalid config or a map
/// with nothing to cover or no free space, Cancelled when hooks say so.
InitialViewResult plan_initial_views(const SiteMap& map, const InitialViewConfig& config,
                                     const PlanHooks& hooks = {});

/// The same on a scene already built (tests, benchmarks); the scene must have been built
/// with config.robot_radius.
InitialViewResult plan_initial_views(const PlanningScene& scene, const InitialViewConfig& config,
                                     const PlanHooks& hooks = {});

}  // namespace vantage::planning
