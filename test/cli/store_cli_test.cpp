// `vantage store ...` end to end: real files in, JSON out, exit statuses, and bad
// input that adds nothing and leaves no file behind.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>

#include "test_support.hpp"

namespace vantage {
namespace {

using test::run_vantage;
using test::TempDir;

std::string q(const std::string& s) { return "'" + s + "'"; }

TEST(StoreCli, ImportsTheSharedBunnyAndPclFilesAndListsThem) {
  std::string bunny, pcd;
  VANTAGE_REQUIRE_SHARED(bunny, "registration/bunny/bun000.ply");
  VANTAGE_REQUIRE_SHARED(pcd, "registration/pcl/bun0.pcd");
  TempDir dir;
  const auto store = dir.file("site.vantage");
  auto r = run_vantage("store import " + q(store) + " " + q(bunny) + " " + q(pcd) +
                       " --pose 1,2,3,0,0,0,1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto imported = nlohmann::json::parse(r.out);
  ASSERT_EQ(imported["scans"].size(), 2u);
  EXPECT_EQ(imported["scans"][0]["points"], 40256);
  EXPECT_EQ(imported["scans"][1]["points"], 397);

  r = run_vantage("store ls " + q(store) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto ls = nlohmann::json::parse(r.out);
  ASSERT_EQ(ls["scans"].size(), 2u);
  EXPECT_EQ(ls["points"], 40256 + 397);
  EXPECT_EQ(ls["scans"][0]["name"], "bun000.ply");
  EXPECT_EQ(ls["scans"][1]["normals"], true);
  EXPECT_EQ(ls["scans"][0]["T_world_scan_initial"][3], 1.0);   // tx, row-major
  EXPECT_EQ(ls["scans"][0]["T_world_scan_initial"][11], 3.0);  // tz

  r = run_vantage("store check " + q(store) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["ok"], true);
}

TEST(StoreCli, ExportRoundTripsThroughEveryFormat) {
  std::string pcd;
  VANTAGE_REQUIRE_SHARED(pcd, "registration/pcl/bun0.pcd");
  TempDir dir;
  const auto store = dir.file("s.vantage");
  ASSERT_EQ(run_vantage("store import " + q(store) + " " + q(pcd)).exit_code, 0);
  for (const std::string ext : {"ply", "pcd", "xyz"}) {
    const auto out = dir.file("out." + ext);
    auto r = run_vantage("store export " + q(store) + " 1 " + q(out));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // Re-import the export: same point count.
    const auto again = dir.file("again-" + ext + ".vantage");
    r = run_vantage("store import " + q(again) + " " + q(out) + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["scans"][0]["points"], 397) << ext;
  }
}

TEST(StoreCli, MalformedFileAddsNothingAndExitsTwo) {
  std::string pcd;
  VANTAGE_REQUIRE_SHARED(pcd, "registration/pcl/bun0.pcd");
  TempDir dir;
  const auto bad = dir.file("broken.xyz");
  test::write_text(bad, "1 2 3\n4 5 6\n7 eight 9\n");
  // A new store is not created by a failed import.
  const auto fresh = dir.file("fresh.vantage");
  auto r = run_vantage("store import " + q(fresh) + " " + q(pcd) + " " + q(bad));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.rfind("vantage: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("broken.xyz:3"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(fresh));
  // An existing store keeps exactly what it had.
  const auto store = dir.file("s.vantage");
  ASSERT_EQ(run_vantage("store import " + q(store) + " " + q(pcd)).exit_code, 0);
  r = run_vantage("store import " + q(store) + " " + q(pcd) + " " + q(bad));
  EXPECT_EQ(r.exit_code, 2);
  r = run_vantage("store ls " + q(store) + " --json");
  EXPECT_EQ(nlohmann::json::parse(r.out)["scans"].size(), 1u);
}

TEST(StoreCli, UsageAndMissingThingsExitTwoWithAMessage) {
  TempDir dir;
  auto r = run_vantage("store ls");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("vantage: error:"), std::string::npos);
  r = run_vantage("frobnicate");
  EXPECT_EQ(r.exit_code, 2);
  r = run_vantage("store ls " + q(dir.file("none.vantage")));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("none.vantage: no such store"), std::string::npos) << r.err;
  r = run_vantage("store import " + q(dir.file("s.vantage")) + " " + q(dir.file("nofile.ply")));
  EXPECT_EQ(r.exit_code, 2);
  r = run_vantage("store import " + q(dir.file("s.vantage")) + " /dev/null --pose 1,2,3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--pose"), std::string::npos) << r.err;
}

TEST(StoreCli, ExportOfAMissingScanOrToABadPathLeavesNoFile) {
  std::string pcd;
  VANTAGE_REQUIRE_SHARED(pcd, "registration/pcl/bun0.pcd");
  TempDir dir;
  const auto store = dir.file("s.vantage");
  ASSERT_EQ(run_vantage("store import " + q(store) + " " + q(pcd)).exit_code, 0);
  const auto out = dir.file("o.ply");
  auto r = run_vantage("store export " + q(store) + " 9 " + q(out));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("scan 9"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  r = run_vantage("store export " + q(store) + " 1 " + q(dir.file("no/such/dir/o.ply")));
  EXPECT_EQ(r.exit_code, 2);
  r = run_vantage("store export " + q(store) + " 1 " + q(dir.file("o.obj")));
  EXPECT_EQ(r.exit_code, 2);
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_EQ(e.path().filename().string().find("o."), std::string::npos) << e.path();
  }
}

TEST(StoreCli, HelpDocumentsFlagsWithDefaultsAndVersionPrints) {
  auto r = run_vantage("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--threads"), std::string::npos);
  EXPECT_NE(r.out.find("--trace"), std::string::npos);
  r = run_vantage("store import --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--chunk-size"), std::string::npos);
  EXPECT_NE(r.out.find("65536"), std::string::npos);
  r = run_vantage("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("vantage 0."), std::string::npos);
}

TEST(StoreCli, TraceFileListsTheJobsRun) {
  std::string pcd;
  VANTAGE_REQUIRE_SHARED(pcd, "registration/pcl/bun0.pcd");
  TempDir dir;
  const auto trace = dir.file("trace.json");
  auto r = run_vantage("--trace " + q(trace) + " store import " + q(dir.file("s.vantage")) + " " +
                       q(pcd));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(trace);
  const auto j = nlohmann::json::parse(in);
  std::vector<std::string> names;
  for (const auto& e : j["traceEvents"])
    if (e["ph"] == "X") names.push_back(e["name"]);
  EXPECT_NE(std::find(names.begin(), names.end(), "read bun0.pcd"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "write store"), names.end());
}

}  // namespace
}  // namespace vantage
