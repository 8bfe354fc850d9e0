#pragma once
// --compare-baseline (mission_baseline.cpp).
#include <nlohmann/json.hpp>

#include "mission_context.hpp"

namespace vantage::jobs::mission {

/// The summary's "baseline" record, measured in the same run after the final pose graph:
/// - "stage1_only": this mission's stage-1 scans alone at their final poses;
/// - "seed_method": the seed's method as written (uniform random samples, no targeted
///   resampling, no improvement pass, the greedy nearest-neighbour tour) on the site's
///   map, each view scanned by the simulator at its planned position (true poses, so
///   the seed's method is not charged for registration).
/// Each with views, surface coverage, distance and time.
nlohmann::json compare_baseline(Context& ctx);

}  // namespace vantage::jobs::mission
