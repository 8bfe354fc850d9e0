// Engine throughput: 10,000 tiny jobs (independent, a chain, a random DAG) through
// vantage::Engine, against a serial loop calling the same functions and against raw
// tbb::task_group (with hand-rolled dependency counting for the chain and the DAG),
// all measured in the same run. Prints the engine's overhead per job at the end.
//
//   build-engine/bench/engine_bench [--benchmark_filter=dag]
#include <benchmark/benchmark.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "vantage/engine/engine.hpp"

namespace {

constexpr std::size_t kJobs = 10'000;

std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

struct Shape {
  std::string name;
  std::vector<std::vector<std::size_t>> deps;
  std::vector<std::vector<std::size_t>> dependents;
};

Shape make_shape(const std::string& name) {
  Shape s{name, std::vector<std::vector<std::size_t>>(kJobs), {}};
  std::mt19937 rng(42);
  for (std::size_t i = 1; i < kJobs; ++i) {
    if (name == "chain") {
      s.deps[i] = {i - 1};
    } else if (name == "dag") {  // up to 3 deps among the 64 jobs before
      std::set<std::size_t> chosen;
      std::uniform_int_distribution<std::size_t> pick(i > 64 ? i - 64 : 0, i - 1);
      for (std::size_t k = rng() % 4; k > 0; --k) chosen.insert(pick(rng));
      s.deps[i].assign(chosen.begin(), chosen.end());
    }
  }
  s.dependents.resize(kJobs);
  for (std::size_t i = 0; i < kJobs; ++i) {
    for (std::size_t d : s.deps[i]) s.dependents[d].push_back(i);
  }
  return s;
}

// The tiny job (about 0.1 us): combines its deps' values with a few hash rounds.
void tiny_job(const Shape& shape, std::vector<std::uint64_t>& value, std::size_t i) {
  std::uint64_t v = i;
  for (std::size_t d : shape.deps[i]) v ^= value[d];
  for (int round = 0; round < 24; ++round) v = mix(v);
  value[i] = v;
}

int bench_threads() { return tbb::info::default_concurrency(); }

// Times the loop itself so that jobs/s is per wall-clock second whatever the
// library's rate conventions.
template <class Body>
void timed(benchmark::State& state, Body body) {
  double seconds = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    body();
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const double jobs = static_cast<double>(kJobs) * static_cast<double>(state.iterations());
  state.counters["jobs/s"] = jobs / seconds;
  state.counters["us/job"] = seconds / jobs * 1e6;
}

void bm_serial(benchmark::State& state, const Shape& shape) {
  std::vector<std::uint64_t> value(kJobs);
  timed(state, [&] {
    for (std::size_t i = 0; i < kJobs; ++i) tiny_job(shape, value, i);
    benchmark::DoNotOptimize(value.data());
  });
}

void bm_task_group(benchmark::State& state, const Shape& shape) {
  std::vector<std::uint64_t> value(kJobs);
  std::vector<std::atomic<std::size_t>> waiting(kJobs);
  tbb::task_arena arena(bench_threads());
  timed(state, [&] {
    for (std::size_t i = 0; i < kJobs; ++i) waiting[i].store(shape.deps[i].size());
    arena.execute([&] {
      tbb::task_group group;
      // Each task runs its job and then the dependents it was the last dep of.
      std::function<void(std::size_t)> run = [&](std::size_t i) {
        tiny_job(shape, value, i);
        for (std::size_t d : shape.dependents[i]) {
          if (waiting[d].fetch_sub(1) == 1) group.run([&run, d] { run(d); });
        }
      };
      for (std::size_t i = 0; i < kJobs; ++i) {
        if (shape.deps[i].empty()) group.run([&run, i] { run(i); });
      }
      group.wait();
    });
    benchmark::DoNotOptimize(value.data());
  });
}

void run_engine(benchmark::State& state, const Shape& shape, bool measure_cpu_time) {
  vantage::Engine engine;  // all cores, like the task_group arena
  std::vector<std::uint64_t> value(kJobs);
  vantage::JobGraph graph;  // built once: run() copies it, so it can run again
  for (std::size_t i = 0; i < kJobs; ++i) {
    graph.add("job", vantage::ResourceClass::cpu, shape.deps[i],
              [&shape, &value, i](vantage::JobContext&) { tiny_job(shape, value, i); });
  }
  vantage::RunOptions options;
  options.measure_cpu_time = measure_cpu_time;
  timed(state, [&] {
    const vantage::RunReport report = engine.run(graph, options);
    if (!report.ok()) state.SkipWithError("engine run failed");
    benchmark::DoNotOptimize(value.data());
  });
}

void bm_engine(benchmark::State& state, const Shape& shape) { run_engine(state, shape, true); }
void bm_engine_no_cpu_time(benchmark::State& state, const Shape& shape) {
  run_engine(state, shape, false);
}

void bm_graph_build(benchmark::State& state, const Shape& shape) {
  timed(state, [&] {
    vantage::JobGraph graph;
    for (std::size_t i = 0; i < kJobs; ++i) {
      graph.add("job", vantage::ResourceClass::cpu, shape.deps[i], [i](vantage::JobContext&) {
        benchmark::DoNotOptimize(i);
      });
    }
    benchmark::DoNotOptimize(graph.size());
  });
}

// Console output as usual, plus every run's microseconds per job for the summary.
class SummaryReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      const auto it = run.counters.find("us/job");
      if (run.run_type == Run::RT_Iteration && it != run.counters.end()) {
        us_per_job_[run.run_name.function_name] = it->second.value;
      }
    }
  }

  void print_summary(const std::vector<std::string>& shapes) const {
    std::printf("\nEngine overhead, %d cpu threads, %zu tiny jobs, microseconds per job\n"
                "(engine: with per-job CPU time; no_cpu: RunOptions::measure_cpu_time = false;\n"
                " overhead = engine time per job minus the serial loop's):\n",
                bench_threads(), kJobs);
    std::printf("%-12s %8s %11s %8s %8s %10s %16s %14s\n", "shape", "serial", "task_group",
                "engine", "no_cpu", "overhead", "overhead no_cpu", "no_cpu / tbb");
    for (const std::string& shape : shapes) {
      const double serial = get("serial/" + shape), tbb = get("task_group/" + shape),
                   engine = get("engine/" + shape), no_cpu = get("engine_no_cpu/" + shape);
      if (serial < 0 || tbb < 0 || engine < 0 || no_cpu < 0) continue;  // filtered out
      std::printf("%-12s %8.3f %11.3f %8.3f %8.3f %10.3f %16.3f %13.1fx\n", shape.c_str(),
                  serial, tbb, engine, no_cpu, engine - serial, no_cpu - serial, no_cpu / tbb);
    }
    const double build = get("graph_build/dag");
    if (build >= 0) std::printf("graph build (JobGraph::add): %.3f us per job\n", build);
  }

 private:
  double get(const std::string& name) const {
    const auto it = us_per_job_.find(name);
    return it == us_per_job_.end() ? -1.0 : it->second;
  }
  std::map<std::string, double> us_per_job_;
};

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> names{"independent", "chain", "dag"};
  std::vector<Shape> shapes;
  shapes.reserve(names.size());
  for (const std::string& name : names) shapes.push_back(make_shape(name));
  for (const Shape& shape : shapes) {
    for (const auto& [label, fn] :
         {std::pair{"serial/", &bm_serial}, std::pair{"task_group/", &bm_task_group},
          std::pair{"engine/", &bm_engine},
          std::pair{"engine_no_cpu/", &bm_engine_no_cpu_time}}) {
      benchmark::RegisterBenchmark((label + shape.name).c_str(), fn, std::cref(shape))
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
  }
  benchmark::RegisterBenchmark("graph_build/dag", &bm_graph_build, std::cref(shapes[2]))
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();

  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.print_summary(names);
  benchmark::Shutdown();
  return 0;
}
