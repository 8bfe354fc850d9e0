#include "mission_left.hpp"

#include <algorithm>
#include <filesystem>
#include <map>

#include "vantage/storage/point_io.hpp"

namespace vantage::jobs::mission {

nlohmann::json coverage_left(const hw::FacadeCoverage& coverage, const SiteCeiling& ceiling, PointCloud& cloud,
                             std::size_t max_buildings) {
  const auto& patches = coverage.patches();
  if (ceiling.capturable.size() != patches.size()) return nullptr;
  struct Left {
    double area = 0;
    std::size_t patches = 0;
  };
  std::map<std::uint32_t, Left> by_object;
  cloud = PointCloud{};
  double area = 0;
  for (std::size_t i = 0; i < patches.size(); ++i) {
    if (!ceiling.capturable[i] || coverage.covered(i)) continue;
    const hw::FacadePatch& p = patches[i];
    area += p.area;
    Left& l = by_object[p.object];
    l.area += p.area;
    ++l.patches;
    cloud.x.push_back(p.centre.x());
    cloud.y.push_back(p.centre.y());
    cloud.z.push_back(p.centre.z());
    cloud.nx.push_back(p.normal.x());
    cloud.ny.push_back(p.normal.y());
    cloud.nz.push_back(p.normal.z());
  }
  std::vector<std::pair<std::uint32_t, Left>> order(by_object.begin(), by_object.end());
  std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.second.area > b.second.area; });
  std::map<std::uint32_t, std::string> ids;
  for (const hw::BuildingCoverage& b : coverage.by_building()) ids[b.object] = b.id;
  nlohmann::json buildings = nlohmann::json::array();
  for (std::size_t k = 0; k < order.size() && k < max_buildings; ++k)
    buildings.push_back({{"id", ids[order[k].first]}, {"area_m2", order[k].second.area},
                         {"patches", order[k].second.patches}});
  const double capturable = ceiling.ceiling * coverage.facade_area();
  return {{"area_m2", area},
          {"patches", cloud.size()},
          {"of_ceiling", capturable > 0 ? nlohmann::json(area / capturable) : nlohmann::json(nullptr)},
          {"buildings", buildings},
          {"buildings_with_left", order.size()},
          {"file", cloud.size() > 0 ? nlohmann::json("left.ply") : nlohmann::json(nullptr)}};
}

void write_left(const PointCloud& cloud, const std::string& ply_path) {
  std::error_code ec;
  std::filesystem::remove(ply_path, ec);  // a stale file from an earlier finish
  if (cloud.size() > 0) write_points(ply_path, cloud);
}

}  // namespace vantage::jobs::mission
