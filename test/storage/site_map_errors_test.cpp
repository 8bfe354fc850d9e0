// Every site-map fault: the library's error names the feature and the fault, and
// `vantage map info` exits 2 with `vantage: error: ...`. Plus the CLI's summary.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/storage/site_map_io.hpp"

namespace vantage {
namespace {

std::string map_fixture(const std::string& name) {
  return std::string(VANTAGE_SOURCE_DIR) + "/test/data/maps/" + name;
}

// The BadInput message of reading `path`, or "" when it reads.
std::string read_error(const std::string& path) {
  try {
    read_site_map(path);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    return e.what();
  }
  return "";
}

void expect_cli_error(const std::string& path, const std::string& fault) {
  const test::CommandResult r = test::run_vantage("map info '" + path + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("vantage: error:", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(fault), std::string::npos) << r.err;
}

struct Fault {
  const char* file;
  const char* where;  // feature index and id, or the line
  const char* what;
};

class SiteMapFault : public ::testing::TestWithParam<Fault> {};

TEST_P(SiteMapFault, NamesFeatureAndFaultAndExitsTwo) {
  const Fault& f = GetParam();
  const std::string path = map_fixture(f.file);
  const std::string message = read_error(path);
  EXPECT_EQ(message.rfind(path, 0), 0u) << message;  // names the file first
  EXPECT_NE(message.find(f.where), std::string::npos) << message;
  EXPECT_NE(message.find(f.what), std::string::npos) << message;
  expect_cli_error(path, f.what);
}

INSTANTIATE_TEST_SUITE_P(
    SiteMapFixtures, SiteMapFault,
    ::testing::Values(
        Fault{"bad_self_intersection.geojson", "feature 1 (id bowtie)",
              "outer ring intersects itself (self-intersection) near (5, 5)"},
        Fault{"bad_too_few_vertices.geojson", "feature 1 (id sliver)",
              "outer ring has 2 distinct vertices; a polygon ring needs at least 3"},
        Fault{"bad_unclosed_ring.geojson", "feature 1 (id open)",
              "outer ring is not closed: its first position (0, 0) differs from its last (0, 10)"},
        Fault{"bad_nan.geojson", "feature 1 (id nan)", "coordinates[0][2][1] is NaN"},
        Fault{"bad_infinite.geojson", "feature 1 (id inf)", "coordinates[0][2][1] is infinite"},
        Fault{"bad_non_numeric.geojson", "feature 1 (id text)",
              "coordinates[0][2][0] is not a number: \"ten\""},
        Fault{"bad_nesting.geojson", "feature 1 (id flat)",
              "coordinates[0] must be a ring (an array of [x, y] positions)"},
        Fault{"bad_hole_outside.geojson", "feature 1 (id stray)",
              "hole 1 lies outside the outer ring"},
        Fault{"bad_missing_kind.geojson", "feature 1 (id shed)",
              "missing property 'kind' (building|obstacle|site|keepout|region)"},
        Fault{"bad_unknown_kind.geojson", "feature 1 (id oak)",
              "unknown kind 'tree' (expected building|obstacle|site|keepout|region)"},
        Fault{"bad_syntax.geojson", "bad_syntax.geojson:6:",
              "JSON syntax error at column 3: syntax error while parsing array"}),
    [](const ::testing::TestParamInfo<Fault>& info) {
      std::string name = info.param.file;
      name = name.substr(4, name.find('.') - 4);  // bad_xyz.geojson -> xyz
      return name;
    });

// Faults made inline: the text of one feature after a valid site.
struct InlineFault {
  const char* name;
  const char* geometry;
  const char* what;
};

class SiteMapInlineFault : public ::testing::TestWithParam<InlineFault> {};

TEST_P(SiteMapInlineFault, NamesFeatureAndFault) {
  test::TempDir dir;
  const std::string path = dir.file("map.geojson");
  const std::string site =
      R"({"type":"Feature","properties":{"kind":"site"},"geometry":{"type":"Polygon",)"
      R"("coordinates":[[[-50,-50],[50,-50],[50,50],[-50,50],[-50,-50]]]}})";
  test::write_text(path, R"({"type":"FeatureCollection","features":[)" + site +
                             R"(,{"type":"Feature","id":"x","properties":{"kind":"building"},)"
                             R"("geometry":)" + GetParam().geometry + "}]}");
  const std::string message = read_error(path);
  EXPECT_NE(message.find("feature 1 (id x): "), std::string::npos) << message;
  EXPECT_NE(message.find(GetParam().what), std::string::npos) << message;
  expect_cli_error(path, GetParam().what);
}

INSTANTIATE_TEST_SUITE_P(
    SiteMapGeometry, SiteMapInlineFault,
    ::testing::Values(
        InlineFault{"HoleCrossingOuter",
                    R"({"type":"Polygon","coordinates":[[[0,0],[10,0],[10,10],[0,10],[0,0]],)"
                    R"([[5,5],[15,5],[15,8],[5,8],[5,5]]]})",
                    "hole 1 crosses the outer ring near (10, 5)"},
        InlineFault{"HolesCrossingEachOther",
                    R"({"type":"Polygon","coordinates":[[[0,0],[20,0],[20,20],[0,20],[0,0]],)"
                    R"([[2,2],[8,2],[8,8],[2,8],[2,2]],[[6,6],[12,6],[12,12],[6,12],[6,6]]]})",
                    "its rings intersect each other near (8, 6)"},
        InlineFault{"NestedTooDeep",
                    R"({"type":"Polygon","coordinates":[[[[0,0],[1,0],[1,1],[0,0]]]]})",
                    "coordinates[0][0][0] is an array where a number belongs"},
        InlineFault{"HoleWithSelfIntersection",
                    R"({"type":"Polygon","coordinates":[[[0,0],[20,0],[20,20],[0,20],[0,0]],)"
                    R"([[2,2],[8,8],[8,2],[2,8],[2,2]]]})",
                    "hole 1 intersects itself (self-intersection) near (5, 5)"},
        InlineFault{"Collinear",
                    R"({"type":"Polygon","coordinates":[[[0,0],[5,0],[10,0],[0,0]]]})",
                    "outer ring has zero area"},
        InlineFault{"Spike",
                    R"({"type":"Polygon","coordinates":)"
                    R"([[[0,0],[10,0],[10,10],[10,20],[10,10],[0,10],[0,0]]]})",
                    "outer ring has a spike (an edge doubles back along the one before it) near "
                    "(10, 20)"},
        InlineFault{"MultiPolygonPart",
                    R"({"type":"MultiPolygon","coordinates":[[[[0,0],[1,0],[1,1],[0,0]]],)"
                    R"([[[0,0],[1,0],[1,1]]]]})",
                    "polygon 1 of the MultiPolygon: outer ring is not closed"},
        InlineFault{"MultiPolygonPartGeometry",
                    R"({"type":"MultiPolygon","coordinates":[[[[0,0],[1,0],[1,1],[0,0]]],)"
                    R"([[[0,0],[10,10],[10,0],[0,10],[0,0]]]]})",
                    "polygon 1 of the MultiPolygon: outer ring intersects itself"},
        InlineFault{"UnknownGeometryType", R"({"type":"Polgon","coordinates":[]})",
                    "unknown geometry type 'Polgon'"}),
    [](const ::testing::TestParamInfo<InlineFault>& info) { return info.param.name; });

TEST(SiteMapFile, MissingFileNamesTheFile) {
  const std::string path = "/nonexistent/site.geojson";
  EXPECT_NE(read_error(path).find("/nonexistent/site.geojson: cannot open site map"),
            std::string::npos);
  expect_cli_error(path, "/nonexistent/site.geojson");
}

TEST(SiteMapFile, NotAFeatureCollectionAndEmptyMaps) {
  test::TempDir dir;
  const std::string path = dir.file("f.geojson");
  test::write_text(path, R"({"type":"Polygon","coordinates":[]})");
  EXPECT_NE(read_error(path).find("not a GeoJSON FeatureCollection"), std::string::npos);
  test::write_text(path, R"({"type":"FeatureCollection","features":[]})");
  EXPECT_NE(read_error(path).find("no Polygon or MultiPolygon features"), std::string::npos);
  expect_cli_error(path, "no Polygon or MultiPolygon features");
}

TEST(SiteMapCli, InfoJsonSummary) {
  const test::CommandResult r =
      test::run_vantage("map info '" + map_fixture("local_site.geojson") + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["features"], 5);
  EXPECT_EQ(j["buildings"], 1);
  EXPECT_EQ(j["obstacles"], 1);
  EXPECT_EQ(j["keepouts"], 1);
  EXPECT_EQ(j["regions"], 1);
  EXPECT_EQ(j["vertices"], 4 + 4 + 4 + 4 + 4 + 4);
  EXPECT_EQ(j["crs"], "local");
  EXPECT_DOUBLE_EQ(j["site_area_m2"].get<double>(), 6000.0);
  EXPECT_DOUBLE_EQ(j["building_area_m2"].get<double>(), 500.0);
  EXPECT_NEAR(j["free_area_m2"].get<double>(), 5260.0, 1e-6);
  EXPECT_TRUE(j["warnings"].empty());
}

TEST(SiteMapCli, InfoWarnsOnStderrAndHonoursCrs) {
  const std::string path = map_fixture("lonlat_campus.geojson");
  test::CommandResult r = test::run_vantage("map info '" + path + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["crs"], "wgs84");
  EXPECT_TRUE(j["site_generated"].get<bool>());
  ASSERT_EQ(j["warnings"].size(), 1u);
  EXPECT_EQ(r.err.rfind("vantage: warning: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("Point geometry skipped"), std::string::npos);

  r = test::run_vantage("map info '" + path + "' --crs local --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["crs"], "local");
  EXPECT_LT(j["building_area_m2"].get<double>(), 1e-6);  // degrees read as metres

  r = test::run_vantage("map info '" + path + "' --crs mercator");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.rfind("vantage: error:", 0), 0u) << r.err;
}

// Issue 17: nlohmann parses deep nesting, but describing or copying it recursed once a
// level (SIGSEGV on 100,000 '['); the reader now refuses it first.
TEST(SiteMapErrors, DeeplyNestedJsonIsRefusedNamingTheLine) {
  test::TempDir dir;
  const std::string path = dir.file("deep.geojson");
  test::write_text(path, "{\"type\": \"FeatureCollection\",\n\"features\": [{\"type\": \"Feature\", "
                         "\"properties\": {\"kind\": \"building\"}, \"geometry\": {\"type\": \"Polygon\", "
                         "\"coordinates\": " + std::string(100000, '[') + std::string(100000, ']') + "}}]}\n");
  const std::string message = read_error(path);
  EXPECT_NE(message.find(path + ":2: JSON nests arrays and objects deeper than 100 levels"), std::string::npos)
      << message;
  expect_cli_error(path, "deeper than 100 levels");
  // Brackets inside strings are not nesting.
  test::write_text(path, "{\"type\": \"FeatureCollection\", \"name\": \"" + std::string(500, '[') +
                         "\", \"features\": [{\"type\": \"Feature\", \"properties\": {\"kind\": \"building\"}, "
                         "\"geometry\": {\"type\": \"Polygon\", \"coordinates\": [[[0,0],[10,0],[10,10],[0,0]]]}}]}");
  EXPECT_EQ(read_error(path), "");
}

// Issue 17: grid indices of local coordinates are ints; 1e12 m overflowed them.
TEST(SiteMapErrors, CoordinatesBeyondTheLocalBoundNameTheFeature) {
  test::TempDir dir;
  const std::string path = dir.file("far.geojson");
  auto square = [](const std::string& id, double x) {
    const std::string a = std::to_string(x), b = std::to_string(x + 10);
    return "{\"type\": \"Feature\", \"id\": \"" + id + "\", \"properties\": {\"kind\": \"building\"}, "
           "\"geometry\": {\"type\": \"Polygon\", \"coordinates\": [[[" + a + ",0],[" + b + ",0],[" + b +
           ",10],[" + a + ",10],[" + a + ",0]]]}}";
  };
  test::write_text(path, "{\"type\": \"FeatureCollection\", \"features\": [" + square("near", 0) + ", " +
                         square("far", 1e12) + "]}");
  const std::string message = read_error(path);
  EXPECT_NE(message.find("feature 1 (id far): coordinate (1e+12, 0) lies more than 10,000 km"), std::string::npos)
      << message;
  expect_cli_error(path, "the bound of map coordinates");
  // UTM-sized coordinates stay within the bound.
  test::write_text(path, "{\"type\": \"FeatureCollection\", \"features\": [" + square("utm", 5.0e6) + "]}");
  EXPECT_EQ(read_error(path), "");
}

// Issue 17: a numeric id beyond int64 was read with get<std::int64_t>() and named the
// feature "-1" in every message.
TEST(SiteMapErrors, LargeNumericIdsAreNamedAsWritten) {
  test::TempDir dir;
  const std::string path = dir.file("ids.geojson");
  test::write_text(path, R"({"type": "FeatureCollection", "features": [{"type": "Feature", "id": 18446744073709551615,
    "properties": {"kind": "building"}, "geometry": {"type": "Polygon", "coordinates": [[[0,0],[10,0],[0,0]]]}}]})");
  const std::string message = read_error(path);
  EXPECT_NE(message.find("feature 0 (id 18446744073709551615)"), std::string::npos) << message;
}

TEST(SiteMapCli, InfoHumanSummary) {
  const test::CommandResult r =
      test::run_vantage("map info '" + map_fixture("local_site.geojson") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("local metres (detected)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("building 1, obstacle 1, keepout 1, region 1, site 1"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("6000.0 m2, of which free space 5260.0 m2"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace vantage
