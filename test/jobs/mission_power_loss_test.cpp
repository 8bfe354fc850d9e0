// Power loss anywhere (issue 17, section 4): `vantage mission` killed with SIGKILL at 20
// moments spread over every phase of a short mission (stage 1, stage 2, the final pose
// graph, the mesh, the baseline and the report), each time resumed with --resume. Every
// mission ends with the views and scans of an uninterrupted run and a summary.json equal
// to its one apart from timings; after every kill the store passes its check.
//
// The moments are drawn from a seeded generator: a phase's first progress line (a view
// number drawn in the stages), then a delay drawn within the time that phase took in the
// uninterrupted run, cut short at the phase's next line. The report is the last phase and
// lasts tens of milliseconds: a run may end before its kill, which then does not count. Four tests of five kills each (one per phase, the fifth in the
// baseline or the report), each with its own uninterrupted run, so that each stays
// within a minute; together 20 kills.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <signal.h>

#include <random>

#include "child_process.hpp"
#include "mission_fixtures.hpp"
#include "test_support.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage::jobs {
namespace {

using nlohmann::json;
using test::VantageProcess;
using test::vantage_args;
using test_fixtures::read_json;
using test_fixtures::view_list;
using test_fixtures::without_timings;

/// The short mission of mission_stop_test.cpp (skipped views, failed registrations, a
/// stage 2) with the baseline.
std::string mission_args(const std::string& out) {
  return "mission " + std::string(VANTAGE_SOURCE_DIR) +
         "/test/data/mission_site --seed 3 --voxel 1 --samples 300 --scan-resolution 0.6 --max-views 10"
         " --inject scanner-fail=0.7 --compare-baseline -o " +
         out;
}

/// An uninterrupted run: its summary and its progress lines with their times.
struct Reference {
  json summary;
  std::vector<VantageProcess::Line> lines;
  double end_s = 0;
  /// Seconds from the first line containing `text` to the next line (or the end).
  double duration_of(const std::string& text) const {
    for (std::size_t i = 0; i < lines.size(); ++i)
      if (lines[i].text.find(text) != std::string::npos) return (i + 1 < lines.size() ? lines[i + 1].t : end_s) - lines[i].t;
    return -1;
  }
  int views(int stage) const {
    int n = 0;
    for (const auto& v : summary.at("views")) n += v.at("stage").get<int>() == stage;
    return n;
  }
};

Reference uninterrupted(const std::string& out) {
  VantageProcess p(vantage_args(mission_args(out) + " --json"));
  const int status = p.wait();
  EXPECT_EQ(status, 0) << p.err();
  Reference r;
  r.summary = status == 0 ? json::parse(p.out()) : json();
  r.lines = p.lines();
  r.end_s = r.lines.empty() ? 0 : r.lines.back().t;
  return r;
}

struct Kill {
  std::string phase, trigger;
  double delay_s = 0;
};

/// Five kills in the order of the phases, the last in the baseline (`baseline`) or the report.
std::vector<Kill> kill_plan(const Reference& ref, std::uint32_t seed, bool baseline) {
  std::mt19937 rng(seed);
  auto uniform = [&](double hi) { return std::uniform_real_distribution<double>(0, std::max(hi, 0.0))(rng); };
  auto view = [&](int n) { return std::uniform_int_distribution<int>(1, std::max(n, 1))(rng); };
  std::vector<Kill> plan;
  auto add = [&](const std::string& phase, const std::string& trigger) {
    const double d = ref.duration_of(trigger);
    EXPECT_GE(d, 0) << "the uninterrupted run has no line '" << trigger << "'";
    plan.push_back({phase, trigger, uniform(d)});
  };
  const int n1 = ref.views(1);
  add("stage 1", "stage 1, view " + std::to_string(view(n1 - 1)) + " of ");
  add("stage 2", "stage 2, view " + std::to_string(view(ref.views(2))) + ":");
  add("final pose graph", "model: registering all scans");
  add("mesh", "model: merging the model");
  if (baseline)
    add("baseline", std::uniform_int_distribution<int>(0, 1)(rng) ? "model: baseline: stage 1 alone"
                                                                   : "model: baseline: the seed's method");
  else
    add("report", "model: writing the summary and the report");
  return plan;
}

/// The store after a kill: it passes its check and holds no scan twice.
void expect_whole_store(const std::string& store) {
  ScanStore s(store, {.read_only = true});
  const auto report = s.check();
  EXPECT_TRUE(report.ok()) << (report.problems.empty() ? "" : report.problems.front());
  std::set<std::string> names;
  for (const ScanInfo& info : s.scans()) EXPECT_TRUE(names.insert(info.meta.name).second) << info.meta.name;
}

void kill_and_resume(std::uint32_t seed, bool baseline) {
  test::TempDir dir;
  const Reference ref = uninterrupted(dir.file("whole"));
  ASSERT_TRUE(ref.summary.is_object());
  ASSERT_GE(ref.views(1), 2);
  ASSERT_GE(ref.views(2), 1) << "the test needs a stage 2";
  const std::string out = dir.file("killed");
  int landed = 0;
  bool started = false;
  for (const Kill& k : kill_plan(ref, seed, baseline)) {
    SCOPED_TRACE("kill in the " + k.phase + " at '" + k.trigger + "' + " + std::to_string(k.delay_s) + " s");
    VantageProcess p(vantage_args(mission_args(out) + (started ? " --resume" : "")));
    started = true;
    ASSERT_TRUE(p.wait_for_line(k.trigger)) << p.err();
    // The delay, cut short by the phase's end (its next line): a run faster than the
    // uninterrupted one is still killed in the phase.
    p.wait_for_line("", k.delay_s);
    p.signal(SIGKILL);
    const int status = p.wait();
    if (status == 128 + SIGKILL) {
      ++landed;
    } else {
      ASSERT_EQ(status, 0) << p.err();
      EXPECT_EQ(k.phase, "report") << "the run ended before the kill";
    }
    expect_whole_store(out + "/site.vantage");
  }
  VantageProcess last(vantage_args(mission_args(out) + " --resume --json"));
  ASSERT_EQ(last.wait(), 0) << last.err();
  const json got = json::parse(last.out());
  EXPECT_EQ(view_list(got), view_list(ref.summary));
  const json a = without_timings(got), b = without_timings(ref.summary);
  EXPECT_EQ(a, b) << "differences from the uninterrupted run: " << json::diff(b, a).dump(1);
  EXPECT_EQ(without_timings(read_json(out + "/summary.json")), b);
  test_fixtures::expect_one_scan_per_scanned_view(out + "/site.vantage", got);
  EXPECT_EQ(test::temporaries_under(out), std::vector<std::string>{});
  EXPECT_GE(landed, 4);
  std::printf("power loss, seed %u: %d of 5 kills landed\n", seed, landed);
}

TEST(MissionPowerLoss, KilledInEveryPhaseResumesToTheUninterruptedResultA) { kill_and_resume(17001, true); }
TEST(MissionPowerLoss, KilledInEveryPhaseResumesToTheUninterruptedResultB) { kill_and_resume(17002, false); }
TEST(MissionPowerLoss, KilledInEveryPhaseResumesToTheUninterruptedResultC) { kill_and_resume(17003, true); }
TEST(MissionPowerLoss, KilledInEveryPhaseResumesToTheUninterruptedResultD) { kill_and_resume(17004, false); }

}  // namespace
}  // namespace vantage::jobs
