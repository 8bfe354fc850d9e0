#pragma once
// The mission's last registration (mission_batch.cpp).
#include <nlohmann/json.hpp>

#include "mission_context.hpp"
#include "vantage/registration/batch.hpp"

namespace vantage::jobs::mission {

/// The final pose graph's settings: pairs up to 60 m apart, edges no better than 3 cm
/// and 3 mrad.
registration::BatchConfig mission_batch_config();

/// A batch pose graph over every scan of the mission (registration/batch.hpp): ICP
/// edges between overlapping scans, the fused poses with their covariance as priors.
/// Writes the registered poses to the store, updates the views' registration and pose
/// errors, and rebuilds the models (voxels, coverage, merged cloud) at the final poses.
/// A scan the graph leaves without an edge (a pair and a submap tried) keeps its
/// registration against the model while the robot drove if it had one; else, when a strong
/// match of its own returns to the map's walls fixed the pose it was taken at, it is
/// registered to the map; else it failed. Returns the summary's "batch" record, with the
/// count of each ("registered_by_graph", "registered_by_model_only",
/// "registered_to_map_only", "failed").
nlohmann::json register_all_scans(Context& ctx);

}  // namespace vantage::jobs::mission
