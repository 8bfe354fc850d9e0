#pragma once
// The mission's topological check at each view (mission_regions.cpp; seed 4.2.4).
#include <memory>

#include <nlohmann/json.hpp>

#include "mission_context.hpp"

namespace vantage::jobs::mission {

inline constexpr double kMissionTimeOfDay = 15.0;  ///< hours: the views' light, not the references' noon

/// Which named region the robot is in, from one omnidirectional image and one WiFi scan
/// against a reference database the simulated robot collected over the site at noon
/// (OUTDIR/regions.db, built once per mission folder).
class RegionCheck {
 public:
  /// Null when the site map has no `kind: region` polygons.
  static std::unique_ptr<RegionCheck> open(Context& ctx);
  ~RegionCheck();
  /// Captures at the robot's pose: {"name", "probability", "true", "correct", "image",
  /// "wifi"} ("true" null outside every region).
  nlohmann::json check(Context& ctx) const;

 private:
  struct Impl;
  explicit RegionCheck(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace vantage::jobs::mission
