// `vantage batch`: a simulated survey and the Stanford bunny reconstructed into one
// registered model, the report's links worst first, the store only read, and bad input
// refused with nothing left in the output folder.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include <unistd.h>

#include "test_support.hpp"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using test::run_vantage;
using test::TempDir;

const std::string kQuad = std::string(VANTAGE_SOURCE_DIR) + "/examples/quad";

std::string q(const std::string& s) { return "'" + s + "'"; }

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

TEST(BatchCli, ASurveyIsRegisteredAndMergedWithItsLinksWorstFirst) {
  TempDir dir;
  const auto store = dir.file("survey.vantage");
  ASSERT_EQ(run_vantage("sim survey " + q(kQuad) + " -o " + q(store) + " --spacing 30 --scan-resolution 0.5").exit_code,
            0);
  const auto before = fs::file_size(store);
  const auto out = dir.file("out");
  const auto r = run_vantage("batch " + q(store) + " -o " + q(out) + " --truth " + q(store + ".truth.json") +
                             " --map " + q(kQuad + "/site.geojson") + " --mesh-voxel 0.25 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"model.ply", "cloud.ply", "voxels.vdb", "report.html", "batch.json"})
    EXPECT_TRUE(fs::is_regular_file(fs::path(out) / f)) << f;
  const auto j = nlohmann::json::parse(read_text(out + "/batch.json"));
  const int scans = j["scans"].get<int>();
  ASSERT_GT(scans, 10);
  EXPECT_GE(j["registered"].get<int>(), scans * 8 / 10) << j["graph"]["message"];
  EXPECT_GT(j["model"]["triangles"].get<int>(), 1000);
  EXPECT_GT(j["voxels"]["occupied"].get<int>(), 100);
  // Worst first: outliers, weak, good (each by edge error), then gated and failed.
  const std::vector<std::string> order{"outlier", "weak", "good", "gated", "failed"};
  int last = 0;
  for (const auto& l : j["links"]) {
    const int rank = static_cast<int>(std::find(order.begin(), order.end(), l["flag"]) - order.begin());
    ASSERT_LT(rank, 5) << l;
    EXPECT_GE(rank, last);
    last = rank;
    EXPECT_TRUE(l.contains("overlap") && l.contains("rmse_m") && l.contains("inliers")) << l;
    if (l["icp_status"] == "converged") {
      EXPECT_EQ(l["information"].size(), 36u);
      EXPECT_EQ(l["T_target_source"].size(), 16u);
    }
  }
  // Registration brings the crew's poses nearer the truth.
  const auto truth = nlohmann::json::parse(read_text(store + ".truth.json"));
  std::vector<double> initial, final;
  for (const auto& s : truth["scans"]) {
    const auto& t = s["T_world_scan_true"];
    const auto& i = s["T_world_scan_initial"];
    initial.push_back(std::hypot(t[3].get<double>() - i[3].get<double>(), t[7].get<double>() - i[7].get<double>()));
  }
  for (const auto& s : j["scan_results"])
    if (s["status"] == "registered") final.push_back(s["error_m"].get<double>());
  EXPECT_LT(median(final), median(initial));
  EXPECT_LT(median(final), 0.05);
  const std::string html = read_text(out + "/report.html");
  EXPECT_NE(html.find("Links, worst first"), std::string::npos);
  EXPECT_NE(html.find("<svg"), std::string::npos);
  // The store is only read.
  EXPECT_EQ(fs::file_size(store), before);
  const auto ls = run_vantage("store ls " + q(store) + " --json");
  EXPECT_EQ(ls.out.find("\"registered\""), std::string::npos) << ls.out.substr(0, 400);
}

// The registration report opens in a browser: headless Chromium renders it to a picture
// (skipped where Chromium is not installed; the project does not install it).
TEST(BatchCli, TheReportRendersInAHeadlessBrowser) {
  if (std::system("command -v chromium >/dev/null 2>&1") != 0) GTEST_SKIP() << "no chromium";
  TempDir dir;
  const auto store = dir.file("s.vantage");
  ASSERT_EQ(run_vantage("sim survey " + q(kQuad) + " -o " + q(store) + " --spacing 40 --scan-resolution 1").exit_code,
            0);
  ASSERT_EQ(run_vantage("batch " + q(store) + " -o " + q(dir.file("out")) + " --mesh-voxel 0.5 --map " +
                        q(kQuad + "/site.geojson"))
                .exit_code,
            0);
  const std::string png = dir.file("report.png");
  const std::string cmd = "timeout 120 chromium --headless=new --no-sandbox --disable-gpu --window-size=1100,1400 "
                          "--screenshot=" + q(png) + " " + q("file://" + dir.file("out") + "/report.html") +
                          " >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  ASSERT_TRUE(fs::exists(png));
  EXPECT_GT(fs::file_size(png), 20000u);  // a page with its cards, graph and tables, not a blank one
}

TEST(BatchCli, TheBunnyIsReconstructedAtItsOwnScale) {
  std::string b0, b45;
  VANTAGE_REQUIRE_SHARED(b0, "registration/bunny/bun000.ply");
  VANTAGE_REQUIRE_SHARED(b45, "registration/bunny/bun045.ply");
  TempDir dir;
  const auto store = dir.file("bunny.vantage");
  ASSERT_EQ(run_vantage("store import " + q(store) + " " + q(b0)).exit_code, 0);
  // bun.conf's pose of bun045 moved by about 2 degrees and 3 mm.
  ASSERT_EQ(run_vantage("store import " + q(store) + " " + q(b45) +
                        " --pose=-0.049,-0.0004,-0.0109,-0.0055,0.2775,0.0039,0.9607")
                .exit_code,
            0);
  const auto r = run_vantage("batch " + q(store) + " -o " + q(dir.file("out")) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["registered"], 2) << r.out;
  EXPECT_LT(j["scale"]["factor"].get<double>(), 0.05);
  EXPECT_GT(j["triangles"].get<int>(), 1000);
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// `mpirun` on loopback: --oversubscribe for more ranks than cores, --allow-run-as-root where
// the tests run as root.
std::string mpirun() { return std::string("mpirun ") + (::geteuid() == 0 ? "--allow-run-as-root " : "") + "--oversubscribe "; }

// mpirun -np 2 and 3 on loopback (--oversubscribe; --allow-run-as-root where the tests run
// as root) give the single process's poses, links and mesh, bitwise: ICP per pair does not
// depend on the rank that runs it, and rank 0 solves the graph from the links in pair order.
TEST(BatchCli, MpirunGivesTheSameResultOnAnyNumberOfRanks) {
  if (std::system("command -v mpirun >/dev/null 2>&1") != 0) GTEST_SKIP() << "no mpirun";
  TempDir dir;
  const auto store = dir.file("survey.vantage");
  ASSERT_EQ(run_vantage("sim survey " + q(kQuad) + " -o " + q(store) + " --spacing 30 --scan-resolution 1").exit_code,
            0);
  const std::string flags = " --mesh-voxel 0.3 --json";
  const auto one = run_vantage("batch " + q(store) + " -o " + q(dir.file("n1")) + flags);
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto single = nlohmann::json::parse(read_text(dir.file("n1") + "/batch.json"));
  ASSERT_GT(single["edges"].get<int>(), 5);
  for (int n : {2, 3}) {
    const std::string out = dir.file("n" + std::to_string(n));
    const std::string cmd = mpirun() + "-np " + std::to_string(n) + " '" + VANTAGE_CLI_PATH + "' batch " +
                            q(store) + " -o " + q(out) + flags + " >" + q(out + ".stdout") + " 2>" +
                            q(out + ".stderr") + " </dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << read_text(out + ".stderr");
    const auto printed = nlohmann::json::parse(read_text(out + ".stdout"));  // rank 0's alone
    if (printed["ranks"].get<int>() == 1) GTEST_SKIP() << "vantage was built without MPI";
    EXPECT_EQ(printed["ranks"].get<int>(), n);
    const auto j = nlohmann::json::parse(read_text(out + "/batch.json"));
    ASSERT_EQ(j["scan_results"].size(), single["scan_results"].size());
    for (std::size_t i = 0; i < j["scan_results"].size(); ++i)
      EXPECT_EQ(j["scan_results"][i]["T_world_scan"], single["scan_results"][i]["T_world_scan"]) << "scan " << i;
    EXPECT_EQ(j["links"], single["links"]);
    EXPECT_TRUE(read_bytes(out + "/model.ply") == read_bytes(dir.file("n1") + "/model.ply")) << n << " ranks";
  }
}

// --incremental after new scans joined the store: only the pairs with a new scan are
// registered, and the poses and links are those of a full run on the grown store.
TEST(BatchCli, IncrementalGivesAFullRunsResultRegisteringOnlyTheNewPairs) {
  TempDir dir;
  const auto survey = dir.file("survey.vantage");
  ASSERT_EQ(run_vantage("sim survey " + q(kQuad) + " -o " + q(survey) + " --spacing 30 --scan-resolution 1").exit_code,
            0);
  const auto truth = nlohmann::json::parse(read_text(survey + ".truth.json"));
  const std::size_t n = truth["scans"].size();
  ASSERT_GT(n, 12u);
  // The store as the robot grows it: every scan with its stored initial pose, the last four later.
  const auto store = dir.file("grown.vantage");
  auto import = [&](std::size_t k) {
    const auto& s = truth["scans"][k];
    const std::string ply = dir.file("scan" + std::to_string(k) + ".ply");
    ASSERT_EQ(run_vantage("store export " + q(survey) + " " + std::to_string(s["id"].get<int>()) + " " + q(ply)).exit_code,
              0);
    const auto& m = s["T_world_scan_initial"];
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = m[4 * r + c].get<double>();
    const Eigen::Quaterniond qr(R);
    char pose[256];
    std::snprintf(pose, sizeof pose, "--pose=%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", m[3].get<double>(),
                  m[7].get<double>(), m[11].get<double>(), qr.x(), qr.y(), qr.z(), qr.w());
    ASSERT_EQ(run_vantage("store import " + q(store) + " " + q(ply) + " " + pose).exit_code, 0);
  };
  for (std::size_t k = 0; k + 4 < n; ++k) import(k);
  const std::string flags = " --mesh-voxel 0.3 --json";
  auto r = run_vantage("batch " + q(store) + " -o " + q(dir.file("inc")) + " --incremental" + flags);
  ASSERT_EQ(r.exit_code, 0) << r.err;  // no earlier run there: a full one
  EXPECT_EQ(nlohmann::json::parse(r.out)["reused_links"], 0);
  for (std::size_t k = n - 4; k < n; ++k) import(k);
  r = run_vantage("batch " + q(store) + " -o " + q(dir.file("inc")) + " --incremental" + flags);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const int reused = nlohmann::json::parse(r.out)["reused_links"].get<int>();
  r = run_vantage("batch " + q(store) + " -o " + q(dir.file("full")) + flags);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto inc = nlohmann::json::parse(read_text(dir.file("inc") + "/batch.json"));
  const auto full = nlohmann::json::parse(read_text(dir.file("full") + "/batch.json"));
  EXPECT_GT(reused, 0);
  EXPECT_LT(reused, static_cast<int>(full["pairs"].get<int>()));
  ASSERT_EQ(inc["scan_results"].size(), n);
  for (std::size_t i = 0; i < n; ++i)
    EXPECT_EQ(inc["scan_results"][i]["T_world_scan"], full["scan_results"][i]["T_world_scan"]) << "scan " << i;
  EXPECT_EQ(inc["links"], full["links"]);
  // Other settings than the last run's: refused, naming its batch.json.
  r = run_vantage("batch " + q(store) + " -o " + q(dir.file("inc")) + " --incremental --neighbors 3" + flags);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("batch.json"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("other settings"), std::string::npos) << r.err;
}

// A rank that fails (here rank 1, given a store its machine does not have: MPMD launch)
// ends the job on every rank with an error naming the rank and the step, and nothing is
// written to the output folder.
TEST(BatchCli, ARankThatFailsEndsTheJobNamingItAndTheStep) {
  if (std::system("command -v mpirun >/dev/null 2>&1") != 0) GTEST_SKIP() << "no mpirun";
  TempDir dir;
  const auto store = dir.file("survey.vantage");
  ASSERT_EQ(run_vantage("sim survey " + q(kQuad) + " -o " + q(store) + " --spacing 60 --scan-resolution 1").exit_code,
            0);
  const std::string out = dir.file("out");
  const std::string app = std::string(" '") + VANTAGE_CLI_PATH + "' batch ";
  const std::string cmd = mpirun() + "-np 1" + app + q(store) + " -o " + q(out) + " : -np 1" + app +
                          q(dir.file("elsewhere.vantage")) + " -o " + q(out) + " >" + q(dir.file("stdout")) + " 2>" +
                          q(dir.file("stderr")) + " </dev/null";
  const int status = std::system(cmd.c_str());
  const std::string err = read_text(dir.file("stderr"));
  if (err.find("rank") == std::string::npos && status == 0) GTEST_SKIP() << "vantage was built without MPI";
  EXPECT_NE(status, 0);
  EXPECT_NE(err.find("rank 1 of 2 failed in 'index'"), std::string::npos) << err;
  EXPECT_NE(err.find("elsewhere.vantage"), std::string::npos) << err;
  for (const char* f : {"model.ply", "cloud.ply", "voxels.vdb", "report.html", "batch.json"})
    EXPECT_FALSE(fs::exists(fs::path(out) / f)) << f;
}

TEST(BatchCli, BadInputExitsTwoAndLeavesNothingInTheOutputFolder) {
  TempDir dir;
  auto r = run_vantage("batch " + q(dir.file("none.vantage")) + " -o " + q(dir.file("out")));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("none.vantage"), std::string::npos) << r.err;

  const auto store = dir.file("s.vantage");
  ASSERT_EQ(run_vantage("sim survey " + q(kQuad) + " -o " + q(store) + " --spacing 60 --scan-resolution 1").exit_code,
            0);
  const auto truth = dir.file("truth.json");
  test::write_text(truth, "{\"scans\": [{\"id\": 1, \"T_world_scan_true\": [1, 2]}]}");
  const auto out = dir.file("out2");
  r = run_vantage("batch " + q(store) + " -o " + q(out) + " --truth " + q(truth));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("truth.json"), std::string::npos) << r.err;
  EXPECT_TRUE(!fs::exists(out) || fs::is_empty(out));

  // A damaged batch.json of the last run: --incremental refuses it, naming it.
  const auto last = dir.file("last");
  fs::create_directories(last);
  for (const std::string& bad : {std::string("{\"config\": 1"), std::string("{\"config\": {}, \"scan_results\": [], \"links\": [{\"iterations\": 1e300}]}"),
                                std::string(5000, '[')}) {
    test::write_text(last + "/batch.json", bad);
    r = run_vantage("batch " + q(store) + " -o " + q(last) + " --incremental --mesh-voxel 0.5");
    EXPECT_EQ(r.exit_code, 2) << bad.substr(0, 60);
    EXPECT_NE(r.err.find("batch.json"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(last + "/model.ply"));
  }

  test::write_text(dir.file("file"), "x");
  r = run_vantage("batch " + q(store) + " -o " + q(dir.file("file")));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a folder"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace vantage
