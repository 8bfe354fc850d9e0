#pragma once
// The mission's facade coverage ceiling (hw/facade_ceiling.hpp): from positions the
// robot can drive to from its start (the site map's roadmap at the drive clearance, the
// start's component), within the mission's scanner settings. It costs seconds to
// minutes, so it is cached per site: a file named by a hash of the scene's triangles and
// terrain, the site map's geometry, the clearance, the start's component and the
// settings, in the cache folder (MissionRequest::cache_dir, else $VANTAGE_CACHE_DIR,
// $XDG_CACHE_HOME/vantage or ~/.cache/vantage). A cache that cannot be read or written is
// recomputed, never an error.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mission_context.hpp"

namespace vantage::jobs::mission {

struct SiteCeiling {
  nlohmann::json info;  ///< summary.json's coverage.ceiling_method: method, cost, levels, cache
  double ceiling = 0;   ///< capturable / facade area (0..1)
  std::vector<std::uint8_t> capturable;  ///< per facade patch of the mission's FacadeCoverage
};

/// The folder the ceiling cache lives in: `requested` if not empty, else the environment's.
std::filesystem::path ceiling_cache_dir(const std::string& requested);

/// Computes (or reads from the cache) the ceiling of the mission's site.
SiteCeiling site_ceiling(Context& ctx);

}  // namespace vantage::jobs::mission
