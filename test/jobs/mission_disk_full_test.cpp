// Disk full (issue 17, section 4): the disk fills during a scan commit, the delivery's
// checkpoint, the mesh and the report. Simulated with RLIMIT_FSIZE: a write beyond the
// limit fails with EFBIG (the CLI ignores SIGXFSZ), as a full disk fails with ENOSPC.
// Each time the mission exits 1 saying "no space left on device" and naming the file,
// leaves no partial file, the store passes `vantage store check`, and --resume without
// the limit finishes the mission as an uninterrupted run does.
//
// Where the write that fails must be one step's, the test lowers the running mission's
// limit (prlimit(2)) when its progress line says the step has begun: to 1 byte when the
// next write is the step's (a stage-2 scan commit after its drive, the final checkpoint
// after the baselines), between the sizes the uninterrupted run's files have when an
// earlier write of the step must still fit (the voxels before the mesh). The report and
// summary.json are what a resume of a finished mission writes again, so there the limit
// is set in the child before exec: below the report (written first; above the 32 KiB the
// store's index needs to open), then between the report's and the summary's sizes.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>

#include "child_process.hpp"
#include "mission_fixtures.hpp"
#include "test_support.hpp"

namespace vantage::jobs {
namespace {

using nlohmann::json;
using test::file_size_or_zero;
using test::VantageProcess;
using test::vantage_args;
using test_fixtures::view_list;
using test_fixtures::without_timings;

std::string mission_args(const std::string& out) {
  return "mission " + std::string(VANTAGE_SOURCE_DIR) +
         "/test/data/mission_site --seed 3 --voxel 1 --samples 300 --scan-resolution 0.6 --max-views 10"
         " --compare-baseline -o " +
         out;
}

json uninterrupted(const std::string& out) {
  const auto r = test::run_vantage(mission_args(out) + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.exit_code == 0 ? json::parse(r.out) : json();
}

/// After a failed write: exit 1 with the message naming `file`, nothing partial, a store
/// that passes its check.
void expect_clean_failure(VantageProcess& p, const std::string& out, const std::string& file) {
  EXPECT_EQ(p.wait(), 1) << p.err();
  // "vantage: error: [job 'NAME', ]FILE: no space left on device while writing ..."
  EXPECT_NE(p.err().find("vantage: error: "), std::string::npos) << p.err();
  EXPECT_NE(p.err().find(out + "/" + file + ": no space left on device while writing"), std::string::npos) << p.err();
  EXPECT_NE(p.err().find("(File too large)"), std::string::npos) << p.err();
  EXPECT_EQ(test::temporaries_under(out), std::vector<std::string>{});
  const auto check = test::run_vantage("store check " + out + "/site.vantage");
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
}

/// --resume without the limit finishes with the uninterrupted run's result.
void expect_resume_finishes(const std::string& out, const json& expected) {
  const auto r = test::run_vantage(mission_args(out) + " --resume --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json got = json::parse(r.out);
  EXPECT_EQ(view_list(got), view_list(expected));
  EXPECT_EQ(without_timings(got), without_timings(expected))
      << json::diff(without_timings(expected), without_timings(got)).dump(1);
  test_fixtures::expect_one_scan_per_scanned_view(out + "/site.vantage", got);
  EXPECT_EQ(test::temporaries_under(out), std::vector<std::string>{});
}

TEST(MissionDiskFull, AScanCommitOnAFullDiskExitsOneNamingTheStoreAndResumeFinishes) {
  test::TempDir dir;
  const json expected = uninterrupted(dir.file("whole"));
  ASSERT_TRUE(expected.is_object());
  ASSERT_GE(expected.at("stages").at("stage2").at("views").get<int>(), 2) << "the test needs a stage 2";
  const std::string out = dir.file("full");
  VantageProcess p(vantage_args(mission_args(out)));
  // Stage 2 registers the last scan before it picks the view: after the drive's line the
  // next write is the view's scan with its checkpoint.
  ASSERT_TRUE(p.wait_for_line("stage 2, view 2: driving")) << p.err();
  ASSERT_TRUE(p.set_file_size_limit(1));
  expect_clean_failure(p, out, "site.vantage");
  EXPECT_NE(p.err().find("while writing the store (File too large)"), std::string::npos) << p.err();
  EXPECT_FALSE(std::filesystem::exists(out + "/summary.json"));
  expect_resume_finishes(out, expected);
}

TEST(MissionDiskFull, TheMeshTheCheckpointAndTheReportOnAFullDiskExitOneNamingTheFileAndResumeFinishes) {
  test::TempDir dir;
  const json expected = uninterrupted(dir.file("whole"));
  ASSERT_TRUE(expected.is_object());
  auto size = [&](const char* f) { return file_size_or_zero(dir.file("whole/") + f); };
  ASSERT_LT(size("voxels.vdb"), size("model.ply")) << "the test needs the mesh larger than the voxels";
  ASSERT_LT(size("report.html"), size("summary.json")) << "the test needs the summary larger than the report";
  const std::string out = dir.file("full");
  {  // Stopped at the delivery (SIGTERM in the pose graph): phase "model".
    VantageProcess p(vantage_args(mission_args(out)));
    ASSERT_TRUE(p.wait_for_line("model: registering all scans")) << p.err();
    p.signal(SIGTERM);
    ASSERT_EQ(p.wait(), 143) << p.err();
  }
  {  // The mesh: the voxels (written first) fit, the mesh does not.
    VantageProcess p(vantage_args(mission_args(out) + " --resume"));
    ASSERT_TRUE(p.wait_for_line("model: merging the model")) << p.err();
    ASSERT_TRUE(p.set_file_size_limit((size("voxels.vdb") + size("model.ply")) / 2));
    expect_clean_failure(p, out, "model.ply");
    EXPECT_FALSE(std::filesystem::exists(out + "/model.ply"));
  }
  {  // The final checkpoint: nothing is written during the baselines and the ceiling.
    VantageProcess p(vantage_args(mission_args(out) + " --resume"));
    ASSERT_TRUE(p.wait_for_line("model: baseline: the seed's method")) << p.err();
    ASSERT_TRUE(p.set_file_size_limit(1));
    expect_clean_failure(p, out, "site.vantage");
    EXPECT_FALSE(std::filesystem::exists(out + "/summary.json"));
  }
  // Finished, then the report and the summary lost (as a run killed after the final
  // checkpoint leaves them): a resume writes them again.
  ASSERT_EQ(test::run_vantage(mission_args(out) + " --resume").exit_code, 0);
  std::filesystem::remove(out + "/summary.json");
  std::filesystem::remove(out + "/report.html");
  // The store's shared-memory index (site.vantage-shm, 32 KiB) must fit for the store to
  // open; the report is written first, then the summary.
  constexpr std::uintmax_t kShm = 32768;
  ASSERT_LT(kShm, size("report.html")) << "the test needs the report larger than the store's index";
  const std::pair<std::uintmax_t, const char*> report_cases[] = {
      {(kShm + size("report.html")) / 2, "report.html"}, {(size("report.html") + size("summary.json")) / 2, "summary.json"}};
  for (const auto& [limit, file] : report_cases) {
    SCOPED_TRACE(std::string("a limit of ") + std::to_string(limit) + " bytes");
    VantageProcess p(vantage_args(mission_args(out) + " --resume"), limit);
    expect_clean_failure(p, out, file);
    EXPECT_FALSE(std::filesystem::exists(out + "/summary.json"));
  }
  EXPECT_TRUE(std::filesystem::exists(out + "/report.html"));  // written before the summary failed
  expect_resume_finishes(out, expected);
}

}  // namespace
}  // namespace vantage::jobs
