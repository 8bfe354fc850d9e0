// One geometry on real maps (issue 14, item 2): on pieces of the OpenStreetMap extracts
// in ../shared/data/osm, the planner's map and the simulated scene agree. Checked on the
// scene's own triangles (Embree), not on the polygons both came from: no roadmap edge and
// no planned view lies inside a scene building or nearer to one than the robot's drive
// clearance, every view is reachable, and the tour skips none.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "test_support.hpp"
#include "vantage/hw/simulator.hpp"
#include "vantage/hw/site_scene.hpp"
#include "vantage/planning/planning_scene.hpp"
#include "vantage/planning/roadmap.hpp"
#include "vantage/planning/tour.hpp"
#include "vantage/planning/view_planner.hpp"
#include "vantage/storage/site_map_crop.hpp"
#include "vantage/storage/site_map_io.hpp"

namespace vantage {
namespace {

/// The buildings of `map` whose first vertex lies within `half` metres of the median
/// building vertex (or of the frame's origin, the middle of the extract's box), with a new site around them: a mission-size
/// piece, cut without the crop command so that this test checks geometry alone.
SiteMap middle_piece(const SiteMap& map, double half, bool at_origin) {
  std::vector<double> xs, ys;  // the median building vertex: the middle of what is built
  for (const MapFeature& f : map.features)
    if (f.kind == FeatureKind::building) {
      xs.push_back(f.polygon.outer.front().x());
      ys.push_back(f.polygon.outer.front().y());
    }
  std::nth_element(xs.begin(), xs.begin() + xs.size() / 2, xs.end());
  std::nth_element(ys.begin(), ys.begin() + ys.size() / 2, ys.end());
  const Point2 middle = at_origin ? Point2(0, 0) : Point2(xs[xs.size() / 2], ys[ys.size() / 2]);
  SiteMap out;
  out.frame = map.frame;
  out.source_path = map.source_path;
  Point2 lo = Point2::Constant(1e300), hi = -lo;
  for (const MapFeature& f : map.features) {
    if (f.kind != FeatureKind::building && f.kind != FeatureKind::obstacle) continue;
    if ((f.polygon.outer.front() - middle).cwiseAbs().maxCoeff() > half) continue;
    out.features.push_back(f);
    for (const Point2& p : f.polygon.outer) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  MapFeature site;
  site.kind = FeatureKind::site;
  site.id = "auto-site";
  site.generated = true;
  lo.array() -= 30;
  hi.array() += 30;
  site.polygon.outer = {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}};
  out.features.push_back(site);
  return out;
}

/// What a scene building is at p: inside one (a ray up from 0.3 m meets its roof from
/// below), or nearer than `clearance` at body height (a fan of 24 horizontal rays).
std::string scene_conflict(const hw::Scene& scene, const Point2& p, double clearance) {
  auto is_blocker = [&](const hw::Hit& h) {
    const std::string& kind = scene.mesh().objects[h.object].kind;
    return h.hit() && (kind == "building" || kind == "obstacle");
  };
  const float z = static_cast<float>(scene.ground_height(p.x(), p.y()));
  hw::Ray up;
  up.origin = Eigen::Vector3f(p.x(), p.y(), z + 0.3f);
  up.direction = Eigen::Vector3f::UnitZ();
  if (is_blocker(scene.intersect(up))) return "inside " + scene.mesh().objects[scene.intersect(up).object].label();
  for (int k = 0; k < 24; ++k) {
    hw::Ray r;
    r.origin = Eigen::Vector3f(p.x(), p.y(), z + 0.6f);
    r.direction = Eigen::Vector3f(std::cos(k * M_PI / 12), std::sin(k * M_PI / 12), 0);
    r.tfar = static_cast<float>(clearance - 0.02);
    const hw::Hit h = scene.intersect(r);
    if (is_blocker(h)) return "within " + std::to_string(h.t) + " m of " + scene.mesh().objects[h.object].label();
  }
  return {};
}

double segment_distance(const Point2& a, const Point2& b, const Point2& p) {
  const Point2 d = b - a;
  const double t = d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

/// The least distance between the outlines of two footprints (0 when they cross).
double ring_distance(const Ring2& r, const Ring2& q) {
  double best = std::numeric_limits<double>::infinity();
  for (int pass = 0; pass < 2; ++pass) {
    const Ring2& a = pass ? q : r;
    const Ring2& b = pass ? r : q;
    for (std::size_t i = 0; i < a.size(); ++i)
      for (const Point2& p : b) best = std::min(best, segment_distance(a[i], a[(i + 1) % a.size()], p));
  }
  return best;
}

/// The checks of one piece (the test's name says which extract).
void check_piece(SiteMap map) {
  const hw::SimConfig robot;
  dissolve_footprints(map, robot.width());
  // Every cluster dissolved: no two blocks touch (a union that touched itself in a point
  // once left Porto's terraces as separate houses with shared walls). Blocks may stand
  // nearer than the robot's width corner to corner, where the closing opens again.
  const auto blockers = map.obstacles();
  for (std::size_t i = 0; i < blockers.size(); ++i)
    for (std::size_t j = i + 1; j < blockers.size(); ++j)
      ASSERT_GT(ring_distance(blockers[i]->polygon.outer, blockers[j]->polygon.outer), 0.01)
          << blockers[i]->id << " and " << blockers[j]->id << " were not dissolved (" << blockers[i]->parts.size() << " and " << blockers[j]->parts.size() << " parts, " << ring_distance(blockers[i]->polygon.outer, blockers[j]->polygon.outer) << " m apart)";
  if (map.obstacles().size() < 5) return;  // a piece of open land
  const hw::Scene scene(hw::build_scene_mesh(map, hw::SceneDescription{}));

  const double clearance = robot.drive_clearance();
  const planning::Roadmap roadmap = planning::Roadmap::build(map, {.robot_radius = clearance});
  const std::uint32_t component = roadmap.main_component();
  ASSERT_NE(component, planning::Roadmap::kNoVertex);
  std::size_t checked = 0;
  for (const planning::RoadmapEdge& e : roadmap.edges()) {
    for (std::size_t i = 0; i + 1 < e.polyline.size(); ++i) {
      const Point2 a = e.polyline[i], b = e.polyline[i + 1];
      const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.5)));
      for (int s = 0; s <= steps; ++s) {
        const Point2 p = a + (b - a) * (double(s) / steps);
        const std::string conflict = scene_conflict(scene, p, clearance);
        ASSERT_TRUE(conflict.empty()) << "roadmap edge " << e.a << "-" << e.b << " at ("
                                      << p.x() << ", " << p.y() << ") " << conflict << "; map: "
                                      << (hw::obstacle_at(map, p) ? hw::obstacle_at(map, p)->id : "free");
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 100u);

  const planning::PlanningScene planning_scene(map, clearance, 80, [&](const Point2& p) {
    return roadmap.reaches(p, component);
  });
  planning::InitialViewConfig cfg;
  cfg.samples = 300;
  cfg.robot_radius = clearance;
  cfg.scanner.max_range = 60;
  const planning::InitialViewResult plan = planning::plan_initial_views(planning_scene, cfg);
  ASSERT_FALSE(plan.views.empty());
  std::vector<Point2> views;
  for (const auto& v : plan.views) {
    EXPECT_EQ(scene_conflict(scene, v.position, clearance), "") << "view at " << v.position.transpose();
    EXPECT_TRUE(roadmap.reaches(v.position, component)) << v.position.transpose();
    views.push_back(v.position);
  }
  const planning::TourResult tour = planning::plan_tour(roadmap, views.front(), views, {});
  EXPECT_TRUE(tour.skipped.empty()) << "" << tour.skipped.size() << " views unreachable, first: "
                                    << (tour.skipped.empty() ? "" : tour.skipped.front().second);
  // Most of what the robot can reach is covered. Dense old towns (Porto, Cuenca) are at
  // 85-90 %: the unreachable share is estimated by sampling, which misses walls seen only
  // from narrow passages (the coverage ceiling of issue 15 measures it exactly).
  EXPECT_GT(plan.reachable_coverage, 0.80) << plan.brief_report();
}

class RealMapGeometry : public ::testing::TestWithParam<const char*> {};

TEST_P(RealMapGeometry, PlannerAndSceneAgreeAndEveryViewIsReachable) {
  std::string path;
  VANTAGE_REQUIRE_SHARED(path, std::string("osm/") + GetParam());
  for (const bool at_origin : {false, true}) {
    SCOPED_TRACE(at_origin ? "piece at the extract's centre" : "piece at the median building");
    check_piece(middle_piece(read_site_map(path), 110, at_origin));
  }
}


INSTANTIATE_TEST_SUITE_P(Extracts, RealMapGeometry,
                         ::testing::Values("terraced-centre-porto.osm", "campus-oulu.osm",
                                           "residential-higashimurayama.osm",
                                           "residential-allotments-hamburg.osm", "historic-centre-cuenca.osm"),
                         [](const auto& info) {
                           std::string name = info.param;
                           name = name.substr(0, name.find('.'));
                           for (char& c : name)
                             if (c == '-') c = '_';
                           return name;
                         });

/// Touching footprints dissolve into one block (no shared wall is boundary), gaps
/// narrower than the robot close, wider ones stay; heights stay with their parts.
TEST(DissolveFootprints, TouchingAndNearFootprintsBecomeOneBlockWithTheirParts) {
  auto rect = [](const std::string& id, double x0, double y0, double x1, double y1, double h) {
    MapFeature f;
    f.kind = FeatureKind::building;
    f.id = id;
    f.height = h;
    f.polygon.outer = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
    return f;
  };
  SiteMap map;
  map.features = {rect("a", 0, 0, 10, 10, 6), rect("b", 10, 0, 20, 10, 12),  // touching
                  rect("c", 20.4, 0, 30, 10, 9),                             // 0.4 m gap
                  rect("d", 33, 0, 40, 10, 3)};                              // 3 m gap
  EXPECT_EQ(dissolve_footprints(map, 1.0), 1u);
  ASSERT_EQ(map.obstacles().size(), 2u);
  const MapFeature& block = map.features[0];
  EXPECT_EQ(block.id, "a");
  ASSERT_EQ(block.parts.size(), 3u);
  EXPECT_EQ(block.parts[1].id, "b");
  EXPECT_DOUBLE_EQ(*block.parts[1].height, 12);
  EXPECT_DOUBLE_EQ(*block.height, 12);
  EXPECT_NEAR(area(block.polygon), 300, 1e-3);  // 100 + 100 + 96 m² and the closed 0.4 m gap, 4 m²
  EXPECT_TRUE(map.features[1].parts.empty());  // d stays as it was
  EXPECT_EQ(map.features[1].polygon.outer.size(), 4u);
  ASSERT_EQ(map.warnings.size(), 1u);
  EXPECT_NE(map.warnings[0].find("3 footprints"), std::string::npos) << map.warnings[0];
  EXPECT_THROW(dissolve_footprints(map, -1), Error);
}

/// Porto's terraces round their yards: houses meeting corner to corner made a union that
/// touches itself in a point, which Boost calls invalid; the houses then stayed apart, their
/// shared walls boundary to cover (81.4 % stage-1 coverage from `plan-views`, now 100 %).
TEST(DissolveFootprints, TerracesRoundAYardBecomeBlocksThatTouchNothing) {
  const auto path = test::shared_data("osm/terraced-centre-porto.osm");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data missing: " << path;
  test::TempDir dir;
  const std::string crop = dir.file("porto.osm");
  crop_site_map(path.string(), parse_crop_box("-8.6262,41.1501,-8.6228,41.1527"), crop);  // bench/real_sites.sh
  SiteMap map = read_site_map(crop);
  const std::size_t footprints = map.obstacles().size();
  ASSERT_GT(dissolve_footprints(map, 1.0), 0u);
  const auto blockers = map.obstacles();
  EXPECT_LT(blockers.size(), footprints);
  for (std::size_t i = 0; i < blockers.size(); ++i)
    for (std::size_t j = i + 1; j < blockers.size(); ++j)
      ASSERT_GT(ring_distance(blockers[i]->polygon.outer, blockers[j]->polygon.outer), 0.01)
          << blockers[i]->id << " and " << blockers[j]->id << " still touch";
}

}  // namespace
}  // namespace vantage
