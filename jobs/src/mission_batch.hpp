#pragma once
// The mission's last registration (mission_batch.cpp).
#include <nlohmann/json.hpp>

#include "mission_context.hpp"

namespace vantage::jobs::mission {

/// A batch pose graph over every scan of the mission (registration/batch.hpp): ICP
/// edges between overlapping scans, the fused poses with their covariance as priors.
/// Writes the registered poses to the store, updates the views' registration and pose
/// errors, and rebuilds the models (voxels, coverage, merged cloud) at the final poses.
/// A scan the graph leaves without an edge keeps what the incremental registration gave
/// it. Returns the summary's "batch" record.
nlohmann::json register_all_scans(Context& ctx);

}  // namespace vantage::jobs::mission
