#pragma once
// What a finished mission left to capture: the facade patches some reachable position
// could capture (the ceiling's mask) that no scan covered. Written as left.ply (patch
// centres with their outward normals) for a viewer, and summarised per building in
// summary.json's coverage.left, largest first: where a further scan would help.
#include <nlohmann/json.hpp>

#include <string>

#include "mission_ceiling.hpp"
#include "vantage/hw/facade_coverage.hpp"

namespace vantage::jobs::mission {

/// coverage.left: area, patches, share of the ceiling, the buildings (at most
/// `max_buildings`, largest first) and the file's name; `cloud` gets the patches' centres
/// and normals. Null JSON when the ceiling's mask does not fit the coverage's patches.
nlohmann::json coverage_left(const hw::FacadeCoverage& coverage, const SiteCeiling& ceiling, PointCloud& cloud,
                             std::size_t max_buildings = 10);

/// Writes `cloud` to `ply_path` when it holds a point, else removes a stale file there.
void write_left(const PointCloud& cloud, const std::string& ply_path);

}  // namespace vantage::jobs::mission
