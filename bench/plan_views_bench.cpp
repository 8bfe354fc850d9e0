// Initial-view planning on a campus-size map (bench/campus_generator.hpp: several
// hundred buildings, about 4,400 vertices): time, views and coverage at 250 ... 2000
// uniform samples, on two worker threads (the seed's 2-core target); and the R-tree
// visibility against the brute-force baseline that sweeps every segment of the map,
// per candidate and for the whole plan, with their ratios printed at the end.
#include <benchmark/benchmark.h>
#include <unistd.h>
#include <tbb/task_arena.h>

#include <cstdio>
#include <map>
#include <random>
#include <string>

#include "campus_generator.hpp"
#include "vantage/planning/view_planner.hpp"

namespace {

using namespace vantage;
using namespace vantage::planning;

const SiteMap& campus() {
  static const SiteMap map = fixtures::make_campus();
  return map;
}

tbb::task_arena& two_threads() {
  static tbb::task_arena arena(2);
  return arena;
}

void BM_PlanViews(benchmark::State& state, SegmentSearch search) {
  InitialViewConfig config;
  config.samples = static_cast<std::size_t>(state.range(0));
  config.search = search;
  InitialViewResult r;
  for (auto _ : state) two_threads().execute([&] { r = plan_initial_views(campus(), config); });
  state.counters["views"] = static_cast<double>(r.views.size());
  state.counters["coverage_pct"] = 100 * r.coverage;
  state.counters["reachable_pct"] = 100 * r.reachable_coverage;
  state.counters["candidates"] = static_cast<double>(r.candidates);
  state.counters["uniform_vis_s"] = r.visibility_time_s;
  state.counters["targeted_s"] = r.targeted_time_s;
  state.counters["cover_s"] = r.cover_time_s;
}

// Exact visibility and clipping of 1000 uniform candidates, on one thread.
void BM_Visibility(benchmark::State& state, SegmentSearch search) {
  const PlanningScene scene(campus(), 0.5, 100);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> ux(scene.site_min().x(), scene.site_max().x());
  std::uniform_real_distribution<double> uy(scene.site_min().y(), scene.site_max().y());
  std::vector<Point2> points;
  while (points.size() < 1000) {
    const Point2 p(ux(rng), uy(rng));
    if (scene.is_free(p)) points.push_back(p);
  }
  const ScannerModel model;
  double seen = 0;
  for (auto _ : state) {
    seen = 0;
    for (const Point2& p : points) seen += total_length(scanned_boundary(scene, p, model, search));
    benchmark::DoNotOptimize(seen);
  }
  state.counters["per_candidate_us"] = benchmark::Counter(
      static_cast<double>(points.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["visible_m"] = seen / static_cast<double>(points.size());
}

BENCHMARK_CAPTURE(BM_Visibility, rtree, SegmentSearch::rtree)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Visibility, all_segments, SegmentSearch::all)->Unit(benchmark::kMillisecond);
// CPU is the process's (both worker threads), so that a loaded machine can be told apart.
BENCHMARK_CAPTURE(BM_PlanViews, rtree, SegmentSearch::rtree)
    ->Arg(250)
    ->Arg(500)
    ->Arg(1000)
    ->Arg(2000)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_PlanViews, all_segments, SegmentSearch::all)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(1);

// Prints each R-tree variant's speed-up over its brute-force baseline after the table.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  RatioReporter() : ConsoleReporter(isatty(STDOUT_FILENO) ? OO_ColorTabular : OO_Tabular) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) times_[r.benchmark_name()] = r.GetAdjustedRealTime();
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    ratio("BM_Visibility/rtree", "BM_Visibility/all_segments");
    ratio("BM_PlanViews/rtree/1000/process_time/real_time",
          "BM_PlanViews/all_segments/1000/iterations:1/process_time/real_time");
  }

 private:
  void ratio(const std::string& fast, const std::string& base) {
    if (!times_.count(fast) || !times_.count(base)) return;
    std::printf("%s is %.1fx faster than %s\n", fast.c_str(), times_[base] / times_[fast],
                base.c_str());
  }
  std::map<std::string, double> times_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  std::printf("campus: %zu features, %zu building vertices\n", campus().features.size(),
              fixtures::obstacle_vertices(campus()));
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
