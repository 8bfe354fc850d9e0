// Site-map reading: the GeoJSON model, CRS detection and forcing, the projection,
// the automatic site, overlap merging and skipped geometries.
#include <cmath>
#include <cstdio>
#include <string>

#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/storage/site_map_io.hpp"
#include "vantage/storage/site_projection.hpp"

namespace vantage {
namespace {

std::string map_fixture(const std::string& name) {
  return std::string(VANTAGE_SOURCE_DIR) + "/test/data/maps/" + name;
}

double signed_area(const Ring2& r) {
  double a = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const Point2 &p = r[i], &q = r[(i + 1) % r.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return a / 2;
}

const MapFeature& by_id(const SiteMap& map, const std::string& id) {
  for (const MapFeature& f : map.features)
    if (f.id == id) return f;
  throw std::runtime_error("no feature " + id);
}

// Two lon/lat squares: a WGS84 map unless the span says otherwise.
std::string lonlat_map(double lon, double lat, double size_deg) {
  auto feature = [&](double x, double y) {
    const double e = x + size_deg, n = y + size_deg;
    char text[400];
    std::snprintf(text, sizeof text,
                  R"({"type":"Feature","properties":{"kind":"building"},"geometry":)"
                  R"({"type":"Polygon","coordinates":[[[%.9f,%.9f],[%.9f,%.9f],[%.9f,%.9f],)"
                  R"([%.9f,%.9f],[%.9f,%.9f]]]}})",
                  x, y, e, y, e, n, x, n, x, y);
    return std::string(text);
  };
  return R"({"type":"FeatureCollection","features":[)" + feature(lon, lat) + "," +
         feature(lon + 2 * size_deg, lat + 2 * size_deg) + "]}";
}

// Local-metre map from feature JSON snippets.
std::string collection(const std::vector<std::string>& features) {
  std::string out = R"({"type":"FeatureCollection","features":[)";
  for (std::size_t i = 0; i < features.size(); ++i) out += (i ? "," : "") + features[i];
  return out + "]}";
}

std::string rect_feature(const std::string& kind, const std::string& id, double x0, double y0,
                         double x1, double y1, const std::string& extra = "") {
  char coords[256];
  std::snprintf(coords, sizeof coords, "[[[%g,%g],[%g,%g],[%g,%g],[%g,%g],[%g,%g]]]", x0, y0, x1,
                y0, x1, y1, x0, y1, x0, y0);
  return R"({"type":"Feature","id":")" + id + R"(","properties":{"kind":")" + kind + "\"" + extra +
         R"(},"geometry":{"type":"Polygon","coordinates":)" + coords + "}}";
}

TEST(SiteMapGeoJson, ReadsLocalMapWithHoleKeepoutAndRegion) {
  const SiteMap map = read_site_map(map_fixture("local_site.geojson"));
  EXPECT_EQ(map.frame.crs, MapFrame::Crs::local_metres);
  ASSERT_EQ(map.features.size(), 5u);
  EXPECT_TRUE(map.warnings.empty());
  const MapFeature& hall = by_id(map, "hall");
  EXPECT_EQ(hall.kind, FeatureKind::building);
  EXPECT_EQ(hall.source_index, 1);
  EXPECT_EQ(hall.name, "Main hall");
  ASSERT_TRUE(hall.height);
  EXPECT_DOUBLE_EQ(*hall.height, 12.0);
  ASSERT_EQ(hall.polygon.outer.size(), 4u);  // closing vertex dropped
  ASSERT_EQ(hall.polygon.holes.size(), 1u);
  EXPECT_DOUBLE_EQ(area(hall.polygon), 30 * 20 - 10 * 10);
  EXPECT_DOUBLE_EQ(*by_id(map, "wall").height, 2.5);
  EXPECT_EQ(by_id(map, "pond").kind, FeatureKind::keepout);
  const MapFeature& region = by_id(map, "r1");  // id from properties.id
  EXPECT_EQ(region.kind, FeatureKind::region);
  EXPECT_EQ(region.name, "north yard");
  EXPECT_EQ(map.obstacles().size(), 2u);
  EXPECT_EQ(map.of_kind(FeatureKind::site).size(), 1u);
  EXPECT_FALSE(map.of_kind(FeatureKind::site)[0]->generated);
  EXPECT_NEAR(free_area(map), 6000 - 500 - 40 - 200, 1e-6);
}

TEST(SiteMapGeoJson, NormalisesOrientationOuterCcwHolesCw) {
  const SiteMap map = read_site_map(map_fixture("local_site.geojson"));
  for (const MapFeature& f : map.features) {
    EXPECT_GT(signed_area(f.polygon.outer), 0) << f.id;
    for (const Ring2& hole : f.polygon.holes) EXPECT_LT(signed_area(hole), 0) << f.id;
  }
}

TEST(SiteMapGeoJson, SkipsPointsAndLinesWithAWarning) {
  test::TempDir dir;
  const std::string path = dir.file("mixed.geojson");
  test::write_text(path, collection({
      rect_feature("building", "b", 0, 0, 10, 10),
      R"({"type":"Feature","id":"gate","properties":{},)"
      R"("geometry":{"type":"Point","coordinates":[1,2]}})",
      R"({"type":"Feature","properties":{"kind":"obstacle"},)"
      R"("geometry":{"type":"LineString","coordinates":[[0,0],[5,5]]}})",
      R"({"type":"Feature","properties":{"kind":"building"},"geometry":null})"}));
  const SiteMap map = read_site_map(path);
  ASSERT_EQ(map.warnings.size(), 3u);
  EXPECT_NE(map.warnings[0].find("feature 1 (id gate): Point geometry skipped"), std::string::npos)
      << map.warnings[0];
  EXPECT_NE(map.warnings[1].find("feature 2: LineString geometry skipped"), std::string::npos)
      << map.warnings[1];
  EXPECT_NE(map.warnings[2].find("feature 3: no geometry"), std::string::npos) << map.warnings[2];
  EXPECT_EQ(map.obstacles().size(), 1u);
}

TEST(SiteMapGeoJson, MultiPolygonBecomesOneFeaturePerPolygonWithNumericId) {
  const SiteMap map = read_site_map(map_fixture("lonlat_campus.geojson"));
  int parts = 0;
  for (const MapFeature& f : map.features)
    if (f.id == "42") {
      ++parts;
      EXPECT_EQ(f.source_index, 1);
      EXPECT_EQ(f.name, "labs");
    }
  EXPECT_EQ(parts, 2);
  ASSERT_TRUE(by_id(map, "library").height);
  EXPECT_DOUBLE_EQ(*by_id(map, "library").height, 18.0);  // "18 m"
}

TEST(SiteMapGeoJson, HeightThatIsNotANumberIsIgnoredWithAWarning) {
  test::TempDir dir;
  const std::string path = dir.file("h.geojson");
  test::write_text(path, collection({rect_feature("building", "a", 0, 0, 10, 10,
                                                  R"(,"height":"tall")"),
                                     rect_feature("building", "b", 20, 0, 30, 10,
                                                  R"(,"height":"12.5m")")}));
  const SiteMap map = read_site_map(path);
  EXPECT_FALSE(by_id(map, "a").height);
  EXPECT_DOUBLE_EQ(*by_id(map, "b").height, 12.5);
  ASSERT_EQ(map.warnings.size(), 1u);
  EXPECT_NE(map.warnings[0].find("feature 0 (id a): height \"tall\""), std::string::npos);
}

TEST(SiteMapCrs, DetectsLonLatFromValuesAndCentresTheFrame) {
  const SiteMap map = read_site_map(map_fixture("lonlat_campus.geojson"));
  EXPECT_EQ(map.frame.crs, MapFrame::Crs::wgs84);
  EXPECT_NEAR(map.frame.origin_lon, (8.5470 + 8.5483) / 2, 1e-12);
  EXPECT_NEAR(map.frame.origin_lat, (47.3758 + 47.3764) / 2, 1e-12);
  // The library: 0.0005 deg of longitude by 0.0003 deg of latitude at 47.376 deg,
  // from the WGS84 radii of curvature (metres).
  const double a = 6378137.0, e2 = 0.00669437999014, phi = 47.37615 * M_PI / 180;
  const double w = 1 - e2 * std::sin(phi) * std::sin(phi);
  const double n = a / std::sqrt(w), m = a * (1 - e2) / std::pow(w, 1.5);
  const double expected = (0.0005 * M_PI / 180 * n * std::cos(phi)) * (0.0003 * M_PI / 180 * m);
  EXPECT_NEAR(area(by_id(map, "library").polygon), expected, expected * 1e-4);
}

TEST(SiteMapCrs, LocalMetresWhenValuesSpanMoreThanADegree) {
  test::TempDir dir;
  const std::string path = dir.file("small.geojson");
  test::write_text(path, collection({rect_feature("building", "b", 0, 0, 50, 40)}));
  EXPECT_EQ(read_site_map(path).frame.crs, MapFrame::Crs::local_metres);
  test::write_text(path, lonlat_map(8.0, 47.0, 0.6));  // spans 1.8 degrees
  EXPECT_EQ(read_site_map(path).frame.crs, MapFrame::Crs::local_metres);
  const SiteMap forced = read_site_map(path, {.crs = MapFrame::Crs::wgs84});
  EXPECT_EQ(forced.frame.crs, MapFrame::Crs::wgs84);
  ASSERT_FALSE(forced.warnings.empty());  // the frame is accurate only near its centre
  EXPECT_NE(forced.warnings[0].find("spans"), std::string::npos);
}

TEST(SiteMapCrs, ForcingLocalKeepsDegreesAsMetres) {
  const SiteMap map =
      read_site_map(map_fixture("lonlat_campus.geojson"), {.crs = MapFrame::Crs::local_metres});
  EXPECT_EQ(map.frame.crs, MapFrame::Crs::local_metres);
  EXPECT_NEAR(area(by_id(map, "library").polygon), 0.0005 * 0.0003, 1e-12);
  EXPECT_DOUBLE_EQ(by_id(map, "library").polygon.outer[0].x(), 8.5470);
}

TEST(SiteMapCrs, ForcingWgs84OnMetresNamesTheFeature) {
  test::TempDir dir;
  const std::string path = dir.file("m.geojson");
  test::write_text(path, collection({rect_feature("building", "b", 0, 0, 10, 10),
                                     rect_feature("building", "far", 200, 0, 210, 10)}));
  try {
    read_site_map(path, {.crs = MapFrame::Crs::wgs84});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("feature 1 (id far): coordinate (200, 0)"),
              std::string::npos)
        << e.what();
  }
}

TEST(SiteMapProjection, RoundTripsLonLatToANanodegree) {
  const MapFrame frame{MapFrame::Crs::wgs84, 8.54765, 47.3761};
  const MapProjection projection(frame);
  EXPECT_LT(projection.to_local({8.54765, 47.3761}).norm(), 1e-9);
  for (double dlon = -0.03; dlon <= 0.03; dlon += 0.01)
    for (double dlat = -0.03; dlat <= 0.03; dlat += 0.01) {
      const Point2 input(8.54765 + dlon, 47.3761 + dlat);
      const Point2 back = projection.to_input(projection.to_local(input));
      EXPECT_NEAR(back.x(), input.x(), 1e-9);
      EXPECT_NEAR(back.y(), input.y(), 1e-9);
    }
}

TEST(SiteMapProjection, KnownDistancesAndAxes) {
  const MapProjection projection({MapFrame::Crs::wgs84, 8.5, 47.0});
  const Point2 a = projection.to_local({8.5, 47.0}), b = projection.to_local({8.5, 47.001});
  // 0.001 deg of latitude: the meridian arc, about 111.2 m.
  const double e2 = 0.00669437999014, phi = 47.0005 * M_PI / 180;
  const double m = 6378137.0 * (1 - e2) / std::pow(1 - e2 * std::sin(phi) * std::sin(phi), 1.5);
  EXPECT_NEAR((b - a).norm(), 0.001 * M_PI / 180 * m, 1e-3);
  EXPECT_NEAR((b - a).norm(), 111.2, 0.1);
  EXPECT_NEAR(b.x(), 0, 1e-6);                                    // due north
  EXPECT_GT(projection.to_local({8.501, 47.0}).x(), 75.0);        // east is +x
  const MapProjection copy = projection;
  EXPECT_EQ(copy.to_local({8.5, 47.001}), b);
}

TEST(SiteMapProjection, IdentityForLocalMetres) {
  const MapProjection projection(MapFrame{});
  EXPECT_TRUE(projection.is_identity());
  EXPECT_EQ(projection.to_local({1234.5, -7.25}), Point2(1234.5, -7.25));
  EXPECT_EQ(projection.to_input({1234.5, -7.25}), Point2(1234.5, -7.25));
}

TEST(SiteMapAutoSite, BoundingBoxGrownByTheMargin) {
  test::TempDir dir;
  const std::string path = dir.file("nosite.geojson");
  test::write_text(path, collection({rect_feature("building", "a", 0, 0, 10, 20),
                                     rect_feature("keepout", "k", 30, 5, 40, 10)}));
  const SiteMap map = read_site_map(path, {.site_margin = 5});
  const auto sites = map.of_kind(FeatureKind::site);
  ASSERT_EQ(sites.size(), 1u);
  EXPECT_TRUE(sites[0]->generated);
  EXPECT_EQ(sites[0]->id, "auto-site");
  EXPECT_EQ(sites[0]->source_index, -1);
  EXPECT_DOUBLE_EQ(area(sites[0]->polygon), (40 + 10) * (20 + 10));
  EXPECT_GT(signed_area(sites[0]->polygon.outer), 0);
  EXPECT_NEAR(free_area(map), 50 * 30 - 200 - 50, 1e-9);
  EXPECT_DOUBLE_EQ(area(read_site_map(path).of_kind(FeatureKind::site)[0]->polygon),
                   240.0 * 220.0);  // default margin 100 m
}

TEST(SiteMapAutoSite, NegativeMarginIsRejectedByName) {
  const SiteMapReadOptions options{.site_margin = -1};
  try {
    options.validate();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("site_margin"), std::string::npos);
  }
}

TEST(SiteMapMerge, OverlappingBuildingsMergeKeepingTheLargerHeight) {
  test::TempDir dir;
  const std::string path = dir.file("overlap.geojson");
  test::write_text(path, collection({rect_feature("site", "s", -50, -50, 50, 50),
                                     rect_feature("building", "a", 0, 0, 10, 10, R"(,"height":5)"),
                                     rect_feature("obstacle", "b", 5, 0, 15, 10, R"(,"height":8)"),
                                     rect_feature("building", "touching", 15, 0, 20, 10)}));
  const SiteMap map = read_site_map(path);
  ASSERT_EQ(map.obstacles().size(), 2u);
  const MapFeature& merged = by_id(map, "a");
  EXPECT_EQ(merged.kind, FeatureKind::building);
  EXPECT_DOUBLE_EQ(*merged.height, 8.0);
  EXPECT_NEAR(area(merged.polygon), 150.0, 1e-9);
  EXPECT_EQ(by_id(map, "touching").polygon.outer.size(), 4u);  // sharing a wall is no overlap
  ASSERT_EQ(map.warnings.size(), 1u);
  EXPECT_NE(map.warnings[0].find("feature 1 (id a): overlaps feature 2 (id b); merged"),
            std::string::npos)
      << map.warnings[0];
}

TEST(SiteMapMerge, BuildingInsideAnotherIsAbsorbed) {
  test::TempDir dir;
  const std::string path = dir.file("inside.geojson");
  test::write_text(path, collection({rect_feature("building", "outer", 0, 0, 30, 30),
                                     rect_feature("building", "inner", 10, 10, 20, 20),
                                     rect_feature("keepout", "k", 5, 5, 25, 25)}));
  const SiteMap map = read_site_map(path);
  ASSERT_EQ(map.obstacles().size(), 1u);
  EXPECT_NEAR(area(map.obstacles()[0]->polygon), 900.0, 1e-9);
  EXPECT_EQ(map.of_kind(FeatureKind::keepout).size(), 1u);  // keep-outs never merge
  EXPECT_EQ(map.warnings.size(), 1u);
}

}  // namespace
}  // namespace vantage
