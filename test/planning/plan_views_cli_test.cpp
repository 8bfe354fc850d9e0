// `vantage plan-views`: the JSON summary, the output files, and bad input (exit 2).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace vantage::test {
namespace {

const std::string kHallway = std::string(VANTAGE_SOURCE_DIR) + "/examples/hallway/site.geojson";

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(PlanViewsCli, JsonSummaryAndOutputFilesForTheHallway) {
  TempDir dir;
  const std::string views = dir.file("views.geojson"), svg = dir.file("hallway.svg");
  const CommandResult r =
      run_vantage("plan-views '" + kHallway + "' --samples 200 --seed 4 --json -o '" + views +
                  "' --svg '" + svg + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << "one object on stdout: " << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* key : {"views", "boundary_length_m", "covered_length_m", "coverage",
                          "reachable_coverage", "candidates", "time_s"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_TRUE(j["views"].is_number_integer());
  EXPECT_LE(j["views"].get<int>(), 10);
  EXPECT_NEAR(j["boundary_length_m"].get<double>(), 192.0, 1e-6);
  EXPECT_NEAR(j["coverage"].get<double>(), 1.0, 1e-9);
  EXPECT_GE(j["candidates"].get<int>(), 200);
  EXPECT_NE(r.err.find("views, coverage"), std::string::npos) << r.err;

  const nlohmann::json g = nlohmann::json::parse(slurp(views));
  EXPECT_EQ(g["type"], "FeatureCollection");
  ASSERT_EQ(g["features"].size(), j["views"].get<std::size_t>());
  double sum = 0;
  for (std::size_t i = 0; i < g["features"].size(); ++i) {
    const auto& f = g["features"][i];
    EXPECT_EQ(f["geometry"]["type"], "Point");
    EXPECT_EQ(f["properties"]["index"].get<std::size_t>(), i);
    const double x = f["geometry"]["coordinates"][0], y = f["geometry"]["coordinates"][1];
    EXPECT_TRUE(x > 0 && x < 60 && y > 0 && y < 12) << x << ", " << y;
    EXPECT_LE(f["properties"]["new_length_m"].get<double>(),
              f["properties"]["visible_length_m"].get<double>() + 1e-9);
    sum += f["properties"]["new_length_m"].get<double>();
  }
  EXPECT_NEAR(sum, j["covered_length_m"].get<double>(), 1e-6);
  const std::string figure = slurp(svg);
  EXPECT_EQ(figure.rfind("<svg", 0), 0u);
  EXPECT_NE(figure.find("</svg>"), std::string::npos);
  EXPECT_NE(figure.find("<circle"), std::string::npos);
  for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << "temporary left behind";
}

TEST(PlanViewsCli, SameViewsAtOneAndTwoThreads) {
  const std::string args = " plan-views '" + kHallway + "' --samples 150 --seed 9 --json";
  const CommandResult one = run_vantage("--threads 1" + args),
                      two = run_vantage("--threads 2" + args);
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(nlohmann::json::parse(one.out)["positions"],
            nlohmann::json::parse(two.out)["positions"]);
}

TEST(PlanViewsCli, LonLatMapGetsLonLatViews) {
  // A 60 m x 40 m walled yard with one building, in lon/lat near Zurich.
  TempDir dir;
  const std::string map = dir.file("yard.geojson"), views = dir.file("views.geojson");
  const double lon = 8.54, lat = 47.37, dlon = 60 / 75300.0, dlat = 40 / 111200.0;
  std::ostringstream s;
  s.precision(12);
  s << R"({"type":"FeatureCollection","features":[{"type":"Feature","properties":{"kind":"site"},)"
    << R"("geometry":{"type":"Polygon","coordinates":[[[)" << lon << "," << lat << "],["
    << lon + dlon << "," << lat << "],[" << lon + dlon << "," << lat + dlat << "],[" << lon << ","
    << lat + dlat << "],[" << lon << "," << lat
    << R"(]]]}},{"type":"Feature","properties":{"kind":"building"},)"
    << R"("geometry":{"type":"Polygon","coordinates":[[[)" << lon + dlon / 3 << ","
    << lat + dlat / 3 << "],[" << lon + dlon / 2 << "," << lat + dlat / 3 << "],[" << lon + dlon / 2
    << "," << lat + dlat / 2 << "],[" << lon + dlon / 3 << "," << lat + dlat / 2 << "],["
    << lon + dlon / 3 << "," << lat + dlat / 3 << "]]]}}]}";
  write_text(map, s.str());
  const CommandResult r =
      run_vantage("plan-views '" + map + "' --samples 100 --json -o '" + views + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["crs"], "wgs84");
  EXPECT_GT(j["coverage"].get<double>(), 0.99);
  const nlohmann::json g = nlohmann::json::parse(slurp(views));
  ASSERT_FALSE(g["features"].empty());
  for (const auto& f : g["features"]) {
    const double x = f["geometry"]["coordinates"][0], y = f["geometry"]["coordinates"][1];
    EXPECT_TRUE(x > lon && x < lon + dlon && y > lat && y < lat + dlat) << x << ", " << y;
  }
}

TEST(PlanViewsCli, AClosedCourtyardIsUnreachableUnlessEveryFreeSpaceIsAsked) {
  // A 100 m x 100 m site with a 40 m x 40 m block round a 16 m x 16 m courtyard: the robot
  // on the streets cannot enter it, so its 64 m of walls are unreachable, not uncovered.
  TempDir dir;
  const std::string map = dir.file("courtyard.geojson"), views = dir.file("views.geojson");
  write_text(map, R"({"type":"FeatureCollection","features":[
    {"type":"Feature","properties":{"kind":"site"},"geometry":{"type":"Polygon","coordinates":[[[0,0],[100,0],[100,100],[0,100],[0,0]]]}},
    {"type":"Feature","properties":{"kind":"building","id":"block"},"geometry":{"type":"Polygon","coordinates":[
      [[30,30],[70,30],[70,70],[30,70],[30,30]],[[42,42],[42,58],[58,58],[58,42],[42,42]]]}}]})");
  const CommandResult r = run_vantage("plan-views '" + map + "' --samples 400 --max-range 60 --json -o '" + views + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["boundary_length_m"].get<double>(), 160 + 64 + 400, 1e-6);  // block, courtyard, site
  EXPECT_GE(j["unreachable_length_m"].get<double>(), 64 - 1e-6);
  EXPECT_GT(j["reachable_coverage"].get<double>(), 0.99);
  const nlohmann::json street = nlohmann::json::parse(slurp(views));
  ASSERT_FALSE(street["features"].empty());
  for (const auto& f : street["features"]) {
    const double x = f["geometry"]["coordinates"][0], y = f["geometry"]["coordinates"][1];
    EXPECT_FALSE(x > 42 && x < 58 && y > 42 && y < 58) << "a view in the courtyard: " << x << ", " << y;
  }
  // Asked to, the planner puts a view in the courtyard and covers its walls too.
  const CommandResult all =
      run_vantage("plan-views '" + map + "' --samples 400 --max-range 60 --all-free-space --json -o '" + views + "'");
  ASSERT_EQ(all.exit_code, 0) << all.err;
  EXPECT_LT(nlohmann::json::parse(all.out)["unreachable_length_m"].get<double>(), 1.0);
  bool inside = false;
  const nlohmann::json anywhere = nlohmann::json::parse(slurp(views));
  for (const auto& f : anywhere["features"]) {
    const double x = f["geometry"]["coordinates"][0], y = f["geometry"]["coordinates"][1];
    inside = inside || (x > 42 && x < 58 && y > 42 && y < 58);
  }
  EXPECT_TRUE(inside);
}

TEST(PlanViewsCli, BadInputExitsTwoAndWritesNothing) {
  TempDir dir;
  const std::string views = dir.file("views.geojson");
  struct Case {
    std::string args, expect;
  };
  const Case cases[] = {
      {"plan-views '" + dir.file("missing.geojson") + "' -o '" + views + "'", "missing.geojson"},
      {"plan-views '" + kHallway + "' --max-grazing 95 -o '" + views + "'", "--max-grazing"},
      {"plan-views '" + kHallway + "' --samples 0 -o '" + views + "'", "--samples"},
      {"plan-views '" + kHallway + "' --fov 0", "--fov"},
      {"plan-views '" + kHallway + "' --min-range 5 --max-range 4", "max_range"},
      {"plan-views '" + kHallway + "' --robot-radius 7 -o '" + views + "'", "no free space"},
  };
  for (const Case& c : cases) {
    const CommandResult r = run_vantage(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find("vantage: error:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(std::filesystem::exists(views)) << c.args;
  }
}

TEST(PlanViewsCli, HelpNamesUnitsAndDefaults) {
  const CommandResult r = run_vantage("plan-views --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* text : {"--samples", "--seed", "--min-range", "--max-range", "--max-grazing",
                           "--fov", "--heading", "--overlap", "--min-gain", "--robot-radius",
                           "--svg", "--json", "degrees", "metres", "70", "360", "1000"})
    EXPECT_NE(r.out.find(text), std::string::npos) << text;
}

}  // namespace
}  // namespace vantage::test
