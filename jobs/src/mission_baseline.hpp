#pragma once
// --compare-baseline (mission_baseline.cpp).
#include <nlohmann/json.hpp>

#include "mission_context.hpp"
#include "vantage/planning/tour.hpp"
#include "vantage/planning/view_planner.hpp"

namespace vantage::jobs::mission {

/// The summary's "baseline" record, measured in the same run after the final pose graph:
/// - "stage1_only": this mission's stage-1 scans alone at their final poses;
/// - "seed_method": the seed's method as written (uniform random samples, no targeted
///   resampling, no improvement pass, the greedy nearest-neighbour tour) on the site's
///   map (plan_seed_method), each view scanned by the simulator at its planned position (true poses, so
///   the seed's method is not charged for registration).
/// Each with views, surface coverage, distance and time.
nlohmann::json compare_baseline(Context& ctx);

/// The seed's method's views and tour on `map`, for stage 1's robot radius (`cfg`, as
/// stage1_view_config gives it): planned, like stage 1, only in the free space the roadmap's
/// main component reaches (a courtyard the robot cannot enter gets no view), so that
/// the tour, from its first view, holds every view. (Planned on the whole map, the
/// Oulu crop's seed 1 had its first view in such a pocket: its tour held 6 of the
/// views.)
struct SeedPlan {
  std::vector<Point2> views;
  planning::TourResult tour;
  std::size_t samples = 0;
};
SeedPlan plan_seed_method(const SiteMap& map, planning::InitialViewConfig cfg, const MissionRequest& request);

}  // namespace vantage::jobs::mission
