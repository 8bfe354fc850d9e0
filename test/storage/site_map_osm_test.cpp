// OpenStreetMap XML: a generated campus export (300 buildings as ways and as
// multipolygon relations with courtyards, rings split over several ways) loads with
// the right counts, areas, holes and heights; incomplete data is skipped with a warning.
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <string>

#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/storage/site_map_io.hpp"

namespace vantage {
namespace {

constexpr double kLon0 = -71.0935, kLat0 = 42.3601;  // a campus in Cambridge, MA

// Writes OSM 0.6 XML the way openstreetmap.org's export does, from shapes given in
// metres east/north of (kLon0, kLat0): each converted with the WGS84 radii of
// curvature at its own latitude, so that areas in metres are known.
class OsmWriter {
 public:
  OsmWriter() {
    xml_ << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         << "<osm version=\"0.6\" generator=\"CGImap 0.8.10 (1234 spike-07.openstreetmap.org)\" "
            "copyright=\"OpenStreetMap and contributors\" "
            "attribution=\"http://www.openstreetmap.org/copyright\" "
            "license=\"http://opendatacommons.org/licenses/odbl/1-0/\">\n"
         << " <bounds minlat=\"42.3550\" minlon=\"-71.1000\" maxlat=\"42.3700\" "
            "maxlon=\"-71.0800\"/>\n";
  }

  // A way through new nodes at the given points (metres); closed repeats the first.
  std::int64_t way(const std::vector<Point2>& pts, bool closed,
                   const std::map<std::string, std::string>& tags = {}) {
    std::vector<std::int64_t> ids;
    for (const Point2& p : pts) ids.push_back(node(p));
    if (closed) ids.push_back(ids.front());
    return way_of(ids, tags);
  }

  std::int64_t way_of(const std::vector<std::int64_t>& node_ids,
                      const std::map<std::string, std::string>& tags = {}) {
    const std::int64_t id = next_way_++;
    ways_ << "  <way id=\"" << id << "\" visible=\"true\" version=\"2\" changeset=\"9001\" "
          << "timestamp=\"2021-03-04T05:06:07Z\" user=\"mapper\" uid=\"77\">\n";
    for (std::int64_t n : node_ids) ways_ << "   <nd ref=\"" << n << "\"/>\n";
    tags_to(ways_, tags);
    ways_ << "  </way>\n";
    return id;
  }

  void relation(const std::vector<std::pair<std::int64_t, std::string>>& members,
                std::map<std::string, std::string> tags) {
    tags["type"] = "multipolygon";
    relations_ << "  <relation id=\"" << next_relation_++ << "\" visible=\"true\" version=\"4\" "
               << "changeset=\"9002\" timestamp=\"2022-01-02T03:04:05Z\" user=\"mapper\" "
                  "uid=\"77\">\n";
    for (const auto& [ref, role] : members)
      relations_ << "   <member type=\"way\" ref=\"" << ref << "\" role=\"" << role << "\"/>\n";
    tags_to(relations_, tags);
    relations_ << "  </relation>\n";
  }

  std::int64_t node(const Point2& metres) {
    const double a = 6378137.0, e2 = 0.00669437999014;
    const double lat_guess = kLat0 + metres.y() / 111132.0;
    const double phi = lat_guess * M_PI / 180, w = 1 - e2 * std::sin(phi) * std::sin(phi);
    const double n = a / std::sqrt(w), m = a * (1 - e2) / std::pow(w, 1.5);
    const double lat = kLat0 + metres.y() / m * 180 / M_PI;
    const double lon = kLon0 + metres.x() / (n * std::cos(phi)) * 180 / M_PI;
    const std::int64_t id = next_node_++;
    char line[200];
    std::snprintf(line, sizeof line,
                  "  <node id=\"%lld\" visible=\"true\" version=\"3\" changeset=\"9000\" "
                  "timestamp=\"2020-01-01T00:00:00Z\" user=\"mapper\" uid=\"77\" lat=\"%.9f\" "
                  "lon=\"%.9f\"/>\n",
                  static_cast<long long>(id), lat, lon);
    nodes_ << line;
    return id;
  }

  std::string str() const {
    return xml_.str() + nodes_.str() + ways_.str() + relations_.str() + "</osm>\n";
  }

 private:
  static void tags_to(std::ostringstream& out, const std::map<std::string, std::string>& tags) {
    for (const auto& [k, v] : tags) out << "   <tag k=\"" << k << "\" v=\"" << v << "\"/>\n";
  }
  std::ostringstream xml_, nodes_, ways_, relations_;
  std::int64_t next_node_ = 100000001, next_way_ = 5000001, next_relation_ = 900001;
};

// A w x h rectangle at (x, y), each side split into `split` edges (real buildings
// have many vertices), counter-clockwise.
std::vector<Point2> rectangle(double x, double y, double w, double h, int split) {
  std::vector<Point2> out;
  const Point2 corners[4] = {{x, y}, {x + w, y}, {x + w, y + h}, {x, y + h}};
  for (int c = 0; c < 4; ++c)
    for (int k = 0; k < split; ++k)
      out.push_back(corners[c] + (corners[(c + 1) % 4] - corners[c]) * (double(k) / split));
  return out;
}

struct Campus {
  std::string xml;
  int buildings = 0, with_courtyard = 0, unparsable_heights = 0;
  double footprint_m2 = 0;
  std::map<std::string, double> heights;  // "way/ID" or "relation/ID" -> metres
};

Campus generate_campus(int count) {
  Campus campus;
  OsmWriter osm;
  const char* height_texts[] = {"12", "12 m", "12.5m", "tall"};
  for (int i = 0; i < count; ++i) {
    const double x = (i % 20) * 60.0, y = (i / 20) * 60.0;
    const double w = 25 + (i % 7) * 3, h = 20 + (i % 4) * 4;
    std::map<std::string, std::string> tags{{"building", i % 3 ? "university" : "yes"},
                                            {"name", "Building " + std::to_string(i)}};
    if (i % 6 == 5) tags["building:levels"] = "4";
    else if (i % 6 < 4) tags["height"] = height_texts[i % 4];
    const std::vector<Point2> outer = rectangle(x, y, w, h, 4);
    const std::vector<Point2> yard = rectangle(x + 8, y + 6, w - 16, h - 12, 2);
    if (i % 5 < 3) {  // a closed way
      osm.way(outer, true, tags);
      campus.footprint_m2 += w * h;
    } else if (i % 5 == 3) {  // one outer way (tagged too, old style) and a courtyard
      const std::int64_t o = osm.way(outer, true, {{"building", "yes"}});
      const std::int64_t in = osm.way(std::vector<Point2>(yard.rbegin(), yard.rend()), true);
      osm.relation({{o, "outer"}, {in, "inner"}}, tags);
      campus.footprint_m2 += w * h - (w - 16) * (h - 12);
      ++campus.with_courtyard;
    } else {  // rings split over ways, one of them reversed
      std::vector<std::int64_t> ring, yard_ring;
      for (const Point2& p : outer) ring.push_back(osm.node(p));
      for (const Point2& p : yard) yard_ring.push_back(osm.node(p));
      const std::int64_t a = osm.way_of({ring.begin(), ring.begin() + 9});
      const std::int64_t b =
          osm.way_of({ring.rbegin(), ring.rend() - 8});  // back from the last to the 8th, reversed
      const std::int64_t c = osm.way_of({ring.back(), ring.front()});
      const std::int64_t d = osm.way_of({yard_ring.begin(), yard_ring.begin() + 5});
      std::vector<std::int64_t> rest(yard_ring.begin() + 4, yard_ring.end());
      rest.push_back(yard_ring.front());
      const std::int64_t e = osm.way_of(rest);
      osm.relation({{b, "outer"}, {d, "inner"}, {a, "outer"}, {e, "inner"}, {c, "outer"}}, tags);
      campus.footprint_m2 += w * h - (w - 16) * (h - 12);
      ++campus.with_courtyard;
    }
    ++campus.buildings;
    if (!tags.count("height") && !tags.count("building:levels")) continue;
    if (tags.count("building:levels")) campus.heights[std::to_string(i)] = 12.0;
    else if (tags["height"] == "tall") ++campus.unparsable_heights;
    else campus.heights[std::to_string(i)] = tags["height"] == "12.5m" ? 12.5 : 12.0;
  }
  osm.way({{0, -30}, {500, -30}}, false, {{"highway", "footway"}});
  osm.way({{0, -40}, {500, -40}}, false, {{"barrier", "fence"}});
  osm.way(rectangle(-30, -30, 2, 20, 1), true, {{"barrier", "wall"}, {"height", "2"}});
  campus.xml = osm.str();
  return campus;
}

TEST(SiteMapOsm, LoadsAGeneratedCampusExport) {
  const Campus campus = generate_campus(300);
  test::TempDir dir;
  const std::string path = dir.file("campus.osm");
  test::write_text(path, campus.xml);
  const SiteMap map = read_site_map(path, {.site_margin = 50});

  EXPECT_EQ(map.frame.crs, MapFrame::Crs::wgs84);
  const auto buildings = map.of_kind(FeatureKind::building);
  ASSERT_EQ(static_cast<int>(buildings.size()), campus.buildings);
  int holes = 0, vertices = 0, tall = 0;
  double footprint = 0;
  std::map<std::string, int> names;
  for (const MapFeature* b : buildings) {
    holes += static_cast<int>(b->polygon.holes.size());
    vertices += static_cast<int>(b->polygon.outer.size());
    footprint += area(b->polygon);
    ++names[b->name];
    if (b->height) ++tall;
    EXPECT_TRUE(b->id.rfind("way/", 0) == 0 || b->id.rfind("relation/", 0) == 0) << b->id;
    if (const auto it = campus.heights.find(b->name.substr(9)); it != campus.heights.end()) {
      ASSERT_TRUE(b->height) << b->name;
      EXPECT_DOUBLE_EQ(*b->height, it->second) << b->name;
    }
  }
  EXPECT_EQ(holes, campus.with_courtyard);
  EXPECT_EQ(vertices, 16 * campus.buildings);
  EXPECT_EQ(tall, static_cast<int>(campus.heights.size()));
  EXPECT_EQ(names.size(), buildings.size());  // no building twice (old-style outer way)
  EXPECT_NEAR(footprint, campus.footprint_m2, campus.footprint_m2 * 1e-4);

  ASSERT_EQ(map.of_kind(FeatureKind::obstacle).size(), 1u);  // the closed wall
  EXPECT_DOUBLE_EQ(*map.of_kind(FeatureKind::obstacle)[0]->height, 2.0);
  int height_warnings = 0, fence_warnings = 0;
  for (const std::string& w : map.warnings) {
    height_warnings += w.find("height 'tall' is not a number of metres") != std::string::npos;
    fence_warnings += w.find("1 barrier ways that are lines") != std::string::npos;
  }
  EXPECT_EQ(height_warnings, campus.unparsable_heights);
  EXPECT_EQ(fence_warnings, 1);
  EXPECT_EQ(map.warnings.size(), static_cast<std::size_t>(campus.unparsable_heights + 1));

  // The site: the features' extent (the wall at x = -30 .. the last column's east
  // side, the fence and footway are lines) grown by 50 m.
  const auto site = map.of_kind(FeatureKind::site);
  ASSERT_EQ(site.size(), 1u);
  EXPECT_TRUE(site[0]->generated);
  double east = 0;
  for (int i = 19; i < 300; i += 20) east = std::max(east, 19 * 60 + 25 + (i % 7) * 3.0);
  const double width = east + 30 + 2 * 50;
  // The generator's metres scale longitude at each node's own latitude, which is
  // not a planar frame: across 900 m of latitude it differs by 1e-4 from a true one.
  EXPECT_NEAR(site[0]->polygon.outer[1].x() - site[0]->polygon.outer[0].x(), width, width * 1e-4);
}

TEST(SiteMapOsm, IncompleteDataIsSkippedWithAWarning) {
  OsmWriter osm;
  const std::int64_t ok = osm.way(rectangle(0, 0, 10, 10, 1), true);
  osm.relation({{ok, "outer"}, {123, "inner"}}, {{"building", "yes"}});  // way 123 not exported
  osm.way(rectangle(20, 0, 10, 10, 1), false, {{"building", "yes"}});     // not closed
  const std::int64_t half = osm.way(rectangle(40, 0, 10, 10, 1), false);
  osm.relation({{half, "outer"}}, {{"building", "yes"}});  // ring does not close
  osm.way(rectangle(60, 0, 10, 10, 1), true, {{"building", "yes"}, {"building:levels", "3"}});
  std::string xml = osm.str();
  test::TempDir dir;
  const std::string path = dir.file("partial.osm");
  test::write_text(path, xml);
  const SiteMap map = read_site_map(path);
  ASSERT_EQ(map.of_kind(FeatureKind::building).size(), 1u);
  EXPECT_DOUBLE_EQ(*map.of_kind(FeatureKind::building)[0]->height, 9.0);
  ASSERT_EQ(map.warnings.size(), 3u);
  EXPECT_NE(map.warnings[0].find("building way is not closed"), std::string::npos);
  EXPECT_NE(map.warnings[1].find("(id relation/900001): member way/123 is not in the file"),
            std::string::npos)
      << map.warnings[1];
  EXPECT_NE(map.warnings[2].find("outer ring does not close"), std::string::npos);
}

// Issue 17: pugixml's as_llong() read a missing id as 0 and "7x" as 7, so two ways
// without ids were one way whose node lists were joined into one ring.
TEST(SiteMapOsm, WaysWithMissingOrDuplicateIdsAreErrorsNotOneRing) {
  const std::string head = "<?xml version=\"1.0\"?>\n<osm version=\"0.6\">\n"
                           " <node id=\"1\" lat=\"0\" lon=\"0\"/>\n <node id=\"2\" lat=\"0\" lon=\"0.0001\"/>\n"
                           " <node id=\"3\" lat=\"0.0001\" lon=\"0.0001\"/>\n <node id=\"4\" lat=\"0.0001\" lon=\"0\"/>\n";
  const std::string ring = "  <nd ref=\"1\"/><nd ref=\"2\"/><nd ref=\"3\"/><nd ref=\"4\"/><nd ref=\"1\"/>\n"
                           "  <tag k=\"building\" v=\"yes\"/>\n";
  const std::pair<std::string, const char*> cases[] = {
      {head + " <way>\n" + ring + " </way>\n <way>\n" + ring + " </way>\n</osm>\n", ":7: <way> has no id"},
      {head + " <way id=\"9\">\n" + ring + " </way>\n <way id=\"9\">\n" + ring + " </way>\n</osm>\n",
       ":11: way 9 appears twice"},
      {head + " <way id=\"7x\">\n" + ring + " </way>\n</osm>\n", "<way> has id '7x', not a whole number"},
      {head + " <way id=\"1e3\">\n" + ring + " </way>\n</osm>\n", "<way> has id '1e3', not a whole number"},
      {head + " <node id=\"4\" lat=\"1\" lon=\"1\"/>\n</osm>\n", ":7: node 4 appears twice"},
      {head + " <way id=\"5\">\n  <nd ref=\"1\"/><nd ref=\"2.5\"/>\n </way>\n</osm>\n",
       "way 5: <nd> has ref '2.5', not a whole number"},
      {head + " <relation id=\"8\"/>\n <relation id=\"8\"/>\n</osm>\n", ":8: relation 8 appears twice"},
  };
  test::TempDir dir;
  const std::string path = dir.file("ids.osm");
  for (const auto& [xml, expected] : cases) {
    test::write_text(path, xml);
    try {
      read_site_map(path);
      ADD_FAILURE() << "read without error: " << expected;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput);
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what() << " / " << expected;
    }
  }
  // Negative ids (JOSM's new objects) are ids like any other.
  test::write_text(path, head + " <way id=\"-3\">\n" + ring + " </way>\n</osm>\n");
  EXPECT_EQ(read_site_map(path).of_kind(FeatureKind::building).size(), 1u);
}

TEST(SiteMapOsm, InvalidBuildingIsSkippedNotFatal) {
  OsmWriter osm;
  osm.way({{0, 0}, {10, 10}, {10, 0}, {0, 10}}, true, {{"building", "yes"}});  // bow-tie
  osm.way(rectangle(20, 0, 10, 10, 1), true, {{"building", "yes"}});
  test::TempDir dir;
  const std::string path = dir.file("bowtie.osm");
  test::write_text(path, osm.str());
  const SiteMap map = read_site_map(path);
  EXPECT_EQ(map.of_kind(FeatureKind::building).size(), 1u);
  ASSERT_EQ(map.warnings.size(), 1u);
  EXPECT_NE(map.warnings[0].find("feature 0 (id way/5000001): outer ring intersects itself"),
            std::string::npos)
      << map.warnings[0];
}

TEST(SiteMapOsm, XmlSyntaxErrorNamesTheLineAndLocalCrsIsRefused) {
  test::TempDir dir;
  const std::string path = dir.file("broken.osm");
  test::write_text(path, "<?xml version=\"1.0\"?>\n<osm version=\"0.6\">\n"
                         " <node id=\"1\" lat=\"1\"\n</osm>\n");
  try {
    read_site_map(path);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.osm:4: XML syntax error"), std::string::npos)
        << e.what();
  }
  OsmWriter osm;
  osm.way(rectangle(0, 0, 10, 10, 1), true, {{"building", "yes"}});
  test::write_text(path, osm.str());
  EXPECT_THROW(read_site_map(path, {.crs = MapFrame::Crs::local_metres}), Error);
  const test::CommandResult r = test::run_vantage("map info '" + path + "' --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"buildings\":1"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace vantage
