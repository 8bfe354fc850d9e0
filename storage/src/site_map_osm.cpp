// OpenStreetMap XML (API 0.6, as exported by openstreetmap.org, JOSM or Overpass) on
// pugixml: closed ways and multipolygon relations tagged building=* become buildings,
// closed barrier=wall|fence ways obstacles. Rings of a relation are assembled from
// its member ways, which may each hold only part of a ring, in either direction.
#include <pugixml.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <unordered_set>

#include "site_map_internal.hpp"
#include "vantage/storage/polygon2.hpp"

namespace vantage::site_map_detail {

namespace {

using NodeIds = std::vector<std::int64_t>;

std::string tag(const pugi::xml_node& element, const char* key) {
  for (const pugi::xml_node t : element.children("tag"))
    if (std::string_view(t.attribute("k").value()) == key) return t.attribute("v").value();
  return "";
}

bool is_building(const pugi::xml_node& element) {
  const std::string b = tag(element, "building");
  return !b.empty() && b != "no";
}

bool is_barrier(const pugi::xml_node& element) {
  const std::string b = tag(element, "barrier");
  return b == "wall" || b == "fence";
}

// An OSM id or reference: a whole decimal number, as the API writes it (JOSM gives
// new objects negative ids). pugixml's as_llong() would read "", "12abc" and "1e3" as
// 0, 12 and 1: ways without ids would share way 0 and be merged into one ring.
std::optional<std::int64_t> parse_id(const pugi::xml_attribute& a) {
  const std::string_view text = a.value();
  std::int64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (!a || text.empty() || ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

class OsmReader {
 public:
  OsmReader(const std::string& text, const std::string& path, ParsedMap& out)
      : text_(text), path_(path), out_(out) {}

  void read(const pugi::xml_node& osm) {
    std::unordered_set<std::int64_t> claimed;  // outer ways of building relations
    for (const pugi::xml_node e : osm.children()) {
      const std::string_view name = e.name();
      if (name != "node" && name != "way" && name != "relation") continue;
      const std::int64_t id = id_of(e);
      if (name == "node") {
        const auto lat = parse_number(e.attribute("lat").value());
        const auto lon = parse_number(e.attribute("lon").value());
        const double nan = std::numeric_limits<double>::quiet_NaN();
        if (!nodes_.emplace(id, lat && lon ? Point2(*lon, *lat) : Point2(nan, nan)).second)
          fail(e, "node " + std::to_string(id) + " appears twice (OSM ids are unique per type)");
      } else if (name == "way") {
        const auto [it, added] = ways_.try_emplace(id);
        if (!added) fail(e, "way " + std::to_string(id) + " appears twice (OSM ids are unique per type)");
        for (const pugi::xml_node nd : e.children("nd")) it->second.push_back(ref_of(nd, e));
      } else if (!relations_.insert(id).second) {
        fail(e, "relation " + std::to_string(id) + " appears twice (OSM ids are unique per type)");
      } else if (tag(e, "type") == "multipolygon" && is_building(e)) {
        for (const pugi::xml_node m : e.children("member"))
          if (std::string_view(m.attribute("type").value()) == "way" &&
              std::string_view(m.attribute("role").value()) != "inner")
            claimed.insert(ref_of(m, e));
      }
    }
    std::int64_t index = 0, open_barriers = 0;
    for (const pugi::xml_node e : osm.children()) {
      const std::string_view name = e.name();
      if (name != "way" && name != "relation") continue;
      MapFeature proto;
      proto.source_index = index++;
      const std::int64_t id = id_of(e);
      proto.id = std::string(name) + "/" + std::to_string(id);
      proto.name = tag(e, "name");
      if (name == "way") {
        const bool building = is_building(e) && !claimed.count(id);
        if (!building && !is_barrier(e)) continue;
        proto.kind = building ? FeatureKind::building : FeatureKind::obstacle;
        const NodeIds& refs = ways_[id];
        if (refs.size() < 4 || refs.front() != refs.back()) {
          if (building) warn(proto, "building way is not closed; skipped");
          else ++open_barriers;
          continue;
        }
        proto.height = height(e, proto);
        if (auto ring = resolve(refs, proto)) {
          proto.polygon.outer = std::move(*ring);
          out_.features.push_back(std::move(proto));
          out_.parts.emplace_back();
        }
      } else if (tag(e, "type") == "multipolygon" && is_building(e)) {
        proto.kind = FeatureKind::building;
        proto.height = height(e, proto);
        read_relation(e, proto);
      }
    }
    if (open_barriers > 0)
      out_.warnings.push_back(located({.file = path_}, std::to_string(open_barriers) +
                                      " barrier ways that are lines, not closed rings, skipped"));
  }

 private:
  [[noreturn]] void fail(const pugi::xml_node& e, const std::string& what) const {
    const TextPosition pos = text_position(text_, static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, e.offset_debug())));
    throw bad_input(what, {.file = path_, .line = pos.line});
  }

  std::int64_t id_of(const pugi::xml_node& e) const {
    const auto id = parse_id(e.attribute("id"));
    if (!id)
      fail(e, std::string("<") + e.name() + "> has " +
                  (e.attribute("id") ? "id '" + std::string(e.attribute("id").value()) + "', not a whole number"
                                     : std::string("no id")));
    return *id;
  }

  // The ref of an <nd> or <member> of element e.
  std::int64_t ref_of(const pugi::xml_node& child, const pugi::xml_node& e) const {
    const auto ref = parse_id(child.attribute("ref"));
    if (!ref)
      fail(child, std::string(e.name()) + " " + std::to_string(id_of(e)) + ": <" + child.name() +
                      "> has " +
                      (child.attribute("ref") ? "ref '" + std::string(child.attribute("ref").value()) +
                                                    "', not a whole number"
                                              : std::string("no ref")));
    return *ref;
  }

  void warn(const MapFeature& f, const std::string& what) {
    out_.warnings.push_back(located(feature_location(path_, f), what));
  }

  std::optional<double> height(const pugi::xml_node& e, const MapFeature& f) {
    if (const std::string h = tag(e, "height"); !h.empty()) {
      if (auto metres = parse_height(h)) return metres;
      warn(f, "height '" + h + "' is not a number of metres; ignored");
    }
    if (const std::string l = tag(e, "building:levels"); !l.empty()) {
      if (auto levels = parse_number(l); levels && *levels >= 0) return *levels * 3.0;
      warn(f, "building:levels '" + l + "' is not a number; ignored");
    }
    return std::nullopt;
  }

  // A closed ring of node ids to lon/lat points without the closing vertex.
  std::optional<Ring2> resolve(const NodeIds& refs, const MapFeature& f) {
    Ring2 ring;
    for (std::size_t i = 0; i + 1 < refs.size(); ++i) {
      const auto it = nodes_.find(refs[i]);
      if (it == nodes_.end() || !std::isfinite(it->second.x())) {
        warn(f, "node " + std::to_string(refs[i]) +
                    (it == nodes_.end() ? " is not in the file" : " has no valid lat/lon") +
                    "; skipped");
        return std::nullopt;
      }
      ring.push_back(it->second);
    }
    if (clean_ring(ring) < 3) {
      warn(f, "ring has fewer than 3 distinct vertices; skipped");
      return std::nullopt;
    }
    return ring;
  }

  // Joins ways end to end into closed rings; nullopt when some chain stays open.
  std::optional<std::vector<NodeIds>> assemble(std::vector<const NodeIds*> parts,
                                               const MapFeature& f, const char* role) {
    std::vector<NodeIds> rings;
    std::vector<bool> used(parts.size(), false);
    for (std::size_t s = 0; s < parts.size(); ++s) {
      if (used[s] || parts[s]->size() < 2) continue;
      used[s] = true;
      NodeIds ring = *parts[s];
      while (ring.front() != ring.back()) {
        bool extended = false;
        for (std::size_t k = 0; k < parts.size() && !extended; ++k) {
          const NodeIds& p = *parts[k];
          if (used[k] || p.size() < 2) continue;
          if (p.front() == ring.back()) ring.insert(ring.end(), p.begin() + 1, p.end());
          else if (p.back() == ring.back()) ring.insert(ring.end(), p.rbegin() + 1, p.rend());
          else continue;
          used[k] = extended = true;
        }
        if (!extended) {
          warn(f, std::string(role) + " ring does not close: no member way continues it at node " +
                      std::to_string(ring.back()) + "; skipped");
          return std::nullopt;
        }
      }
      rings.push_back(std::move(ring));
    }
    return rings;
  }

  void read_relation(const pugi::xml_node& e, MapFeature& proto) {
    std::vector<const NodeIds*> outer_parts, inner_parts;
    for (const pugi::xml_node m : e.children("member")) {
      if (std::string_view(m.attribute("type").value()) != "way") continue;
      const std::int64_t ref = ref_of(m, e);
      const std::string_view role = m.attribute("role").value();
      const auto it = ways_.find(ref);
      if (it == ways_.end()) {
        warn(proto, "member way/" + std::to_string(ref) +
                        " is not in the file (an incomplete export?); skipped");
        return;
      }
      (role == "inner" ? inner_parts : outer_parts).push_back(&it->second);
    }
    const auto outers = assemble(outer_parts, proto, "outer");
    const auto inners = assemble(inner_parts, proto, "inner");
    if (!outers || !inners) return;
    if (outers->empty()) return warn(proto, "multipolygon has no outer ring; skipped");
    std::vector<Polygon2> polygons;
    for (const NodeIds& ids : *outers) {
      auto ring = resolve(ids, proto);
      if (!ring) return;
      polygons.push_back({std::move(*ring), {}});
    }
    for (const NodeIds& ids : *inners) {
      auto ring = resolve(ids, proto);
      if (!ring) return;
      // Ray crossing in lon/lat: enough to tell which outer ring holds a hole.
      auto holder = std::find_if(polygons.begin(), polygons.end(),
                                 [&](const Polygon2& p) { return in_ring(p.outer, ring->front()); });
      if (holder == polygons.end()) {
        warn(proto, "inner ring lies in no outer ring; ignored");
        continue;
      }
      holder->holes.push_back(std::move(*ring));
    }
    for (std::size_t k = 0; k < polygons.size(); ++k) {
      MapFeature feature = proto;
      feature.polygon = std::move(polygons[k]);
      out_.features.push_back(std::move(feature));
      out_.parts.push_back(polygons.size() > 1 ? "polygon " + std::to_string(k) +
                                                     " of the multipolygon: "
                                               : "");
    }
  }

  const std::string& text_;
  const std::string& path_;
  ParsedMap& out_;
  std::unordered_map<std::int64_t, Point2> nodes_;
  std::unordered_map<std::int64_t, NodeIds> ways_;
  std::unordered_set<std::int64_t> relations_;
};

}  // namespace

ParsedMap parse_osm(const std::string& text, const std::string& path) {
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_buffer(text.data(), text.size());
  if (!parsed) {
    const TextPosition pos = text_position(text, static_cast<std::size_t>(parsed.offset));
    throw bad_input("XML syntax error at column " + std::to_string(pos.column) + ": " +
                        parsed.description(),
                    {.file = path, .line = pos.line});
  }
  const pugi::xml_node osm = doc.child("osm");
  if (!osm)
    throw bad_input("not an OpenStreetMap XML file (no <osm> root element)", {.file = path});
  ParsedMap out;
  out.always_wgs84 = true;
  out.lenient_geometry = true;
  OsmReader(text, path, out).read(osm);
  return out;
}

}  // namespace vantage::site_map_detail
