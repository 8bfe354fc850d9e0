// dissolve_footprints (site_map.hpp): the footprints as a robot of width min_gap meets
// them. Real maps (OpenStreetMap above all) draw terraced houses as touching footprints,
// building parts beside their buildings, and sheds a few centimetres from a wall; the
// walls they share or the slits between them are neither boundary anyone can scan nor
// free space anyone can stand in. Clusters of footprints closer than min_gap are closed
// morphologically (grown by min_gap / 2, united, shrunk back), so that both the planner
// and the simulated scene see one block.
#include <algorithm>
#include <cmath>

#include "site_map_bg.hpp"
#include "site_map_internal.hpp"

namespace vantage {

using namespace site_map_detail;

namespace {

bool blocks(const MapFeature& f) {
  return f.kind == FeatureKind::building || f.kind == FeatureKind::obstacle;
}

BMulti buffered(const BMulti& shape, double distance) {
  namespace bs = bg::strategy::buffer;
  BMulti out;
  // Mitred joins keep the corners of buildings square through the grow and the shrink.
  bg::buffer(shape, out, bs::distance_symmetric<double>(distance), bs::side_straight(), bs::join_miter(4.0),
             bs::end_flat(), bs::point_square());
  return out;
}

/// Whether `shape` is a valid polygon set whose pieces each pass the reader's checks and
/// that holds every member (a footprint may not stick out of its block).
bool sound(const BMulti& shape, const std::vector<BPolygon>& members) {
  if (shape.empty() || !bg::is_valid(shape)) return false;
  for (const BPolygon& piece : shape) {
    Polygon2 p = from_bg(piece);
    if (check_and_orient(p)) return false;
  }
  for (const BPolygon& m : members) {
    BMulti outside;
    bg::difference(m, shape, outside);
    if (bg::area(outside) > 1e-6 * std::max(1.0, bg::area(m))) return false;
  }
  return true;
}

/// The closing of a cluster's union; the plain union when the closing is not sound
/// (Boost's buffer is not robust on every input); empty when neither is. Where a union
/// touches itself in a point (two houses meeting corner to corner round a yard), Boost
/// calls it invalid: the union grown by a millimetre is tried then, and last the members
/// grown by half the gap.
BMulti closed_union(const std::vector<BPolygon>& members, double min_gap) {
  constexpr double kWeld = 1e-3;  // metres
  std::vector<BMulti> parts;
  for (const BPolygon& p : members) parts.push_back(BMulti{p});
  const BMulti united = union_all(parts);
  const BMulti welded = buffered(united, kWeld);
  if (min_gap > 0) {
    std::vector<BMulti> grown;
    for (const BMulti& p : parts) grown.push_back(buffered(p, min_gap / 2));
    const BMulti closed = buffered(union_all(std::move(grown)), -min_gap / 2);
    // The closing must hold every member: the shrink can cut a mitre a hair short.
    for (const BMulti* with : {&united, &welded}) {
      BMulti with_members;
      bg::union_(closed, *with, with_members);
      if (sound(with_members, members) && with_members.size() <= united.size()) return with_members;
    }
  }
  if (sound(united, members) && (min_gap <= 0 || united.size() == 1)) return united;
  if (sound(welded, members) && (min_gap <= 0 || welded.size() == 1)) return welded;
  // Last: the members grown by half the gap, united (a block a little fatter than its
  // footprints, the same in the planner's map and the scene).
  if (min_gap > 0) {
    std::vector<BMulti> grown;
    for (const BMulti& p : parts) grown.push_back(buffered(p, min_gap / 2));
    if (const BMulti dilated = union_all(std::move(grown)); sound(dilated, members)) return dilated;
  }
  return sound(united, members) ? united : BMulti{};
}

}  // namespace

std::size_t dissolve_footprints(SiteMap& map, double min_gap) {
  if (!std::isfinite(min_gap) || min_gap < 0)
    throw bad_input("dissolve_footprints: min_gap must be a finite distance >= 0 m, got " +
                    std::to_string(min_gap));
  std::vector<MapFeature>& features = map.features;
  std::vector<BPolygon> shapes;
  // Pairs closer than min_gap (touching and overlapping ones: distance 0).
  const double reach = std::max(min_gap, 1e-6);
  const std::vector<std::vector<std::size_t>> groups = group_blockers(
      features, shapes, reach, [&](const BPolygon& a, const BPolygon& b) { return bg::distance(a, b) < reach; });

  std::vector<MapFeature> out;
  std::size_t blocks_made = 0, footprints_in = 0;
  for (std::size_t i = 0; i < features.size(); ++i) {
    const std::vector<std::size_t>& group = groups[i];
    if (!blocks(features[i]) || group.size() == 1) {
      out.push_back(std::move(features[i]));
      continue;
    }
    if (group.empty()) continue;  // dissolved into its group's first feature
    MapFeature block = features[i];
    block.parts.clear();
    std::vector<BPolygon> members;
    for (std::size_t k : group) {
      const MapFeature& f = features[k];
      members.push_back(shapes[k]);
      if (f.kind == FeatureKind::building) block.kind = FeatureKind::building;
      if (f.height && (!block.height || *f.height > *block.height)) block.height = f.height;
      for (FootprintPart& part : parts_of(f)) block.parts.push_back(std::move(part));
    }
    const BMulti shape = closed_union(members, min_gap);
    if (shape.empty()) {  // no sound union: the footprints stay as they were
      for (std::size_t k : group) out.push_back(std::move(features[k]));
      continue;
    }
    ++blocks_made;
    footprints_in += block.parts.size();
    for (const BPolygon& piece : shape) {
      MapFeature b = block;
      b.polygon = from_bg(piece);
      if (shape.size() > 1)  // each piece keeps the footprints inside it
        std::erase_if(b.parts, [&](const FootprintPart& p) {
          BMulti common;
          bg::intersection(to_bg(p.polygon), piece, common);
          return bg::area(common) < 0.5 * area(p.polygon);
        });
      check_and_orient(b.polygon);  // orientation only: sound() checked the rest
      out.push_back(std::move(b));
    }
  }
  features = std::move(out);
  if (blocks_made > 0) {
    char gap[32];
    std::snprintf(gap, sizeof gap, "%.2f", min_gap);
    map.warnings.push_back(located({.file = map.source_path},
                                   std::to_string(footprints_in) +
                                       " footprints that touch, overlap or stand closer than " + gap +
                                       " m dissolved into " + std::to_string(blocks_made) + " blocks"));
  }
  return blocks_made;
}

}  // namespace vantage
