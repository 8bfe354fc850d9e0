// Paths on the roadmap (seed section 4.2.3): connectivity against a flood-filled
// reference, clearance of the polyline, errors for bad ends, smoothing, the CLI.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <random>
#include <sstream>

#include "roadmap_maps.hpp"
#include "test_support.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::planning {
namespace {

std::string error_of(const Roadmap& rm, const Point2& from, const Point2& to) {
  try {
    rm.shortest_path(from, to);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    return e.what();
  }
  return "no error";
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Random pairs of points in one flood-filled component (clearance >= r + 0.1 on a 5 cm
// grid, so they are joined with clearance > r): the roadmap must join them, and the
// path must keep the clearance.
TEST(Path, ExistsBetweenPointsOfOneConnectedRegion) {
  for (std::uint64_t seed : {4, 5}) {
    const SiteMap map = test::random_map(seed, 7);
    RoadmapConfig c;
    c.robot_radius = 0.4;
    const Roadmap rm = Roadmap::build(map, c);
    const test::FreeGrid grid = test::free_grid(map, rm, {0, 0}, {40, 30}, 0.05, c.robot_radius + 0.1);
    const auto segs = test::driving_boundary(map);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> ux(0, 40), uy(0, 30);
    int checked = 0;
    for (int attempt = 0; attempt < 4000 && checked < 40; ++attempt) {
      const Point2 a(ux(rng), uy(rng)), b(ux(rng), uy(rng));
      const int la = grid.at(a);
      if (la < 0 || la != grid.at(b) || rm.clearance(a) < c.robot_radius + 0.1 ||
          rm.clearance(b) < c.robot_radius + 0.1)
        continue;
      ++checked;
      for (bool smooth : {false, true}) {
        const Path p = rm.shortest_path(a, b, smooth);
        EXPECT_EQ(p.points.front(), a);
        EXPECT_EQ(p.points.back(), b);
        const double sampled = test::sampled_clearance(segs, p.points);
        EXPECT_GE(sampled, c.robot_radius - 1e-9);
        EXPECT_GE(p.min_clearance_m, c.robot_radius);
        EXPECT_NEAR(p.min_clearance_m, sampled, 0.01);
        EXPECT_GE(p.length_m, (b - a).norm() - 1e-9);
      }
    }
    EXPECT_GE(checked, 30) << "seed " << seed;
  }
}

TEST(Path, AStarMatchesDijkstraAndIsDeterministic) {
  const SiteMap map = test::u_and_courtyard();
  const Roadmap rm = Roadmap::build(map, RoadmapConfig{});
  const Point2 from(3, 3), to(20, 22);  // into the U's recess
  const Path a = rm.shortest_path(from, to), d = rm.shortest_path_dijkstra(from, to);
  EXPECT_NEAR(a.length_m, d.length_m, 1e-9);
  EXPECT_EQ(a.points, rm.shortest_path(from, to).points);
}

TEST(Path, SmoothingShortensAndKeepsClearance) {
  const SiteMap map = test::u_and_courtyard();
  RoadmapConfig c;
  c.robot_radius = 0.6;
  const auto segs = test::driving_boundary(map);
  for (RoadmapMethod m : {RoadmapMethod::segments, RoadmapMethod::points}) {
    c.method = m;
    const Roadmap rm = Roadmap::build(map, c);
    const Path raw = rm.shortest_path({3, 3}, {20, 22}), smooth = rm.shortest_path({3, 3}, {20, 22}, true);
    std::printf("[ %s ] path %.2f m (%zu points), smoothed %.2f m (%zu points)\n", to_string(m),
                raw.length_m, raw.points.size(), smooth.length_m, smooth.points.size());
    EXPECT_LT(smooth.length_m, raw.length_m * 0.97);
    EXPECT_LT(smooth.points.size(), raw.points.size());
    EXPECT_GE(test::sampled_clearance(segs, smooth.points), c.robot_radius - 1e-9);
    EXPECT_GE(smooth.min_clearance_m, c.robot_radius);
  }
}

TEST(Path, BadEndsAreNamed) {
  const SiteMap map = test::u_and_courtyard();
  const Roadmap rm = Roadmap::build(map, RoadmapConfig{});
  const Point2 good(3, 3);
  std::string e = error_of(rm, {10, 12}, good);
  EXPECT_TRUE(contains(e, "from point (10.000, 12.000) is inside building 'U'")) << e;
  e = error_of(rm, good, {70, 5});
  EXPECT_TRUE(contains(e, "to point (70.000, 5.000) is outside the site")) << e;
  e = error_of(rm, good, {15, 40});
  EXPECT_TRUE(contains(e, "to point") && contains(e, "inside keepout 'lawn'")) << e;
  e = error_of(rm, {0.2, 5}, good);
  EXPECT_TRUE(contains(e, "from point") && contains(e, "closer than the robot radius")) << e;
  // The courtyard holds its own piece of roadmap, joined to nothing outside.
  e = error_of(rm, good, {47, 22});
  EXPECT_TRUE(contains(e, "to point (47.000, 22.000) is in a part of free space the roadmap "
                          "does not connect")) << e;
  e = error_of(rm, {47, 22}, good);
  EXPECT_TRUE(contains(e, "from point (47.000, 22.000)")) << e;
  EXPECT_NO_THROW(rm.shortest_path({42, 20}, {52, 24}));  // both in the courtyard
}

TEST(Path, SquareCourtyardWithoutRoadmapIsUnreachable) {
  SiteMap map;
  map.features.push_back(test::polygon_feature(FeatureKind::site, test::rect(0, 0, 30, 30)));
  Ring2 hole = test::rect(12, 12, 18, 18);
  std::reverse(hole.begin(), hole.end());
  map.features.push_back(test::polygon_feature(FeatureKind::building, test::rect(8, 8, 22, 22), {hole}));
  const Roadmap rm = Roadmap::build(map, RoadmapConfig{});
  const std::string e = error_of(rm, {15, 15}, {2, 2});
  EXPECT_TRUE(contains(e, "from point (15.000, 15.000) is in a part of free space the roadmap "
                          "does not reach")) << e;
}

std::string write_map(const test::TempDir& dir) {
  const std::string path = dir.file("site.geojson");
  test::write_text(path, R"({"type": "FeatureCollection", "features": [
{"type": "Feature", "properties": {"kind": "site"}, "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [60, 0], [60, 40], [0, 40], [0, 0]]]}},
{"type": "Feature", "id": "U", "properties": {"kind": "building"}, "geometry": {"type": "Polygon", "coordinates": [[[8, 10], [32, 10], [32, 30], [26, 30], [26, 16], [14, 16], [14, 30], [8, 30], [8, 10]]]}}
]})");
  return path;
}

TEST(PathCommand, WritesGeoJsonSvgAndJson) {
  const test::TempDir dir;
  const std::string map = write_map(dir);
  const auto r = test::run_vantage("path " + map + " --from 3,3 --to 20,22 --smooth -o " +
                                   dir.file("p.geojson") + " --svg " + dir.file("p.svg") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["length_m"].get<double>(), 20.0);
  EXPECT_GE(j["min_clearance_m"].get<double>(), 0.5);
  EXPECT_GE(j["vertices"].get<int>(), 2);
  EXPECT_GE(j["time_s"].get<double>(), 0.0);
  std::ifstream in(dir.file("p.geojson"));
  const auto g = nlohmann::json::parse(in);
  const auto& f = g["features"][0];
  EXPECT_EQ(f["geometry"]["type"], "LineString");
  EXPECT_EQ(f["geometry"]["coordinates"].size(), j["vertices"].get<std::size_t>());
  EXPECT_NEAR(f["properties"]["length_m"].get<double>(), j["length_m"].get<double>(), 1e-6);
  std::stringstream svg;
  svg << std::ifstream(dir.file("p.svg")).rdbuf();
  EXPECT_TRUE(contains(svg.str(), "<svg") && contains(svg.str(), "stroke-width=\"3\""));
}

TEST(PathCommand, BadStartExitsWithStatus2) {
  const test::TempDir dir;
  const std::string map = write_map(dir);
  auto r = test::run_vantage("path " + map + " --from 10,12 --to 3,3 -o " + dir.file("p.geojson"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "vantage: error:") && contains(r.err, "from point") &&
              contains(r.err, "inside building 'U'")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("p.geojson")));
  r = test::run_vantage("path " + map + " --from 3x3 --to 3,3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "--from")) << r.err;
  r = test::run_vantage("path " + map + " --from 3,3 --to 5,5 --method grid");
  EXPECT_EQ(r.exit_code, 2);
  r = test::run_vantage("path --help");
  EXPECT_TRUE(contains(r.out, "--robot-radius") && contains(r.out, "metres")) << r.out;
}

}  // namespace
}  // namespace vantage::planning
