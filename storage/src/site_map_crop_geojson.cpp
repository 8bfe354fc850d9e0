// GeoJSON crop on nlohmann::ordered_json, so that every member keeps its place: see
// site_map_crop.hpp. The output has one feature per line.
#include <nlohmann/json.hpp>

#include "site_map_crop_internal.hpp"
#include "site_map_internal.hpp"

namespace vantage::site_map_detail {

namespace {

using json = nlohmann::ordered_json;

// Calls f(x, y) for every position under a geometry's coordinates, however deep.
template <typename F>
void for_each_position(const json& coords, F&& f) {
  if (!coords.is_array()) return;
  if (coords.size() >= 2 && coords[0].is_number() && coords[1].is_number()) {
    f(coords[0].get<double>(), coords[1].get<double>());
    return;
  }
  for (const json& c : coords) for_each_position(c, f);
}

template <typename F>
void for_each_vertex(const json& geometry, F&& f) {
  if (!geometry.is_object()) return;
  if (const auto it = geometry.find("coordinates"); it != geometry.end()) for_each_position(*it, f);
  if (const auto it = geometry.find("geometries"); it != geometry.end() && it->is_array())
    for (const json& g : *it) for_each_vertex(g, f);
}

}  // namespace

CroppedText crop_geojson(const std::string& text, const std::string& path, const CropBox& box) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {
    // read_site_map() accepted the file, so this is JSON it reads leniently (NaN in a
    // geometry it skips); a crop would have to change those values.
    throw bad_input(std::string("cannot crop this GeoJSON: ") + e.what(), {.file = path});
  }
  CroppedText out;
  std::string features = "[";
  for (const json& feature : doc["features"]) {
    bool inside = false;
    if (feature.is_object())
      if (const auto g = feature.find("geometry"); g != feature.end())
        for_each_vertex(*g, [&](double x, double y) {
          extend(out.extent, x, y);
          inside = inside || box.contains(x, y);
        });
    if (!inside) continue;
    features += out.features++ == 0 ? "\n" : ",\n";
    features += feature.dump();
  }
  features += "\n]";

  std::string result = "{";
  bool first = true;
  for (const auto& [key, value] : doc.items()) {
    result += first ? "" : ",";
    first = false;
    result += json(key).dump() + ":";
    if (key == "features") result += features;
    else if (key == "bbox") result += json::array({box.x0, box.y0, box.x1, box.y1}).dump();
    else result += value.dump();
  }
  out.text = result + "}\n";
  return out;
}

}  // namespace vantage::site_map_detail
