// GeoJSON (RFC 7946) FeatureCollections of site-map features, on nlohmann::json.
#include <nlohmann/json.hpp>

#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>

#include "site_map_internal.hpp"
#include "vantage/storage/json_limits.hpp"

namespace vantage::site_map_detail {

namespace {

using nlohmann::json;

constexpr const char* kKinds = "building|obstacle|site|keepout|region";

// JSON has no NaN or infinity, but Python's json module writes NaN, Infinity and
// -Infinity, and a literal like 1e999 overflows. Quote such tokens outside strings
// so that the parse succeeds and the coordinate check names the feature; `shifts`
// records where two bytes were added, to map parse-error offsets back.
std::string quote_non_finite(const std::string& text, std::vector<std::size_t>& shifts) {
  std::string out;
  out.reserve(text.size());
  bool in_string = false;
  for (std::size_t i = 0; i < text.size();) {
    const char c = text[i];
    if (in_string) {
      out += c;
      if (c == '\\' && i + 1 < text.size()) out += text[++i];
      else if (c == '"') in_string = false;
      ++i;
      continue;
    }
    std::size_t end = i;
    if (c == '-' || c == '+' || c == 'N' || c == 'I' || std::isdigit(static_cast<unsigned char>(c)))
      while (end < text.size() && (std::isalnum(static_cast<unsigned char>(text[end])) ||
                                   text[end] == '-' || text[end] == '+' || text[end] == '.'))
        ++end;
    if (end == i) {
      in_string = c == '"';
      out += c;
      ++i;
      continue;
    }
    const std::string token = text.substr(i, end - i);
    bool quote = token == "NaN" || token == "Infinity" || token == "-Infinity";
    if (!quote) {
      char* stop = nullptr;
      const double v = std::strtod(token.c_str(), &stop);
      quote = *stop == '\0' && !std::isfinite(v);
    }
    if (quote) {
      shifts.push_back(i);
      out += '"' + token + '"';
    } else {
      out += token;
    }
    i = end;
  }
  return out;
}

json parse_json(const std::string& text, const std::string& path) {
  check_json_depth(text, path);
  std::vector<std::size_t> shifts;
  const std::string quoted = quote_non_finite(text, shifts);
  try {
    return json::parse(quoted);
  } catch (const json::parse_error& e) {
    std::size_t offset = e.byte > 0 ? e.byte - 1 : 0;
    std::size_t added = 0;
    for (std::size_t s : shifts)
      if (s + added < offset) added += 2;
    offset = std::min(offset - std::min(offset, added), text.size());
    const TextPosition pos = text_position(text, offset);
    // nlohmann's message repeats the position; keep its reason only.
    std::string reason = e.what();
    const std::size_t column = reason.find("column ");
    const std::size_t colon = reason.find(": ", column == std::string::npos ? 0 : column);
    if (colon != std::string::npos) reason = reason.substr(colon + 2);
    throw bad_input("JSON syntax error at column " + std::to_string(pos.column) + ": " + reason,
                    {.file = path, .line = pos.line});
  } catch (const json::exception& e) {
    throw bad_input(std::string("JSON error: ") + e.what(), {.file = path});
  }
}

// A member of an object, or null when absent, without copying it.
const json& member(const json& object, const char* key) {
  static const json null_value;
  if (!object.is_object()) return null_value;
  const auto it = object.find(key);
  return it == object.end() ? null_value : *it;
}

std::string describe(const json& j) {
  std::string d = j.dump();
  return d.size() > 40 ? d.substr(0, 37) + "..." : d;
}

// One feature being read: where it is, for errors and warnings.
struct FeatureReader {
  const std::string& path;
  MapFeature proto;  // kind, id, name, height, source_index
  std::string part;  // "polygon 2 of the MultiPolygon: " for a MultiPolygon's part

  [[noreturn]] void fail(const std::string& what) const {
    throw bad_input(part + what, feature_location(path, proto));
  }

  Point2 position(const json& p, const std::string& at) const {
    if (!p.is_array())
      fail(at + " must be a position [x, y], found " + describe(p) +
           " (coordinate arrays nested one level too shallow)");
    if (p.size() < 2) fail(at + " must be a position [x, y], found " + describe(p));
    std::array<double, 2> xy{};
    for (std::size_t k = 0; k < 2; ++k) {
      const json& v = p[k];
      const std::string here = at + "[" + std::to_string(k) + "]";
      if (v.is_array())
        fail(here + " is an array where a number belongs (coordinate arrays nested one "
                    "level too deep)");
      if (v.is_string()) {
        const std::string s = v.get<std::string>();
        char* stop = nullptr;
        const double d = std::strtod(s.c_str(), &stop);
        if (!s.empty() && *stop == '\0' && std::isnan(d)) fail(here + " is NaN");
        if (!s.empty() && *stop == '\0' && std::isinf(d)) fail(here + " is infinite (" + s + ")");
      }
      if (!v.is_number()) fail(here + " is not a number: " + describe(v));
      xy[k] = v.get<double>();
      if (!std::isfinite(xy[k])) fail(here + " is not finite");
    }
    return {xy[0], xy[1]};
  }

  Ring2 ring(const json& r, const std::string& at, const std::string& name) const {
    if (!r.is_array() || (!r.empty() && r[0].is_number()))
      fail(at + " must be a ring (an array of [x, y] positions), found " + describe(r) +
           " (coordinate arrays nested one level too shallow)");
    Ring2 out;
    for (std::size_t j = 0; j < r.size(); ++j)
      out.push_back(position(r[j], at + "[" + std::to_string(j) + "]"));
    if (out.size() >= 2 && out.front() != out.back())
      fail(name + " is not closed: its first position " + format_point(out.front()) +
           " differs from its last " + format_point(out.back()) +
           " (GeoJSON repeats the first position at the end)");
    if (!out.empty()) out.pop_back();
    const std::size_t distinct = clean_ring(out);
    if (distinct < 3)
      fail(name + " has " + std::to_string(distinct) +
           " distinct vertices; a polygon ring needs at least 3");
    return out;
  }

  Polygon2 polygon(const json& rings, const std::string& at) const {
    if (!rings.is_array() || rings.empty())
      fail(at + " must be a non-empty array of rings, found " + describe(rings));
    Polygon2 out;
    for (std::size_t i = 0; i < rings.size(); ++i) {
      const std::string name = i == 0 ? "outer ring" : "hole " + std::to_string(i);
      Ring2 r = ring(rings[i], at + "[" + std::to_string(i) + "]", name);
      if (i == 0) out.outer = std::move(r);
      else out.holes.push_back(std::move(r));
    }
    return out;
  }
};

std::string id_of(const json& feature) {
  const json* id = nullptr;
  if (feature.contains("id")) id = &feature["id"];
  else if (feature.contains("properties") && feature["properties"].is_object() &&
           feature["properties"].contains("id"))
    id = &feature["properties"]["id"];
  if (!id || id->is_null()) return "";
  if (id->is_string()) return id->get<std::string>();
  // Unsigned first: get<std::int64_t>() wraps 18446744073709551615 to -1.
  if (id->is_number_unsigned()) return std::to_string(id->get<std::uint64_t>());
  if (id->is_number_integer()) return std::to_string(id->get<std::int64_t>());
  return id->dump();
}

FeatureKind kind_of(const json& props, const FeatureReader& r) {
  if (!props.is_object() || !props.contains("kind"))
    r.fail(std::string("missing property 'kind' (") + kKinds + ")");
  const json& k = props["kind"];
  if (!k.is_string()) r.fail(std::string("property 'kind' must be a string (") + kKinds + ")");
  std::string s = k.get<std::string>();
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (s == "building") return FeatureKind::building;
  if (s == "obstacle") return FeatureKind::obstacle;
  if (s == "site") return FeatureKind::site;
  if (s == "keepout") return FeatureKind::keepout;
  if (s == "region") return FeatureKind::region;
  r.fail("unknown kind '" + k.get<std::string>() + "' (expected " + kKinds + ")");
}

void read_feature(const json& f, std::int64_t index, const std::string& path, ParsedMap& out) {
  FeatureReader r{path, {}, {}};
  r.proto.source_index = index;
  if (member(f, "type") != "Feature")
    r.fail("is not a GeoJSON Feature object: " + describe(f));
  r.proto.id = id_of(f);
  const json& geometry = member(f, "geometry");
  if (geometry.is_null()) {
    out.warnings.push_back(located(feature_location(path, r.proto), "no geometry; skipped"));
    return;
  }
  if (!geometry.is_object() || !geometry.contains("type") || !geometry["type"].is_string())
    r.fail("geometry has no 'type'");
  const std::string type = geometry["type"].get<std::string>();
  if (type == "Point" || type == "MultiPoint" || type == "LineString" ||
      type == "MultiLineString" || type == "GeometryCollection") {
    out.warnings.push_back(located(feature_location(path, r.proto),
                                   type + " geometry skipped (only Polygon and MultiPolygon "
                                          "features are read)"));
    return;
  }
  if (type != "Polygon" && type != "MultiPolygon") r.fail("unknown geometry type '" + type + "'");
  const json& props = member(f, "properties");
  r.proto.kind = kind_of(props, r);
  if (props.contains("name") && props["name"].is_string())
    r.proto.name = props["name"].get<std::string>();
  const bool blocks =
      r.proto.kind == FeatureKind::building || r.proto.kind == FeatureKind::obstacle;
  if (blocks && props.contains("height") && !props["height"].is_null()) {
    const json& h = props["height"];
    std::optional<double> metres;
    if (h.is_number()) metres = h.get<double>();
    else if (h.is_string()) metres = parse_height(h.get<std::string>());
    if (metres && std::isfinite(*metres) && *metres >= 0) r.proto.height = metres;
    else
      out.warnings.push_back(located(feature_location(path, r.proto),
                                     "height " + describe(h) + " is not a number of metres; "
                                     "ignored"));
  }
  if (!geometry.contains("coordinates")) r.fail(type + " geometry has no 'coordinates'");
  const json& coords = geometry["coordinates"];
  if (type == "Polygon") {
    MapFeature feature = r.proto;
    feature.polygon = r.polygon(coords, "coordinates");
    out.features.push_back(std::move(feature));
    out.parts.emplace_back();
    return;
  }
  if (!coords.is_array() || coords.empty())
    r.fail("MultiPolygon coordinates must be a non-empty array of polygons, found " +
           describe(coords));
  for (std::size_t k = 0; k < coords.size(); ++k) {
    r.part = coords.size() > 1 ? "polygon " + std::to_string(k) + " of the MultiPolygon: " : "";
    MapFeature feature = r.proto;
    feature.polygon = r.polygon(coords[k], "coordinates[" + std::to_string(k) + "]");
    out.features.push_back(std::move(feature));
    out.parts.push_back(r.part);
  }
}

}  // namespace

ParsedMap parse_geojson(const std::string& text, const std::string& path) {
  const json doc = parse_json(text, path);
  if (member(doc, "type") != "FeatureCollection")
    throw bad_input("not a GeoJSON FeatureCollection (top-level 'type' is " +
                        (doc.is_object() && doc.contains("type") ? describe(doc["type"])
                                                                 : std::string("missing")) +
                        ")",
                    {.file = path});
  if (!doc.contains("features") || !doc["features"].is_array())
    throw bad_input("the FeatureCollection has no 'features' array", {.file = path});
  ParsedMap out;
  const json& features = doc["features"];
  for (std::size_t i = 0; i < features.size(); ++i)
    read_feature(features[i], static_cast<std::int64_t>(i), path, out);
  return out;
}

}  // namespace vantage::site_map_detail
