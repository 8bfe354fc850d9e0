// Roadmap and path benchmarks (seed sections 4.2.2-4.2.3) on the procedural campus
// (bench/campus_generator.hpp, about 5,000 obstacle vertices): roadmap build with both
// constructions, and path queries with A* against the seed's Dijkstra (no heuristic),
// measured in the same run; the counter `dijkstra_ratio` is Dijkstra's time over A*'s.
#include <benchmark/benchmark.h>

#include <chrono>
#include <random>

#include "campus_generator.hpp"
#include "vantage/planning/roadmap.hpp"

namespace {

using vantage::Point2;
using namespace vantage::planning;

const vantage::SiteMap& campus() {
  static const vantage::SiteMap map = vantage::fixtures::make_campus();
  return map;
}

void BM_RoadmapBuild(benchmark::State& state) {
  RoadmapConfig c;
  c.method = state.range(0) == 0 ? RoadmapMethod::segments : RoadmapMethod::points;
  c.spacing = 1.0;
  std::size_t edges = 0;
  for (auto _ : state) {
    const Roadmap rm = Roadmap::build(campus(), c);
    edges = rm.edges().size();
    benchmark::DoNotOptimize(edges);
  }
  state.SetLabel(to_string(c.method));
  state.counters["obstacle_vertices"] = static_cast<double>(vantage::fixtures::obstacle_vertices(campus()));
  state.counters["edges"] = static_cast<double>(edges);
}
BENCHMARK(BM_RoadmapBuild)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Random query pairs in the largest component's free space, far apart.
std::vector<std::pair<Point2, Point2>> queries(const Roadmap& rm) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 800);
  std::vector<std::pair<Point2, Point2>> out;
  while (out.size() < 64) {
    const Point2 a(u(rng), u(rng)), b(u(rng), u(rng));
    if ((a - b).norm() < 300) continue;
    try {
      rm.shortest_path(a, b);
      out.emplace_back(a, b);
    } catch (const std::exception&) {
    }
  }
  return out;
}

void BM_PathQuery(benchmark::State& state) {
  static const Roadmap rm = Roadmap::build(campus(), RoadmapConfig{});
  static const auto q = queries(rm);
  const bool smooth = state.range(0) != 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& [a, b] = q[i++ % q.size()];
    benchmark::DoNotOptimize(rm.shortest_path(a, b, smooth).length_m);
  }
  // The baseline over the same queries, in the same run.
  auto time_all = [&](auto&& fn) {
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& [a, b] : q) benchmark::DoNotOptimize(fn(a, b));
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  const double astar = time_all([&](const Point2& a, const Point2& b) { return rm.shortest_path(a, b).length_m; });
  const double dijkstra =
      time_all([&](const Point2& a, const Point2& b) { return rm.shortest_path_dijkstra(a, b).length_m; });
  state.SetLabel(smooth ? "A* + smoothing" : "A*");
  state.counters["dijkstra_ratio"] = dijkstra / astar;
  state.counters["roadmap_vertices"] = static_cast<double>(rm.vertices().size());
}
BENCHMARK(BM_PathQuery)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
