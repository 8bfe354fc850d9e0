// Tour benchmarks (issue 4 "Tour"): the tour of 100 views on the procedural campus,
// distance matrix included (goal: under 2 s on 2 cores), against baselines measured in
// the same run: the nearest-neighbour tour alone (length ratio and time) and the
// distance matrix on one thread. Then the TSPLIB gap table (eil51, berlin52, kroA100).
// The roadmap is built once per map outside the timed loops (roadmap_bench times it).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <optional>
#include <random>

#include "campus_generator.hpp"
#include "vantage/engine/engine.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/planning/tour.hpp"

namespace {

using namespace vantage;
using namespace vantage::planning;

struct Campus {
  SiteMap map;
  std::optional<Roadmap> roadmap;
  std::vector<Point2> views;
  Point2 start;
};

// A seeded start and 100 views in free space with 1 m clearance, each reachable from
// the start.
const Campus& campus() {
  static const Campus c = [] {
    Campus c;
    c.map = fixtures::make_campus();
    c.roadmap = Roadmap::build(c.map, RoadmapConfig{});
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(0, 800);
    while (c.views.size() < 101) {  // the start and 100 views
      const Point2 p(u(rng), u(rng));
      if (!c.roadmap->in_free_space(p) || c.roadmap->clearance(p) < 1.0) continue;
      if (!c.views.empty()) {
        try {
          c.roadmap->shortest_path(c.views.front(), p);
        } catch (const Error&) {
          continue;
        }
      }
      c.views.push_back(p);
    }
    c.start = c.views.front();
    c.views.erase(c.views.begin());
    return c;
  }();
  return c;
}

Engine& engine() {
  static Engine e(EngineConfig{.threads = 2});
  return e;
}

void BM_TourOf100Views(benchmark::State& state) {
  const Campus& c = campus();
  TourResult t;
  for (auto _ : state)
    engine().execute([&] { t = plan_tour(*c.roadmap, c.start, c.views, TourConfig{}); });
  state.counters["views"] = static_cast<double>(t.order.size());
  state.counters["length_m"] = t.length_m;
  state.counters["nn_length_ratio"] = t.nearest_neighbour_length_m / t.length_m;
  state.counters["matrix_s"] = t.matrix_time_s;
  state.counters["solve_s"] = t.solve_time_s;
}
BENCHMARK(BM_TourOf100Views)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_DistanceMatrix(benchmark::State& state) {
  const Campus& c = campus();
  const bool parallel = state.range(0) != 0;
  for (auto _ : state)
    engine().execute([&] {
      benchmark::DoNotOptimize(path_length_matrix(*c.roadmap, c.start, c.views, false, parallel));
    });
  state.SetLabel(parallel ? "parallel (2 threads)" : "serial baseline");
  state.counters["pairs"] = 100.0 * 101 / 2;
}
BENCHMARK(BM_DistanceMatrix)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

const DistanceMatrix& campus_matrix() {
  static const DistanceMatrix d = [] {
    const Campus& c = campus();
    DistanceMatrix m;
    engine().execute([&] { m = path_length_matrix(*c.roadmap, c.start, c.views); });
    return m;
  }();
  return d;
}

void BM_SolveOnly100Views(benchmark::State& state) {
  const DistanceMatrix& d = campus_matrix();
  TspResult r;
  TspConfig config;
  config.closed = false;
  for (auto _ : state) engine().execute([&] { r = solve_tsp(d, config); });
  state.counters["length_m"] = r.length;
  state.counters["kicks"] = static_cast<double>(r.kicks);
}
BENCHMARK(BM_SolveOnly100Views)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_NearestNeighbourOnly100Views(benchmark::State& state) {
  const DistanceMatrix& d = campus_matrix();
  double len = 0;
  for (auto _ : state) {
    const auto order = nearest_neighbour_tour(d);
    len = tour_length(d, order, false);
    benchmark::DoNotOptimize(len);
  }
  TspConfig config;
  config.closed = false;
  TspResult r;
  engine().execute([&] { r = solve_tsp(d, config); });
  state.counters["length_m"] = len;
  state.counters["length_vs_ils"] = len / r.length;
  state.SetLabel("baseline");
}
BENCHMARK(BM_NearestNeighbourOnly100Views)->Unit(benchmark::kMicrosecond);

struct TsplibCase {
  const char* name;
  double optimum;
};
const TsplibCase kTsplib[] = {{"eil51", 426}, {"berlin52", 7542}, {"kroA100", 21282}};

// The gap table: default budget (deterministic), and one second of time limit.
void BM_Tsplib(benchmark::State& state) {
  const TsplibCase& tc = kTsplib[state.range(0)];
  const std::string path = std::string(VANTAGE_SHARED_DATA) + "/tsplib/" + tc.name + ".tsp";
  TsplibInstance inst;
  try {
    inst = read_tsplib(path);
  } catch (const Error& e) {
    state.SkipWithError(e.what());
    return;
  }
  const DistanceMatrix d = inst.distances();
  TspConfig config;
  if (state.range(1) != 0) {
    config.time_limit_s = 1.0;
    config.kicks = 1000000;
  }
  TspResult r;
  for (auto _ : state) engine().execute([&] { r = solve_tsp(d, config); });
  state.SetLabel(std::string(tc.name) + (state.range(1) ? " 1 s limit" : " default budget"));
  state.counters["length"] = r.length;
  state.counters["gap_pct"] = 100 * (r.length - tc.optimum) / tc.optimum;
  state.counters["nn_gap_pct"] = 100 * (r.construction_length - tc.optimum) / tc.optimum;
  state.counters["kicks"] = static_cast<double>(r.kicks);
}
BENCHMARK(BM_Tsplib)
    ->ArgsProduct({{0, 1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
