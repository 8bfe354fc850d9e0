// The Voronoi roadmap (seed section 4.2.2): clearance of every kept edge against the
// true geometry, recesses of concave buildings, agreement of the two constructions,
// determinism.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cstdio>

#include "../../bench/campus_generator.hpp"
#include "roadmap_maps.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::planning {
namespace {

RoadmapConfig config_for(RoadmapMethod method, double radius, double spacing = 0.5) {
  RoadmapConfig c;
  c.method = method;
  c.robot_radius = radius;
  c.spacing = spacing;
  return c;
}

// Every edge sampled every 5 cm: in free space, clearance >= radius against every
// boundary segment, and the edge's min_clearance agrees with the samples.
void expect_edges_safe(const SiteMap& map, const Roadmap& rm) {
  const auto segs = test::driving_boundary(map);
  const double r = rm.config().robot_radius;
  ASSERT_FALSE(rm.edges().empty());
  for (const RoadmapEdge& e : rm.edges()) {
    ASSERT_GE(e.polyline.size(), 2u);
    EXPECT_EQ(e.polyline.front(), rm.vertices()[e.a]);
    EXPECT_EQ(e.polyline.back(), rm.vertices()[e.b]);
    const double sampled = test::sampled_clearance(segs, e.polyline);
    EXPECT_GE(sampled, r - 1e-9);
    EXPECT_GE(e.min_clearance, r);
    EXPECT_LE(e.min_clearance, sampled + 1e-9);
    EXPECT_NEAR(e.min_clearance, sampled, 0.01);
    EXPECT_TRUE(test::brute_free(map, e.polyline[e.polyline.size() / 2]));
  }
}

TEST(RoadmapConfig, ValidateNamesTheField) {
  RoadmapConfig c;
  c.spacing = 0;
  try {
    c.validate();
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("spacing"), std::string::npos) << e.what();
  }
  c = RoadmapConfig{};
  c.robot_radius = -1;
  EXPECT_THROW(c.validate(), Error);
  EXPECT_THROW(roadmap_method_from_string("grid"), Error);
  EXPECT_EQ(roadmap_method_from_string("points"), RoadmapMethod::points);
}

TEST(Roadmap, EdgesKeepClearanceOnHallwayAndRandomMaps) {
  for (RoadmapMethod m : {RoadmapMethod::segments, RoadmapMethod::points}) {
    SCOPED_TRACE(to_string(m));
    const SiteMap hall = test::hallway();
    expect_edges_safe(hall, Roadmap::build(hall, config_for(m, 0.5)));
    for (std::uint64_t seed : {1, 2, 3}) {
      const SiteMap map = test::random_map(seed, 8);
      expect_edges_safe(map, Roadmap::build(map, config_for(m, 0.4)));
    }
    const SiteMap u = test::u_and_courtyard();
    expect_edges_safe(u, Roadmap::build(u, config_for(m, 1.0)));
  }
}

TEST(Roadmap, EntersTheRecessOfAUShapedBuilding) {
  const SiteMap map = test::u_and_courtyard();
  const Polygon2& u = map.features[1].polygon;
  const Ring2 hull = test::convex_hull(u.outer);
  for (RoadmapMethod m : {RoadmapMethod::segments, RoadmapMethod::points}) {
    const Roadmap rm = Roadmap::build(map, config_for(m, 0.5));
    int in_recess = 0;
    double deepest = 1e9;
    for (const Point2& v : rm.vertices())
      if (test::inside_ring(hull, v) && !test::inside_polygon(u, v)) {
        ++in_recess;
        deepest = std::min(deepest, v.y());
      }
    std::printf("[ %s ] %d roadmap vertices in the U's recess, deepest at y = %.2f (bottom 16)\n",
                to_string(m), in_recess, deepest);
    EXPECT_GT(in_recess, 0) << to_string(m);
    EXPECT_LT(deepest, 24.0) << to_string(m);  // well inside the 14 m deep recess
  }
}

// Sampled distance from every edge of `a` to the nearest edge of `b` (one-sided Hausdorff).
double directed_hausdorff(const Roadmap& a, const Roadmap& b) {
  std::vector<std::pair<Point2, Point2>> segs;
  for (const RoadmapEdge& e : b.edges())
    for (std::size_t k = 0; k + 1 < e.polyline.size(); ++k) segs.emplace_back(e.polyline[k], e.polyline[k + 1]);
  double worst = 0;
  for (const RoadmapEdge& e : a.edges())
    for (std::size_t k = 0; k + 1 < e.polyline.size(); ++k)
      for (int i = 0; i <= 4; ++i)
        worst = std::max(worst, test::brute_clearance(
                                    segs, e.polyline[k] + (e.polyline[k + 1] - e.polyline[k]) * (i / 4.0)));
  return worst;
}

// The sampled construction approaches the exact one as the spacing shrinks (seed
// section 4.2.2, Figs. 7-9): every exact edge gets a nearer sampled counterpart, and
// smoothed paths (the shortest path in the same corridor) get the same length. The
// sampled roadmap also keeps pieces of corner bisectors that the exact method drops
// whole (clearance 0 at the corner), so the other direction is not measured.
TEST(Roadmap, PointsMethodConvergesToSegmentsMethod) {
  const SiteMap map = test::hallway();
  const Roadmap exact = Roadmap::build(map, config_for(RoadmapMethod::segments, 0.5));
  const std::vector<std::pair<Point2, Point2>> queries = {
      {{1.5, 6}, {58.5, 6}}, {{3, 1}, {57, 11}}, {{15, 2.5}, {45, 9.5}}, {{30, 11}, {30, 1}}};
  std::vector<double> exact_len;
  for (const auto& [f, t] : queries) exact_len.push_back(exact.shortest_path(f, t, true).length_m);
  std::vector<double> hausdorff, length_diff;
  for (double spacing : {2.0, 1.0, 0.5, 0.25}) {
    const Roadmap approx = Roadmap::build(map, config_for(RoadmapMethod::points, 0.5, spacing));
    const double h = directed_hausdorff(exact, approx);
    double diff = 0;
    for (std::size_t q = 0; q < queries.size(); ++q)
      diff += std::abs(approx.shortest_path(queries[q].first, queries[q].second, true).length_m -
                       exact_len[q]) /
              exact_len[q];
    hausdorff.push_back(h);
    length_diff.push_back(diff / static_cast<double>(queries.size()));
    std::printf("[ points spacing %.2f m ] Hausdorff from segments roadmap %.4f m, mean smoothed "
                "path length difference %.4f %%\n",
                spacing, h, 100 * length_diff.back());
  }
  for (std::size_t i = 1; i < hausdorff.size(); ++i) EXPECT_LT(hausdorff[i], hausdorff[i - 1]) << i;
  EXPECT_LT(length_diff.back(), length_diff.front());
  EXPECT_LT(length_diff.back(), 0.03);
}

TEST(Roadmap, IsDeterministicAtAnyThreadCount) {
  const SiteMap map = fixtures::make_campus({.cols = 6, .rows = 6});
  for (RoadmapMethod m : {RoadmapMethod::segments, RoadmapMethod::points}) {
    std::optional<Roadmap> one, two;
    tbb::task_arena(1).execute([&] { one = Roadmap::build(map, config_for(m, 0.5, 1.0)); });
    tbb::task_arena(2).execute([&] { two = Roadmap::build(map, config_for(m, 0.5, 1.0)); });
    ASSERT_EQ(one->vertices(), two->vertices());
    ASSERT_EQ(one->edges().size(), two->edges().size());
    for (std::size_t i = 0; i < one->edges().size(); ++i) {
      EXPECT_EQ(one->edges()[i].polyline, two->edges()[i].polyline);
      EXPECT_EQ(one->edges()[i].min_clearance, two->edges()[i].min_clearance);
    }
  }
}

TEST(Roadmap, CampusIsMostlyOneComponentAndSafe) {
  const SiteMap map = fixtures::make_campus({.cols = 5, .rows = 5});
  const Roadmap rm = Roadmap::build(map, config_for(RoadmapMethod::segments, 0.5));
  std::vector<std::size_t> size;
  for (std::uint32_t c : rm.components()) {
    if (c >= size.size()) size.resize(c + 1, 0);
    ++size[c];
  }
  const std::size_t biggest = *std::max_element(size.begin(), size.end());
  std::printf("[ campus 5x5 ] %zu vertices, %zu edges, %zu components, largest %zu\n",
              rm.vertices().size(), rm.edges().size(), size.size(), biggest);
  EXPECT_GT(biggest, rm.vertices().size() / 2);
  expect_edges_safe(map, rm);
}

TEST(Roadmap, MapWithoutSiteIsBadInput) {
  SiteMap map;
  map.features.push_back(test::polygon_feature(FeatureKind::building, test::rect(0, 0, 5, 5)));
  EXPECT_THROW(Roadmap::build(map, RoadmapConfig{}), Error);
}

}  // namespace
}  // namespace vantage::planning
