#pragma once
// What `vantage plan-views` writes: the views as GeoJSON, in the input's CRS, and a
// figure in the style of the seed's Fig. 5 (section 4.1) as SVG. Both return the
// text; writing it to disk (atomically) is the caller's business.
#include <string>

#include "vantage/planning/view_planner.hpp"
#include "vantage/storage/site_map.hpp"
#include "vantage/storage/site_projection.hpp"

namespace vantage::planning {

/// A FeatureCollection with one Point feature per view, in order of selection, with
/// properties {index, new_length_m, visible_length_m, overlap_length_m, targeted};
/// coordinates through projection.to_input() (metres, or lon/lat degrees).
std::string views_geojson(const InitialViewResult& result, const MapProjection& projection);

/// The map (buildings and obstacles grey, site outline, keep-outs hatched light red),
/// the views numbered in order, each view's newly covered boundary in its own colour,
/// uncovered boundary in red and unreachable boundary dotted black. Local frame, north
/// up.
std::string plan_svg(const SiteMap& map, const InitialViewResult& result);

}  // namespace vantage::planning
