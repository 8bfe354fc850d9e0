#pragma once
// Coverage curves (issue 15): coverage after every scanned view, as a share of the
// facade and of the ceiling, with the distance driven so far; and the views each method
// needs to reach 90, 95, 98 and 99 % of the ceiling.
#include <nlohmann/json.hpp>

#include <vector>

#include "mission_state.hpp"

namespace vantage::jobs::mission {

/// One point per scanned view, in the order taken: {"views", "stage", "coverage",
/// "of_ceiling" (null without a ceiling), "distance_m", "added" (coverage this view added),
/// and for a next-best view "predicted_gain" (the frontier voxels it was chosen for)}.
/// Distance counts every leg driven, also to views that were then skipped.
nlohmann::json coverage_curve(const std::vector<ViewRecord>& views, double ceiling);

/// The same point layout for a sequence of coverages and cumulative distances.
nlohmann::json curve_of(const std::vector<double>& coverage, const std::vector<double>& distance_m, double ceiling);

/// {"90": n, "95": n, "98": n, "99": n}: the first point's "views" whose coverage
/// reaches that share of the ceiling; null where the curve never does (or no ceiling).
nlohmann::json views_to(const nlohmann::json& curve, double ceiling);

}  // namespace vantage::jobs::mission
