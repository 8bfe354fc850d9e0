#pragma once
// Link views (issue 14, item 7: registration failing on at most 2 % of the scans). A scan
// the robot's registration could not place, because its ICP against the model failed or
// the gate on its fused pose turned it away and no strong match to the map's walls fixed
// it, is most often one taken too far from the other scans for their overlap to fix its
// pose: a stage-1 view over open allotments 27 m from its nearest scans (Hamburg, seed 3),
// another 62 m from its nearest. A surveyor adds a linking set-up between such a station
// and the network. Stage 2 does the same before it looks for the next-best view: each
// such scan is tried against the scans the final pose graph will pair it with
// (mission_batch_config); when no pair is accepted, one view is taken on the roadmap
// towards the nearest registered scan, so that the final graph has a shorter pair to
// join it by.
#include <cstdint>
#include <optional>

#include "mission_context.hpp"

namespace vantage::jobs::mission {

struct LinkView {
  Point2 target{0, 0};
  std::int64_t scan = 0;  ///< the scan it links
  std::int64_t to = 0;    ///< the registered scan it links it towards
  double apart_m = 0;     ///< roadmap distance between the two
  nlohmann::json json() const;  ///< {"scan", "to", "apart_m"}: the view's `link`
};

/// A stage-2 view whose job is to link a scan (its `link` record is set).
bool is_link_view(const ViewRecord& v);
/// A scan placed while the robot drove: its registration against the model held, or a
/// strong match of its returns to the map's walls was accepted (registered_to_map).
bool placed_while_driving(const ScanInfo& info, const ViewRecord* view);

/// Judges every scan not judged yet that was not placed while driving and is no link
/// view's own (a record in MissionState::lone_scans each: its pairs tried and accepted,
/// the link view it needs, if any), then returns the first link view needed and not yet
/// taken. A scan needs one when none of its pairs is accepted and the nearest placed scan
/// is at least `stage2.link_min_apart_m` away; the view stands on the roadmap path to it,
/// halfway, at most `stage2.link_reach_m` from the scan. Needs every scan processed (no
/// pending registration). The records are part of the checkpoint, so a resumed mission
/// judges each scan with the scans the uninterrupted one had.
std::optional<LinkView> next_link_view(Context& ctx);

}  // namespace vantage::jobs::mission
