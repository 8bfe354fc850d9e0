// OSM XML crop on pugixml, the "complete_ways" strategy of `osmium extract` plus
// whole multipolygons (its "smart" strategy for them): see site_map_crop.hpp. The
// kept elements are the input's own DOM nodes, so their order, attributes and tags
// are unchanged; only the indentation is pugixml's.
#include <pugixml.hpp>

#include <charconv>
#include <sstream>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "site_map_crop_internal.hpp"
#include "site_map_internal.hpp"

namespace vantage::site_map_detail {

namespace {

using IdSet = std::unordered_set<std::int64_t>;

std::int64_t id_of(const pugi::xml_node& e) { return e.attribute("id").as_llong(); }

bool has_tag(const pugi::xml_node& e, const char* key, const char* value) {
  for (const pugi::xml_node t : e.children("tag"))
    if (std::string_view(t.attribute("k").value()) == key &&
        std::string_view(t.attribute("v").value()) == value)
      return true;
  return false;
}

// The shortest fixed-point text that reads back as v: the box exactly as given.
std::string format_degrees(double v) {
  char text[64];
  const auto [end, ec] = std::to_chars(text, text + sizeof text, v, std::chars_format::fixed);
  return ec == std::errc() ? std::string(text, end) : std::to_string(v);
}

// A <bounds> element holding exactly the box, where the input had one, else before
// the first node, way or relation.
void set_bounds(pugi::xml_node osm, const CropBox& box) {
  pugi::xml_node bounds = osm.child("bounds");
  if (!bounds) {
    pugi::xml_node first;
    for (const pugi::xml_node e : osm.children()) {
      const std::string_view name = e.name();
      if (name == "node" || name == "way" || name == "relation") {
        first = e;
        break;
      }
    }
    bounds = first ? osm.insert_child_before("bounds", first) : osm.append_child("bounds");
  }
  while (bounds.first_attribute()) bounds.remove_attribute(bounds.first_attribute());
  bounds.append_attribute("minlat") = format_degrees(box.y0).c_str();
  bounds.append_attribute("minlon") = format_degrees(box.x0).c_str();
  bounds.append_attribute("maxlat") = format_degrees(box.y1).c_str();
  bounds.append_attribute("maxlon") = format_degrees(box.x1).c_str();
}

}  // namespace

CroppedText crop_osm(const std::string& text, const std::string& path, const CropBox& box) {
  pugi::xml_document doc;
  const unsigned options = pugi::parse_default | pugi::parse_declaration | pugi::parse_comments;
  if (!doc.load_buffer(text.data(), text.size(), options))
    throw bad_input("XML syntax error", {.file = path});  // read_site_map parsed it already
  pugi::xml_node osm = doc.child("osm");
  CroppedText out;

  // Pass 1: which nodes lie inside, and which of those carry tags.
  IdSet inside, kept_nodes;
  for (const pugi::xml_node e : osm.children("node")) {
    const auto lat = parse_number(e.attribute("lat").value());
    const auto lon = parse_number(e.attribute("lon").value());
    if (!lat || !lon) continue;
    extend(out.extent, *lon, *lat);
    if (!box.contains(*lon, *lat)) continue;
    inside.insert(id_of(e));
    if (e.child("tag")) kept_nodes.insert(id_of(e));
  }

  // Pass 2: ways with a node inside, whole.
  std::unordered_map<std::int64_t, pugi::xml_node> ways;
  IdSet kept_ways;
  auto keep_way = [&](const pugi::xml_node& way) {
    kept_ways.insert(id_of(way));
    for (const pugi::xml_node nd : way.children("nd"))
      kept_nodes.insert(nd.attribute("ref").as_llong());
  };
  for (const pugi::xml_node e : osm.children("way")) {
    ways.emplace(id_of(e), e);
    for (const pugi::xml_node nd : e.children("nd"))
      if (inside.count(nd.attribute("ref").as_llong())) {
        keep_way(e);
        break;
      }
  }

  // Pass 3: relations with a kept member, until none is added (a relation of
  // relations follows its kept member, wherever the two are in the file).
  const std::vector<pugi::xml_node> relations(osm.children("relation").begin(),
                                              osm.children("relation").end());
  IdSet kept_relations;
  for (bool added = true; added;) {
    added = false;
    for (const pugi::xml_node r : relations) {
      if (kept_relations.count(id_of(r))) continue;
      for (const pugi::xml_node m : r.children("member")) {
        const std::string_view type = m.attribute("type").value();
        const std::int64_t ref = m.attribute("ref").as_llong();
        const IdSet& kept = type == "node"  ? kept_nodes
                            : type == "way" ? kept_ways
                                            : kept_relations;
        if (kept.count(ref)) {
          kept_relations.insert(id_of(r));
          added = true;
          break;
        }
      }
    }
  }
  // Kept multipolygons keep all their member ways, so that their rings close.
  for (const pugi::xml_node r : relations) {
    if (!kept_relations.count(id_of(r)) || !has_tag(r, "type", "multipolygon")) continue;
    for (const pugi::xml_node m : r.children("member")) {
      if (std::string_view(m.attribute("type").value()) != "way") continue;
      const auto it = ways.find(m.attribute("ref").as_llong());
      if (it != ways.end()) keep_way(it->second);
    }
  }

  // Drop the rest; everything that is not a node, way or relation stays.
  for (pugi::xml_node e = osm.first_child(); e;) {
    const pugi::xml_node next = e.next_sibling();
    const std::string_view name = e.name();
    const IdSet* kept = nullptr;
    std::size_t* count = nullptr;
    if (name == "node") {
      kept = &kept_nodes;
      count = &out.nodes;
    } else if (name == "way") {
      kept = &kept_ways;
      count = &out.ways;
    } else if (name == "relation") {
      kept = &kept_relations;
      count = &out.relations;
    }
    if (kept && kept->count(id_of(e))) ++*count;
    else if (kept) osm.remove_child(e);
    e = next;
  }
  set_bounds(osm, box);

  std::ostringstream xml;
  doc.save(xml, " ", pugi::format_indent, pugi::encoding_utf8);
  out.text = std::move(xml).str();
  return out;
}

}  // namespace vantage::site_map_detail
