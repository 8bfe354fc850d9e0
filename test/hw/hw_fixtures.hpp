#pragma once
// Small analytic scenes for the hw tests.
#include <memory>

#include "vantage/hw/scene.hpp"
#include "vantage/hw/site_scene.hpp"

namespace vantage::hw::test {

inline MapFeature building(const std::string& id, double x0, double y0, double x1, double y1,
                           double height) {
  MapFeature f;
  f.kind = FeatureKind::building;
  f.id = id;
  f.height = height;
  f.polygon.outer = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  return f;
}

/// Flat ground over [-extent, extent]^2 plus the given buildings.
inline std::shared_ptr<Scene> scene_with(const std::vector<MapFeature>& buildings,
                                         double extent = 60) {
  SiteMap map;
  MapFeature site;
  site.kind = FeatureKind::site;
  site.generated = true;
  site.polygon.outer = {{-extent, -extent}, {extent, -extent}, {extent, extent}, {-extent, extent}};
  map.features.push_back(site);
  for (const auto& b : buildings) map.features.push_back(b);
  return std::make_shared<Scene>(build_scene_mesh(map, SceneDescription{}));
}

}  // namespace vantage::hw::test
