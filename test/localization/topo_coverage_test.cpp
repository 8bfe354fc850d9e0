// The WiFi coverage map (seed Fig. 12; jobs/localize_coverage_job.hpp) against the
// path-loss formula evaluated here, its [0, 1] CoverageMap adapter for the NBV
// localization term, the figure, and `vantage localize coverage`.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "test_support.hpp"
#include "vantage/hw/site_scene.hpp"
#include "vantage/jobs/localize_coverage_job.hpp"
#include "vantage/storage/site_map_io.hpp"

namespace vantage {
namespace {

const char* kMap = R"({"type": "FeatureCollection", "features": [
 {"type": "Feature", "properties": {"kind": "site"}, "geometry": {"type": "Polygon",
  "coordinates": [[[0, 0], [40, 0], [40, 30], [0, 30], [0, 0]]]}},
 {"type": "Feature", "properties": {"kind": "building", "id": "b", "height": 8}, "geometry": {"type": "Polygon",
  "coordinates": [[[10, 10], [20, 10], [20, 20], [10, 20], [10, 10]]]}}]})";

struct World {
  test::TempDir dir;
  SiteMap map;
  std::unique_ptr<hw::Scene> scene;
  World() {
    test::write_text(dir.file("site.geojson"), kMap);
    map = read_site_map(dir.file("site.geojson"), {.crs = MapFrame::Crs::local_metres});
    hw::SceneDescription d;
    d.access_points = {{"near", {4, 4, 3}, -30}, {"far", {36, 26, 3}, -40}};
    scene = std::make_unique<hw::Scene>(hw::build_scene_mesh(map, d));
  }
};

// RSSI of every AP at p by the model's formula (seed 4.2.4), no shadowing.
std::vector<double> expected_rssi(const hw::Scene& scene, const hw::WifiModel& m, const Eigen::Vector3d& p) {
  std::vector<double> out;
  for (const hw::AccessPoint& ap : scene.mesh().access_points) {
    const double d = std::max(1.0, (ap.position - p).norm());
    out.push_back(ap.power_dbm - 10 * m.exponent * std::log10(d) - scene.count_crossings(p, ap.position) * m.wall_loss);
  }
  return out;
}

TEST(WifiCoverage, StrongestAndCountMatchThePathLossModel) {
  const World w;
  hw::WifiModel model;
  model.floor_dbm = -75;  // so that some cells hear only one access point
  const auto strongest = jobs::wifi_coverage_map(*w.scene, w.map, model, 2.0, jobs::CoverageMetric::strongest);
  const auto count = jobs::wifi_coverage_map(*w.scene, w.map, model, 2.0, jobs::CoverageMetric::count);
  ASSERT_EQ(strongest.nx, 20);
  ASSERT_EQ(strongest.ny, 15);
  int one = 0, two = 0;
  for (int iy = 0; iy < strongest.ny; ++iy)
    for (int ix = 0; ix < strongest.nx; ++ix) {
      const Point2 c(1 + 2 * ix, 1 + 2 * iy);
      const float v = strongest.at(c), n = count.at(c);
      if (c.x() > 10 && c.x() < 20 && c.y() > 10 && c.y() < 20) {
        EXPECT_TRUE(std::isnan(v) && std::isnan(n)) << "inside the building at " << c.transpose();
        continue;
      }
      const auto rssi = expected_rssi(*w.scene, model, {c.x(), c.y(), model.antenna_height});
      double best = model.floor_dbm;
      int heard = 0;
      for (double r : rssi)
        if (r >= model.floor_dbm) {
          best = std::max(best, r);
          ++heard;
        }
      EXPECT_NEAR(v, best, 1e-3) << c.transpose();
      EXPECT_EQ(n, heard) << c.transpose();
      one += heard == 1;
      two += heard == 2;
    }
  EXPECT_GT(one, 0);
  EXPECT_GT(two, 0);
  EXPECT_DOUBLE_EQ(strongest.lo, model.floor_dbm);
}

TEST(WifiCoverage, CoverageMapIsInUnitRangeAndZeroInBuildings) {
  const World w;
  const auto grid = jobs::wifi_coverage_map(*w.scene, w.map, {}, 2.0);
  const planning::CoverageMap f = jobs::coverage_map(grid);
  double top = 0;
  for (double x = 0.5; x < 40; x += 1)
    for (double y = 0.5; y < 30; y += 1) {
      const double v = f({x, y});
      EXPECT_GE(v, 0.0);
      EXPECT_LE(v, 1.0);
      top = std::max(top, v);
    }
  EXPECT_DOUBLE_EQ(top, 1.0);  // the strongest cell maps to 1
  EXPECT_EQ(f({15, 15}), 0.0);   // inside the building
  EXPECT_EQ(f({-5, 3}), 0.0);    // outside the grid
  EXPECT_GT(f({3, 3}), f({30, 5}));  // near the strong AP beats far from both
}

TEST(WifiCoverage, FigureShowsCellsBuildingsAndLegend) {
  const World w;
  const auto grid = jobs::wifi_coverage_map(*w.scene, w.map, {}, 2.0);
  const mapping::RgbImage img = jobs::coverage_figure(grid, w.map, *w.scene, 4);
  EXPECT_EQ(img.width, 20 * 4 + 90);
  EXPECT_EQ(img.height, 200);
  const auto px = [&](int x, int y) {
    const std::uint8_t* p = &img.rgb[(static_cast<std::size_t>(y) * img.width + x) * 3];
    return (std::uint32_t{p[0]} << 16) | (std::uint32_t{p[1]} << 8) | p[2];
  };
  // Cell (7, 7) is inside the building; north up: its row from the top is 15 - 1 - 7.
  EXPECT_EQ(px(7 * 4 + 1, (15 - 1 - 7) * 4 + 1), 0x505050u);
  EXPECT_NE(px(20 * 4 + 12 + 8, 100), 0xffffffu);  // the legend's colour bar
}

TEST(WifiCoverage, CliWritesTheFigureOfTheExampleSite) {
  test::TempDir dir;
  const std::string png = dir.file("wifi.png");
  const auto r = test::run_vantage("localize coverage '" + std::string(VANTAGE_SOURCE_DIR) + "/examples/quad' -o '" +
                                   png + "' --metric count --cell 4 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["access_points"], 20);
  EXPECT_GT(j["cells"], 1000);
  EXPECT_GE(j["min"].get<double>(), 0.0);
  EXPECT_LE(j["max"].get<double>(), 20.0);
  std::ifstream in(png, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
}

}  // namespace
}  // namespace vantage
