// Tests of the tour of views (tour.hpp) on a small map with a few buildings, and of
// `vantage tour` (the TSPLIB mode and a tour of views written to files).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "planning_maps.hpp"
#include "roadmap_maps.hpp"
#include "test_support.hpp"
#include "vantage/engine/engine.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/planning/tour.hpp"

namespace vantage::planning {
namespace {

// A 100 m x 60 m site with four buildings, one of them U-shaped.
SiteMap small_campus() {
  using test::polygon_feature;
  using test::rect;
  SiteMap map;
  map.features.push_back(polygon_feature(FeatureKind::site, rect(0, 0, 100, 60)));
  map.features.push_back(polygon_feature(FeatureKind::building, rect(10, 10, 30, 25)));
  map.features.push_back(polygon_feature(FeatureKind::building, rect(45, 35, 60, 50)));
  map.features.push_back(polygon_feature(FeatureKind::building, rect(70, 8, 85, 20)));
  map.features.push_back(polygon_feature(
      FeatureKind::building,
      {{10, 35}, {30, 35}, {30, 52}, {25, 52}, {25, 40}, {15, 40}, {15, 52}, {10, 52}}));
  for (std::size_t i = 0; i < map.features.size(); ++i)
    map.features[i].source_index = static_cast<std::int64_t>(i);
  return map;
}

const std::vector<Point2> kViews = {{5, 5},   {40, 5},  {95, 5},  {95, 55}, {65, 55},
                                    {40, 28}, {20, 45}, {5, 55},  {62, 28}, {90, 30}};

TEST(TourOfViews, ConsecutiveStopsAreJoinedAndLengthsAddUp) {
  const SiteMap map = small_campus();
  const Roadmap roadmap = Roadmap::build(map, RoadmapConfig{});
  for (bool closed : {false, true}) {
    TourConfig config;
    config.closed = closed;
    const Point2 start(50, 2);
    const TourResult t = plan_tour(roadmap, start, kViews, config);
    ASSERT_TRUE(t.success);
    ASSERT_EQ(t.order.size(), kViews.size());
    std::vector<std::size_t> sorted = t.order;
    std::sort(sorted.begin(), sorted.end());
    for (std::size_t i = 0; i < sorted.size(); ++i) EXPECT_EQ(sorted[i], i);
    ASSERT_EQ(t.legs.size(), kViews.size() + (closed ? 1 : 0));
    double sum = 0;
    for (std::size_t k = 0; k < t.legs.size(); ++k) {
      const Point2 from = k == 0 ? start : kViews[t.order[k - 1]];
      const Point2 to = k < t.order.size() ? kViews[t.order[k]] : start;
      EXPECT_LT((t.legs[k].points.front() - from).norm(), 1e-9) << "leg " << k;
      EXPECT_LT((t.legs[k].points.back() - to).norm(), 1e-9) << "leg " << k;
      EXPECT_GE(t.legs[k].min_clearance_m, 0.5 - 1e-9);
      sum += t.legs[k].length_m;
    }
    EXPECT_NEAR(t.length_m, sum, 1e-6);
    EXPECT_NEAR(t.path.length_m, sum, 1e-6);
    EXPECT_LT((t.path.points.front() - start).norm(), 1e-9);
    // 11 nodes: solved exactly, so no ordering is shorter than the one found.
    EXPECT_TRUE(t.tsp.exact);
    EXPECT_LE(t.length_m, t.nearest_neighbour_length_m + 1e-9);
  }
}

TEST(TourOfViews, MatrixIsSymmetricAndTheSameSerialOrParallel) {
  const Roadmap roadmap = Roadmap::build(small_campus(), RoadmapConfig{});
  const DistanceMatrix a = path_length_matrix(roadmap, {50, 2}, kViews, false, true);
  const DistanceMatrix b = path_length_matrix(roadmap, {50, 2}, kViews, false, false);
  ASSERT_EQ(a.size(), kViews.size() + 1);
  auto node = [](std::size_t i) { return i == 0 ? Point2(50, 2) : kViews[i - 1]; };
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < a.size(); ++j) {
      EXPECT_EQ(a(i, j), a(j, i));
      if (i == j) continue;
      EXPECT_EQ(a(i, j), b(i, j));
      EXPECT_GE(a(i, j), (node(i) - node(j)).norm() - 1e-9);  // nothing beats a straight line
    }
}

// Issue 17: the views file's size made a dense n x n matrix of path lengths; beyond the
// limit it is refused before the n^2 / 2 paths are searched.
TEST(TourOfViews, TooManyViewsForTheDenseMatrixAreRefusedFirst) {
  const Roadmap roadmap = Roadmap::build(small_campus(), RoadmapConfig{});
  const std::vector<Point2> views(DistanceMatrix::kMaxNodes, Point2(5, 5));
  try {
    path_length_matrix(roadmap, {50, 2}, views, false, false);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("10000 views are too many for a tour (at most 9999"), std::string::npos)
        << e.what();
  }
}

// Issue 17: json::value("type", "") threw a raw type_error (exit 1) for a "type" that
// is not a string; deep nesting is refused before parsing.
TEST(TourOfViews, ViewsFileOfTheWrongShapeIsBadInput) {
  test::TempDir dir;
  const std::string path = dir.file("views.geojson");
  const std::pair<std::string, const char*> cases[] = {
      {R"({"type": 5, "features": []})", "expected a GeoJSON FeatureCollection"},
      {R"({"type": "FeatureCollection", "features": [{"geometry": {"type": [1]}}]})", "has no Point feature"},
      {std::string(1000, '[') + std::string(1000, ']'), "deeper than 100 levels"},
      // nlohmann throws out_of_range, not parse_error, for a number that overflows.
      {R"({"type": "FeatureCollection", "features": [1e99999]})", "not valid JSON: [json.exception.out_of_range.406]"},
  };
  for (const auto& [text, expected] : cases) {
    test::write_text(path, text);
    try {
      read_view_points(path);
      ADD_FAILURE() << text;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput);
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
}

TEST(TourOfViews, SameTourAtOneTwoAndFourThreads) {
  const Roadmap roadmap = Roadmap::build(small_campus(), RoadmapConfig{});
  std::vector<Point2> views;  // 30 views: the heuristic, not Held-Karp
  for (int i = 0; i < 30; ++i)
    views.push_back(kViews[static_cast<std::size_t>(i) % kViews.size()] + Point2(0.1 * (i / 10), 0.3 * (i / 10)));
  std::vector<std::vector<std::size_t>> orders;
  for (int threads : {1, 2, 4}) {
    Engine engine(EngineConfig{.threads = threads});
    TourResult t;
    engine.execute([&] { t = plan_tour(roadmap, {50, 2}, views, TourConfig{}); });
    EXPECT_FALSE(t.tsp.exact);
    orders.push_back(t.order);
  }
  EXPECT_EQ(orders[0], orders[1]);
  EXPECT_EQ(orders[0], orders[2]);
}

TEST(TourOfViews, AViewInsideABuildingIsNamed) {
  const Roadmap roadmap = Roadmap::build(small_campus(), RoadmapConfig{});
  std::vector<Point2> views = kViews;
  views[3] = Point2(20, 17);  // inside the first building
  try {
    plan_tour(roadmap, {50, 2}, views, TourConfig{});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("view 3"), std::string::npos) << e.what();
  }
}

TEST(TourOfViews, AViewInAnEnclosedCourtyardIsSkippedAndNamed) {
  const Roadmap roadmap = Roadmap::build(test::u_and_courtyard(), RoadmapConfig{});
  const std::vector<Point2> views = {{5, 5}, {47, 22}, {55, 45}, {20, 34}};  // 1: courtyard
  const TourResult t = plan_tour(roadmap, {3, 3}, views, TourConfig{});
  ASSERT_EQ(t.skipped.size(), 1u);
  EXPECT_EQ(t.skipped[0].first, 1u);
  EXPECT_NE(t.skipped[0].second.find("view 1"), std::string::npos) << t.skipped[0].second;
  EXPECT_NE(t.skipped[0].second.find("courtyard"), std::string::npos) << t.skipped[0].second;
  std::vector<std::size_t> order = t.order;
  std::sort(order.begin(), order.end());
  EXPECT_EQ(order, (std::vector<std::size_t>{0, 2, 3}));
  double legs = 0;
  for (const Path& leg : t.legs) legs += leg.length_m;
  EXPECT_DOUBLE_EQ(legs, t.length_m);
  // Only unreachable views: nothing to tour.
  EXPECT_THROW(plan_tour(roadmap, {3, 3}, {{47, 22}}, TourConfig{}), Error);
}

TEST(TourOfViews, MatrixRowsFromOneSearchEqualPairwiseShortestPaths) {
  const Roadmap roadmap = Roadmap::build(small_campus(), RoadmapConfig{});
  const Point2 start(50, 2);
  const DistanceMatrix d = path_length_matrix(roadmap, start, kViews);
  for (std::size_t u = 0; u <= kViews.size(); ++u)
    for (std::size_t v = u + 1; v <= kViews.size(); ++v) {
      const Point2 a = u == 0 ? start : kViews[u - 1];
      EXPECT_NEAR(d(u, v), roadmap.shortest_path(a, kViews[v - 1]).length_m, 1e-9) << u << "," << v;
    }
}

// --- the CLI ---------------------------------------------------------------------

TEST(TourCli, TsplibJsonReportsTheIntegerLength) {
  std::string path;
  VANTAGE_REQUIRE_SHARED(path, "tsplib/eil51.tsp");
  const auto r = test::run_vantage("tour --tsplib '" + path + "' --iterations 2000 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j["length"].is_number_integer());
  EXPECT_GE(j["length"].get<long>(), 426);
  EXPECT_LE(j["length"].get<long>(), 431);
  EXPECT_TRUE(j["time_s"].is_number());
  EXPECT_EQ(j["nodes"], 51);
}

TEST(TourCli, MalformedTsplibExitsTwoNamingTheLine) {
  test::TempDir dir;
  const std::string f = dir.file("bad.tsp");
  test::write_text(f, "NAME : b\nTYPE : TSP\nDIMENSION : 2\nEDGE_WEIGHT_TYPE : EUC_2D\n"
                      "NODE_COORD_SECTION\n1 0 zero\n2 1 1\nEOF\n");
  const auto r = test::run_vantage("tour --tsplib '" + f + "' --json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("vantage: error:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad.tsp:6"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

std::string map_geojson(const SiteMap& map) {
  nlohmann::json features = nlohmann::json::array();
  for (const MapFeature& f : map.features) {
    nlohmann::json ring = nlohmann::json::array();
    for (const Point2& p : f.polygon.outer) ring.push_back({p.x(), p.y()});
    ring.push_back(ring.front());
    features.push_back({{"type", "Feature"},
                        {"properties", {{"kind", to_string(f.kind)}}},
                        {"geometry", {{"type", "Polygon"}, {"coordinates", {ring}}}}});
  }
  return nlohmann::json{{"type", "FeatureCollection"}, {"features", features}}.dump();
}

TEST(TourCli, WritesTourGeojsonAndFigures) {
  test::TempDir dir;
  test::write_text(dir.file("map.geojson"), map_geojson(small_campus()));
  nlohmann::json views = nlohmann::json::array();
  for (const Point2& v : kViews)
    views.push_back({{"type", "Feature"},
                     {"properties", nlohmann::json::object()},
                     {"geometry", {{"type", "Point"}, {"coordinates", {v.x(), v.y()}}}}});
  test::write_text(dir.file("views.geojson"),
                   nlohmann::json{{"type", "FeatureCollection"}, {"features", views}}.dump());
  const auto r = test::run_vantage("tour '" + dir.file("map.geojson") + "' '" +
                                   dir.file("views.geojson") + "' --start 50,2 -o '" +
                                   dir.file("tour.geojson") + "' --svg '" + dir.file("t.svg") +
                                   "' --roadmap-svg '" + dir.file("r.svg") + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["views"], kViews.size());
  EXPECT_GT(j["length_m"].get<double>(), 0);
  EXPECT_TRUE(j["time_s"].is_number());
  std::ifstream in(dir.file("tour.geojson"));
  const auto tour = nlohmann::json::parse(in);
  ASSERT_EQ(tour["features"].size(), kViews.size() + 1);
  for (std::size_t k = 0; k < kViews.size(); ++k)
    EXPECT_EQ(tour["features"][k]["properties"]["order"], k);
  EXPECT_EQ(tour["features"].back()["geometry"]["type"], "LineString");
  EXPECT_NEAR(tour["features"].back()["properties"]["length_m"].get<double>(),
              j["length_m"].get<double>(), 1e-9);
  EXPECT_TRUE(std::filesystem::exists(dir.file("t.svg")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("r.svg")));

  const auto bad = test::run_vantage("tour '" + dir.file("map.geojson") + "' '" +
                                     dir.file("views.geojson") + "' --start 20,17 -o '" +
                                     dir.file("none.geojson") + "'");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("the start"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("none.geojson")));
}

}  // namespace
}  // namespace vantage::planning
