// `vantage map crop` end to end: the summary and --json, the output read back by
// `map info`, and bad input (the box, the output, an empty crop, a broken map) that
// exits 2 naming the problem and leaves no output file.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "site_map_crop_fixture.hpp"
#include "test_support.hpp"

namespace vantage {
namespace {

using test::run_vantage;
using test::TempDir;

std::string q(const std::string& s) { return "'" + s + "'"; }

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Fixture {
  TempDir dir;
  std::string map = dir.file("big.osm"), out = dir.file("small.osm");
  Fixture() { test::write_text(map, test::crop_fixture_osm()); }
};

TEST(MapCropCli, CropsPrintsTheSummaryAndTheOutputReadsBackInMapInfo) {
  Fixture f;
  auto r = run_vantage("map crop " + q(f.map) + " --bbox " + test::kCropBox + " -o " + q(f.out) +
                       " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "osm");
  EXPECT_EQ(j["buildings"], 3);
  EXPECT_EQ(j["input_buildings"], 4);
  EXPECT_EQ(j["ways"], 5);
  EXPECT_EQ(j["relations"], 3);
  EXPECT_EQ(j["nodes"], 19);
  EXPECT_EQ(j["bbox"], nlohmann::json::parse("[10, 50, 10.001, 50.001]"));

  r = run_vantage("map info " + q(f.out) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["buildings"], 3);

  // The one-line summary names the output and the counts.
  r = run_vantage("map crop " + q(f.map) + " --bbox=" + test::kCropBox + " -o " + q(f.out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, f.out + ": 3 buildings (of 4) in 10,50,10.001,50.001: 5 ways, 3 relations, "
                           "19 nodes\n");
}

TEST(MapCropCli, NegativeLongitudesNeedNoEqualsSign) {
  TempDir dir;
  std::string xml = test::crop_fixture_osm();
  // The fixture mirrored into the western hemisphere: lon 10.000x becomes -9.000x.
  for (std::size_t at = 0; (at = xml.find("lon=\"10.", at)) != std::string::npos;)
    xml.replace(at, 8, "lon=\"-9.");
  const std::string map = dir.file("west.osm"), out = dir.file("crop.osm");
  test::write_text(map, xml);
  const auto r = run_vantage("map crop " + q(map) + " --bbox -9.001,50,-9,50.001 -o " + q(out) +
                             " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["buildings"], 3);
}

struct BadCase {
  std::string bbox;     // --bbox value
  std::string message;  // expected in the error
};

TEST(MapCropCli, BadBoxesExitTwoNamingTheFlagAndWriteNothing) {
  Fixture f;
  const BadCase cases[] = {
      {"10,50,10.001", "--bbox '10,50,10.001': expected four comma-separated numbers"},
      {"10,50,10.001,50.001,3", "found 5 values"},
      {"10,fifty,10.001,50.001", "LAT0 'fifty' is not a finite number"},
      {"10,50,nan,50.001", "LON1 'nan' is not a finite number"},
      {"10.001,50,10,50.001", "LON0 (10.001) must be less than LON1 (10)"},
      {"10,50.001,10.001,50", "LAT0 (50.001) must be less than LAT1 (50)"},
      {"190,50,200,50.001", "LON0 (190) is outside [-180, 180]"},
      {"10,-95,10.001,50.001", "LAT0 (-95) is outside [-90, 90]"},
  };
  for (const BadCase& c : cases) {
    const auto r = run_vantage("map crop " + q(f.map) + " " + q("--bbox=" + c.bbox) + " -o " +
                               q(f.out));
    EXPECT_EQ(r.exit_code, 2) << c.bbox << ": " << r.err;
    EXPECT_EQ(r.err.rfind("vantage: error: --bbox", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(f.out)) << c.bbox;
  }
}

TEST(MapCropCli, EmptyCropNamesTheBoxAndTheMapsBuildingCount) {
  Fixture f;
  const auto r =
      run_vantage("map crop " + q(f.map) + " --bbox 11,51,11.001,51.001 -o " + q(f.out));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--bbox 11,51,11.001,51.001 keeps no building: the map has 4 buildings"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("its data spans 10.0002,50.0001,10.005,50.005"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("big.osm"), std::string::npos) << r.err;
  // Nothing written, not even a temporary: the folder holds the input only.
  const auto entries = std::distance(std::filesystem::directory_iterator(f.dir.path()),
                                     std::filesystem::directory_iterator());
  EXPECT_EQ(entries, 1);
}

TEST(MapCropCli, RefusesToOverwriteTheInputAndAMissingFolder) {
  Fixture f;
  const std::string before = slurp(f.map);
  auto r = run_vantage("map crop " + q(f.map) + " --bbox " + test::kCropBox + " -o " + q(f.map));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("the output is the input map; refusing to overwrite it"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(slurp(f.map), before);

  const std::string nowhere = f.dir.file("no/such/folder/small.osm");
  r = run_vantage("map crop " + q(f.map) + " --bbox " + test::kCropBox + " -o " + q(nowhere));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("the output folder " + f.dir.file("no/such/folder") + " does not exist"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(f.dir.file("no")));
}

TEST(MapCropCli, ABrokenMapGivesTheReadersErrorAndNoOutput) {
  Fixture f;
  // The node is never closed: a syntax error on line 3.
  test::write_text(f.map,
                   "<osm version=\"0.6\">\n <node id=\"1\" lat=\"50\" lon=\"10\">\n</osm>\n");
  auto r = run_vantage("map crop " + q(f.map) + " --bbox " + test::kCropBox + " -o " + q(f.out));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("big.osm:3: XML syntax error"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.rfind("vantage: error: ", 0), 0u) << r.err;
  EXPECT_FALSE(std::filesystem::exists(f.out));

  r = run_vantage("map crop " + q(f.dir.file("missing.osm")) + " --bbox " + test::kCropBox +
                  " -o " + q(f.out));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing.osm: cannot open site map"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(f.out));
}

TEST(MapCropCli, HelpDocumentsTheBoxUnits) {
  const auto r = run_vantage("map crop --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("LON0,LAT0,LON1,LAT1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("local metres"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace vantage
