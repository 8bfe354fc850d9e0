// vantage map crop: cut a mission-size site out of a large OpenStreetMap extract (or a
// GeoJSON map), whole buildings and multipolygons, in the input's own format. The
// cropping itself is storage's crop_site_map() (site_map_crop.hpp).
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "run_support.hpp"
#include "vantage/storage/site_map_crop.hpp"

namespace vantage::cli {

namespace {

struct MapCropArgs {
  std::string map, bbox, output;
  bool json = false;
};

int run_crop(const MapCropArgs& a) {
  const CropBox box = parse_crop_box(a.bbox);
  const SiteMapCropResult r = crop_site_map(a.map, box, a.output);
  for (const std::string& w : r.warnings) warn(w);
  if (a.json) {
    nlohmann::json j{{"input", a.map},
                     {"output", a.output},
                     {"format", r.osm ? "osm" : "geojson"},
                     {"bbox", {box.x0, box.y0, box.x1, box.y1}},
                     {"buildings", r.buildings},
                     {"input_buildings", r.input_buildings},
                     {"warnings", r.warnings}};
    if (r.osm) {
      j["ways"] = r.ways;
      j["relations"] = r.relations;
      j["nodes"] = r.nodes;
    } else {
      j["features"] = r.features;
    }
    std::cout << j.dump() << "\n";
    return 0;
  }
  if (r.osm)
    std::printf("%s: %zu buildings (of %zu) in %s: %zu ways, %zu relations, %zu nodes\n",
                a.output.c_str(), r.buildings, r.input_buildings, box.to_string().c_str(), r.ways,
                r.relations, r.nodes);
  else
    std::printf("%s: %zu buildings (of %zu) in %s: %zu features\n", a.output.c_str(),
                r.buildings, r.input_buildings, box.to_string().c_str(), r.features);
  return 0;
}

}  // namespace

void add_map_crop_command(CLI::App& map) {
  auto args = std::make_shared<MapCropArgs>();
  CLI::App* crop = map.add_subcommand(
      "crop",
      "Cut the features near a box out of a site map, whole, into a smaller map of the same "
      "format (OSM XML in, OSM XML out; GeoJSON in, GeoJSON out)");
  crop->footer(
      "OSM: keeps every way with a node inside the box with all its nodes, every relation with "
      "a kept member (multipolygons with all their member ways), and tagged nodes inside; "
      "writes the box as <bounds>. GeoJSON: keeps every feature with a vertex inside. The "
      "output is written atomically; an empty crop (no building) is an error.");
  crop->add_option("MAP", args->map, "Site map to crop: .osm XML or .geojson/.json")
      ->required();
  crop->add_option("--bbox", args->bbox,
                   "Box to keep, LON0,LAT0,LON1,LAT1 (west,south,east,north, degrees) for OSM "
                   "and lon/lat GeoJSON; for a GeoJSON map in local metres x0,y0,x1,y1 in "
                   "the map's metres. Inclusive: a vertex on an edge is inside")
      ->required();
  crop->add_option("-o,--output", args->output,
                   "Cropped map to write (same format as MAP; not MAP itself; its folder must "
                   "exist)")
      ->required();
  crop->add_flag("--json", args->json, "Print one JSON summary object on stdout");
  add_command(crop, [args] { return run_crop(*args); });
}

}  // namespace vantage::cli
