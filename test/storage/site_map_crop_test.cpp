// crop_site_map(): on a hand-written OSM export (site_map_crop_fixture.hpp) a building
// that straddles the box is kept whole, one outside is dropped, a multipolygon with one
// member inside keeps every member and reads as one building with its courtyard, order,
// attributes and tags are unchanged and the box becomes <bounds>; GeoJSON keeps
// features whole with their properties; a real campus extract crops to a mission-size
// site that reads back with the count reported.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <regex>
#include <sstream>

#include "site_map_crop_fixture.hpp"
#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/storage/site_map_crop.hpp"
#include "vantage/storage/site_map_io.hpp"

namespace vantage {
namespace {

using test::TempDir;

// The Linnanmaa campus core of campus-oulu.osm (about 530 m x 520 m): 31 of its 74
// buildings, as `vantage map crop` then `map info` count them.
constexpr const char* kOuluBox = "25.4620,65.0570,25.4732,65.0617";

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// "node/1", "way/100", ... in file order.
std::vector<std::string> element_ids(const std::string& xml) {
  static const std::regex element("<(node|way|relation) id=\"(-?[0-9]+)\"");
  std::vector<std::string> ids;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), element);
       it != std::sregex_iterator(); ++it)
    ids.push_back((*it)[1].str() + "/" + (*it)[2].str());
  return ids;
}

const MapFeature* feature(const SiteMap& map, const std::string& id) {
  for (const MapFeature& f : map.features)
    if (f.id == id) return &f;
  return nullptr;
}

struct Cropped {
  SiteMapCropResult result;
  std::string text;
};

Cropped crop_fixture(const TempDir& dir, bool with_bounds = true) {
  const std::string in = dir.file("big.osm"), out = dir.file("small.osm");
  test::write_text(in, test::crop_fixture_osm(with_bounds));
  Cropped c{crop_site_map(in, parse_crop_box(test::kCropBox), out), ""};
  c.text = slurp(out);
  return c;
}

TEST(SiteMapCrop, OsmKeepsAStraddlingBuildingWholeAndDropsOneOutside) {
  TempDir dir;
  const Cropped c = crop_fixture(dir);
  EXPECT_TRUE(c.result.osm);
  EXPECT_EQ(c.result.ways, 5u);
  EXPECT_EQ(c.result.relations, 3u);
  EXPECT_EQ(c.result.nodes, 19u);
  EXPECT_EQ(c.result.buildings, 3u);
  EXPECT_EQ(c.result.input_buildings, 4u);
  const std::vector<std::string> ids = element_ids(c.text);
  auto has = [&](const std::string& id) { return std::count(ids.begin(), ids.end(), id) == 1; };
  for (const char* id : {"node/1", "node/2", "node/3", "node/4", "way/100"})
    EXPECT_TRUE(has(id)) << id;
  for (const char* id : {"node/9", "node/12", "way/102"}) EXPECT_FALSE(has(id)) << id;

  const SiteMap map = read_site_map(dir.file("small.osm"));
  const MapFeature* straddle = feature(map, "way/100");
  ASSERT_NE(straddle, nullptr);
  EXPECT_EQ(straddle->polygon.outer.size(), 4u);
  EXPECT_EQ(feature(map, "way/102"), nullptr);
  EXPECT_EQ(map.of_kind(FeatureKind::building).size(), 3u);
}

TEST(SiteMapCrop, OsmMultipolygonWithOneMemberInsideKeepsAllAndReadsAsOneBuildingWithItsHole) {
  TempDir dir;
  const Cropped c = crop_fixture(dir);
  const std::vector<std::string> ids = element_ids(c.text);
  for (const char* id : {"way/103", "way/104", "way/105", "relation/200", "node/24", "node/25",
                         "node/30", "node/33"})
    EXPECT_EQ(std::count(ids.begin(), ids.end(), id), 1) << id;
  const SiteMap map = read_site_map(dir.file("small.osm"));
  std::vector<const MapFeature*> parts;
  for (const MapFeature& f : map.features)
    if (f.id == "relation/200") parts.push_back(&f);
  ASSERT_EQ(parts.size(), 1u);
  EXPECT_EQ(parts[0]->kind, FeatureKind::building);
  EXPECT_EQ(parts[0]->polygon.outer.size(), 6u);
  ASSERT_EQ(parts[0]->polygon.holes.size(), 1u);
  EXPECT_EQ(parts[0]->polygon.holes[0].size(), 4u);
  EXPECT_TRUE(map.warnings.empty()) << map.warnings.front();
}

TEST(SiteMapCrop, OsmRelationsFollowTheirKeptMembersAndTaggedNodesInsideStay) {
  TempDir dir;
  const std::vector<std::string> ids = element_ids(crop_fixture(dir).text);
  auto has = [&](const std::string& id) { return std::count(ids.begin(), ids.end(), id) == 1; };
  EXPECT_TRUE(has("relation/203"));  // its node member is kept
  EXPECT_TRUE(has("relation/204"));  // its relation member is kept
  EXPECT_FALSE(has("relation/202"));  // only way 102, dropped
  EXPECT_TRUE(has("node/50"));   // tagged, inside
  EXPECT_FALSE(has("node/51"));  // untagged, inside, in no way
  EXPECT_FALSE(has("node/52"));  // tagged, outside
}

TEST(SiteMapCrop, OsmKeepsOrderAttributesAndTags) {
  TempDir dir;
  const Cropped c = crop_fixture(dir);
  std::vector<std::string> expected = element_ids(test::crop_fixture_osm());
  const std::vector<std::string> dropped{"node/9",  "node/10", "node/11",  "node/12",
                                         "node/51", "node/52", "way/102", "relation/202"};
  std::erase_if(expected, [&](const std::string& id) {
    return std::find(dropped.begin(), dropped.end(), id) != dropped.end();
  });
  EXPECT_EQ(element_ids(c.text), expected);
  // Attributes in their order, escapes and UTF-8 as they were.
  EXPECT_NE(c.text.find("<way id=\"100\" visible=\"true\" version=\"2\" changeset=\"9001\" "
                        "timestamp=\"2021-03-04T05:06:07Z\" user=\"mapper\" uid=\"77\">"),
            std::string::npos)
      << c.text;
  EXPECT_NE(c.text.find("<node id=\"21\" visible=\"true\" version=\"3\" changeset=\"9000\" "
                        "timestamp=\"2020-01-01T00:00:00Z\" user=\"mapper\" uid=\"77\" "
                        "lat=\"50.0001000\" lon=\"10.0008000\""),
            std::string::npos);
  EXPECT_NE(c.text.find("<tag k=\"name\" v=\"Straddle Hall &amp; Hörsaal\""), std::string::npos);
  EXPECT_NE(c.text.find("<member type=\"relation\" ref=\"203\" role=\"\""), std::string::npos);
  EXPECT_EQ(c.text.rfind("<?xml version=\"1.0\" encoding=\"UTF-8\"?>", 0), 0u);
  EXPECT_NE(c.text.find("generator=\"hand-written test fixture\""), std::string::npos);
  const SiteMap map = read_site_map(dir.file("small.osm"));
  const MapFeature* hall = feature(map, "way/100");
  ASSERT_NE(hall, nullptr);
  EXPECT_EQ(hall->name, "Straddle Hall & Hörsaal");
  ASSERT_TRUE(hall->height.has_value());
  EXPECT_DOUBLE_EQ(*hall->height, 6.0);  // building:levels 2 x 3 m
}

TEST(SiteMapCrop, OsmWritesTheBoxAsBoundsReplacingOrInsertingIt) {
  for (const bool with_bounds : {true, false}) {
    TempDir dir;
    const std::string text = crop_fixture(dir, with_bounds).text;
    const std::string bounds =
        "<bounds minlat=\"50\" minlon=\"10\" maxlat=\"50.001\" maxlon=\"10.001\"";
    const std::size_t at = text.find(bounds);
    ASSERT_NE(at, std::string::npos) << text.substr(0, 400);
    EXPECT_EQ(text.find("<bounds", at + 1), std::string::npos);  // only one
    EXPECT_EQ(text.find("<bounds"), at);
    EXPECT_LT(at, text.find("<node"));
  }
}

TEST(SiteMapCrop, GeoJsonKeepsFeaturesWithAVertexInsideWholeWithTheirProperties) {
  using json = nlohmann::ordered_json;
  const json in = json::parse(R"({"type":"FeatureCollection","name":"yard",
    "bbox":[-100,-100,300,300],"features":[
    {"type":"Feature","id":"a",
     "properties":{"kind":"building","zeta":1,"height":7,"alpha":[1,2]},
     "geometry":{"type":"Polygon","coordinates":[[[0,0],[10,0],[10,10],[0,10],[0,0]]]}},
    {"type":"Feature","id":7,"properties":{"kind":"building"},
     "geometry":{"type":"Polygon","coordinates":[[[45,45],[70,45],[70,70],[45,70],[45,45]]]}},
    {"type":"Feature","properties":{"kind":"building","id":"c"},
     "geometry":{"type":"Polygon",
                 "coordinates":[[[200,200],[210,200],[210,210],[200,210],[200,200]]]}},
    {"type":"Feature","properties":{"kind":"site"},
     "geometry":{"type":"Polygon",
                 "coordinates":[[[-100,-100],[300,-100],[300,300],[-100,300],[-100,-100]]]}},
    {"type":"Feature","properties":{"kind":"obstacle","note":"a point"},
     "geometry":{"type":"Point","coordinates":[5.25,5.5]}}]})");
  TempDir dir;
  const std::string src = dir.file("site.geojson"), dst = dir.file("crop.geojson");
  test::write_text(src, in.dump(2));
  const SiteMapCropResult r = crop_site_map(src, parse_crop_box("0,0,50,50"), dst);
  EXPECT_FALSE(r.osm);
  EXPECT_EQ(r.features, 3u);
  EXPECT_EQ(r.buildings, 2u);
  EXPECT_EQ(r.input_buildings, 3u);
  const json out = json::parse(slurp(dst));
  EXPECT_EQ(out["name"], "yard");
  EXPECT_EQ(out["bbox"], json::parse("[0,0,50,50]"));
  ASSERT_EQ(out["features"].size(), 3u);
  // Byte-identical members in the same order (ordered_json compares and dumps in order).
  EXPECT_EQ(out["features"][0].dump(), in["features"][0].dump());
  EXPECT_EQ(out["features"][1].dump(), in["features"][1].dump());
  EXPECT_EQ(out["features"][2].dump(), in["features"][4].dump());
  const SiteMap map = read_site_map(dst);
  EXPECT_EQ(map.frame.crs, MapFrame::Crs::local_metres);
  EXPECT_EQ(map.of_kind(FeatureKind::building).size(), 2u);

  // A box with only the point in it keeps no building: an error naming the box, and
  // the earlier output is left as it was.
  const std::string before = slurp(dst);
  try {
    crop_site_map(src, parse_crop_box("5,5,6,6"), dst);
    ADD_FAILURE() << "an empty crop was written";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("--bbox 5,5,6,6 keeps no building: the map has 3 "
                                         "buildings, and its data spans -100,-100,300,300"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(slurp(dst), before);
}

TEST(SiteMapCrop, ParseCropBoxNamesTheFlagAndTheFault) {
  const CropBox b = parse_crop_box(" 25.46, 65.05 ,25.47,65.06");
  EXPECT_DOUBLE_EQ(b.x0, 25.46);
  EXPECT_DOUBLE_EQ(b.y1, 65.06);
  const std::pair<const char*, const char*> bad[] = {
      {"1,2,3", "expected four comma-separated numbers"},
      {"1,2,3,4,5", "found 5 values"},
      {"", "found 1 value"},
      {"1,x,3,4", "LAT0 'x' is not a finite number"},
      {"1,2,nan,4", "LON1 'nan' is not a finite number"},
      {"1,2,inf,4", "LON1 'inf' is not a finite number"},
      {"3,2,1,4", "LON0 (3) must be less than LON1 (1)"},
      {"1,4,3,4", "LAT0 (4) must be less than LAT1 (4)"},
  };
  for (const auto& [text, message] : bad) {
    try {
      parse_crop_box(text);
      ADD_FAILURE() << "accepted '" << text << "'";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput);
      EXPECT_NE(std::string(e.what()).find("--bbox"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(CropBox({190, 50, 191, 51}).validate(true), Error);
  EXPECT_NO_THROW(CropBox({190, 50, 191, 51}).validate(false));  // metres
}

TEST(SiteMapCrop, RealCampusExtractCropsToAMissionSizeSite) {
  std::string oulu;
  VANTAGE_REQUIRE_SHARED(oulu, "osm/campus-oulu.osm");
  TempDir dir;
  const std::string out = dir.file("linnanmaa.osm");
  const SiteMapCropResult r = crop_site_map(oulu, parse_crop_box(kOuluBox), out);
  EXPECT_GE(r.buildings, 20u);
  EXPECT_LE(r.buildings, 60u);
  EXPECT_LT(r.buildings, r.input_buildings);
  const SiteMap map = read_site_map(out);
  EXPECT_EQ(map.of_kind(FeatureKind::building).size(), r.buildings);
  EXPECT_EQ(map.frame.crs, MapFrame::Crs::wgs84);
}

}  // namespace
}  // namespace vantage
