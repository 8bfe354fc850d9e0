#pragma once
// A small hand-written OSM XML export for `map crop` (storage and CLI tests), around
// the box kCropBox = 10.000,50.000,10.001,50.001 (about 72 m x 111 m):
//   way 100  building "Straddle Hall" with only its south-west corner inside: kept whole
//   way 101  building entirely inside: kept
//   way 102  building entirely outside: dropped, with its nodes
//   relation 200  building multipolygon: outer ring from ways 103 (two nodes inside)
//            and 104 (outside), a courtyard, way 105 (outside): kept with all three
//   relation 202  a route over way 102 only: dropped
//   relation 203  a relation whose one member is the tagged node 50 inside: kept
//   relation 204  a relation of relation 203: kept
//   node 50 tagged, inside: kept; node 51 untagged, inside, in no way: dropped;
//   node 52 tagged, outside: dropped.
// Kept: 5 ways, 3 relations, 19 nodes; 3 buildings of the map's 4.
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <string>

namespace vantage::test {

inline constexpr const char* kCropBox = "10,50,10.001,50.001";

inline std::string crop_fixture_node(std::int64_t id, double lon, double lat,
                                     const std::string& tags = "") {
  char line[300];
  std::snprintf(line, sizeof line,
                " <node id=\"%lld\" visible=\"true\" version=\"3\" changeset=\"9000\" "
                "timestamp=\"2020-01-01T00:00:00Z\" user=\"mapper\" uid=\"77\" lat=\"%.7f\" "
                "lon=\"%.7f\"",
                static_cast<long long>(id), lat, lon);
  if (tags.empty()) return std::string(line) + "/>\n";
  return std::string(line) + ">\n" + tags + " </node>\n";
}

inline std::string crop_fixture_way(std::int64_t id, std::initializer_list<std::int64_t> nodes,
                                    const std::string& tags = "") {
  std::string w = " <way id=\"" + std::to_string(id) +
                  "\" visible=\"true\" version=\"2\" changeset=\"9001\" "
                  "timestamp=\"2021-03-04T05:06:07Z\" user=\"mapper\" uid=\"77\">\n";
  for (std::int64_t n : nodes) w += "  <nd ref=\"" + std::to_string(n) + "\"/>\n";
  return w + tags + " </way>\n";
}

/// The fixture; with_bounds = false leaves out <bounds> (the crop must insert it).
inline std::string crop_fixture_osm(bool with_bounds = true) {
  std::string x =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<osm version=\"0.6\" generator=\"hand-written test fixture\" "
      "copyright=\"OpenStreetMap and contributors\">\n";
  if (with_bounds)
    x += " <bounds minlat=\"49.99\" minlon=\"9.99\" maxlat=\"50.01\" maxlon=\"10.01\"/>\n";
  // Way 100: a corner inside, three outside.
  x += crop_fixture_node(1, 10.0009, 50.0009);
  x += crop_fixture_node(2, 10.0014, 50.0009);
  x += crop_fixture_node(3, 10.0014, 50.0014);
  x += crop_fixture_node(4, 10.0009, 50.0014);
  // Way 101: inside.
  x += crop_fixture_node(5, 10.0002, 50.0002);
  x += crop_fixture_node(6, 10.0004, 50.0002);
  x += crop_fixture_node(7, 10.0004, 50.0004);
  x += crop_fixture_node(8, 10.0002, 50.0004);
  // Way 102: outside.
  x += crop_fixture_node(9, 10.0030, 50.0030);
  x += crop_fixture_node(10, 10.0034, 50.0030);
  x += crop_fixture_node(11, 10.0034, 50.0034);
  x += crop_fixture_node(12, 10.0030, 50.0034);
  // Relation 200's outer ring: 20 and 23 outside, 21 and 22 inside; 24, 25 outside.
  x += crop_fixture_node(20, 10.0020, 50.0001);
  x += crop_fixture_node(21, 10.0008, 50.0001);
  x += crop_fixture_node(22, 10.0008, 50.0008);
  x += crop_fixture_node(23, 10.0020, 50.0008);
  x += crop_fixture_node(24, 10.0030, 50.0008);
  x += crop_fixture_node(25, 10.0030, 50.0001);
  // Its courtyard, outside the box.
  x += crop_fixture_node(30, 10.0022, 50.0003);
  x += crop_fixture_node(31, 10.0022, 50.0006);
  x += crop_fixture_node(32, 10.0026, 50.0006);
  x += crop_fixture_node(33, 10.0026, 50.0003);
  x += crop_fixture_node(50, 10.0005, 50.0007, "  <tag k=\"amenity\" v=\"bench\"/>\n");
  x += crop_fixture_node(51, 10.0005, 50.0006);
  x += crop_fixture_node(52, 10.0050, 50.0050, "  <tag k=\"amenity\" v=\"bench\"/>\n");
  x += crop_fixture_way(100, {1, 2, 3, 4, 1},
                        "  <tag k=\"building\" v=\"university\"/>\n"
                        "  <tag k=\"building:levels\" v=\"2\"/>\n"
                        "  <tag k=\"name\" v=\"Straddle Hall &amp; Hörsaal\"/>\n");
  x += crop_fixture_way(101, {5, 6, 7, 8, 5}, "  <tag k=\"building\" v=\"house\"/>\n");
  x += crop_fixture_way(102, {9, 10, 11, 12, 9}, "  <tag k=\"building\" v=\"yes\"/>\n");
  x += crop_fixture_way(103, {20, 21, 22, 23});
  x += crop_fixture_way(104, {23, 24, 25, 20});
  x += crop_fixture_way(105, {30, 31, 32, 33, 30});
  x +=
      " <relation id=\"200\" visible=\"true\" version=\"4\" changeset=\"9002\">\n"
      "  <member type=\"way\" ref=\"103\" role=\"outer\"/>\n"
      "  <member type=\"way\" ref=\"104\" role=\"outer\"/>\n"
      "  <member type=\"way\" ref=\"105\" role=\"inner\"/>\n"
      "  <tag k=\"building\" v=\"yes\"/>\n"
      "  <tag k=\"type\" v=\"multipolygon\"/>\n"
      " </relation>\n"
      " <relation id=\"202\" visible=\"true\" version=\"1\" changeset=\"9003\">\n"
      "  <member type=\"way\" ref=\"102\" role=\"\"/>\n"
      "  <tag k=\"type\" v=\"route\"/>\n"
      " </relation>\n"
      " <relation id=\"203\" visible=\"true\" version=\"1\" changeset=\"9004\">\n"
      "  <member type=\"node\" ref=\"50\" role=\"\"/>\n"
      "  <tag k=\"type\" v=\"site\"/>\n"
      " </relation>\n"
      " <relation id=\"204\" visible=\"true\" version=\"1\" changeset=\"9005\">\n"
      "  <member type=\"relation\" ref=\"203\" role=\"\"/>\n"
      "  <tag k=\"type\" v=\"collection\"/>\n"
      " </relation>\n"
      "</osm>\n";
  return x;
}

}  // namespace vantage::test
