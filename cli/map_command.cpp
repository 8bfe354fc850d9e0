// vantage map info: read a site map (GeoJSON or OSM XML) and summarise it, so that a
// user can check a map before planning on it. `map crop` is in map_crop_command.cpp.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "run_support.hpp"
#include "vantage/storage/site_map_io.hpp"

namespace vantage::cli {

namespace {

struct MapInfoArgs {
  std::string map;
  std::string crs;  // empty: detect
  double site_margin = SiteMapReadOptions{}.site_margin;
  bool json = false;
};

struct Summary {
  std::size_t buildings = 0, obstacles = 0, sites = 0, keepouts = 0, regions = 0;
  std::size_t vertices = 0;
  double building_area = 0, site_area = 0, free_area = 0;
  bool site_generated = false;
};

Summary summarise(const SiteMap& map) {
  Summary s;
  for (const MapFeature& f : map.features) {
    s.vertices += f.polygon.outer.size();
    for (const Ring2& hole : f.polygon.holes) s.vertices += hole.size();
    switch (f.kind) {
      case FeatureKind::building:
        ++s.buildings;
        s.building_area += area(f.polygon);
        break;
      case FeatureKind::obstacle: ++s.obstacles; break;
      case FeatureKind::site:
        ++s.sites;
        s.site_area += area(f.polygon);
        s.site_generated = s.site_generated || f.generated;
        break;
      case FeatureKind::keepout: ++s.keepouts; break;
      case FeatureKind::region: ++s.regions; break;
    }
  }
  s.free_area = free_area(map);
  return s;
}

int run_info(const MapInfoArgs& a) {
  SiteMapReadOptions options;
  if (!a.crs.empty()) options.crs = crs_from_string(a.crs);
  options.site_margin = a.site_margin;
  const SiteMap map = read_site_map(a.map, options);
  const Summary s = summarise(map);
  for (const std::string& w : map.warnings) warn(w);
  if (a.json) {
    nlohmann::json j{{"features", map.features.size()},
                     {"buildings", s.buildings},
                     {"obstacles", s.obstacles},
                     {"sites", s.sites},
                     {"keepouts", s.keepouts},
                     {"regions", s.regions},
                     {"vertices", s.vertices},
                     {"crs", to_string(map.frame.crs)},
                     {"site_area_m2", s.site_area},
                     {"site_generated", s.site_generated},
                     {"building_area_m2", s.building_area},
                     {"free_area_m2", s.free_area},
                     {"warnings", map.warnings}};
    if (map.frame.crs == MapFrame::Crs::wgs84)
      j["origin_lon_lat"] = {map.frame.origin_lon, map.frame.origin_lat};
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::printf("map:       %s\n", a.map.c_str());
  if (map.frame.crs == MapFrame::Crs::wgs84)
    std::printf("crs:       wgs84 lon/lat%s, local frame centred on lon %.7f lat %.7f\n",
                a.crs.empty() ? " (detected)" : "", map.frame.origin_lon, map.frame.origin_lat);
  else
    std::printf("crs:       local metres%s\n", a.crs.empty() ? " (detected)" : "");
  std::printf("features:  %zu (building %zu, obstacle %zu, keepout %zu, region %zu, site %zu%s)\n",
              map.features.size(), s.buildings, s.obstacles, s.keepouts, s.regions, s.sites,
              s.site_generated ? ", made from the bounding box" : "");
  std::printf("vertices:  %zu\n", s.vertices);
  std::printf("buildings: %.1f m2 footprint\n", s.building_area);
  std::printf("site:      %.1f m2, of which free space %.1f m2\n", s.site_area, s.free_area);
  if (!map.warnings.empty()) std::printf("warnings:  %zu (on stderr)\n", map.warnings.size());
  return 0;
}

}  // namespace

void register_map_command(CLI::App& app, const GlobalOptions& globals) {
  (void)globals;
  CLI::App* map =
      app.add_subcommand("map", "Inspect and crop site maps (GeoJSON, OpenStreetMap XML)");
  map->require_subcommand(1);

  auto args = std::make_shared<MapInfoArgs>();
  CLI::App* info = map->add_subcommand(
      "info", "Read a site map, check it, and print its features, areas and CRS");
  info->add_option("MAP", args->map, "Site map: .geojson/.json FeatureCollection or .osm XML")
      ->required();
  info->add_option("--crs", args->crs,
                   "Coordinates of the map: local (metres) or wgs84 (lon/lat degrees); "
                   "default: detected from the values")
      ->check(CLI::IsMember({"local", "wgs84"}));
  info->add_option("--site-margin", args->site_margin,
                   "When the map has no site feature, grow the features' bounding box by this "
                   "much to make one (metres)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  info->add_flag("--json", args->json, "Print one JSON summary object on stdout");
  add_command(info, [args] { return run_info(*args); });
  add_map_crop_command(*map);
}

}  // namespace vantage::cli
