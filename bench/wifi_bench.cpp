// WiFi fingerprint search on the real UJIIndoorLoc training file (issue 6): the
// inverted-index search of WifiMatcher against the brute-force reference (every row,
// every one of the 520 APs, same results), serial and parallel, in the same run.
// Phone 13 (4,516 rows) is held out and matched against the other 15,421 rows.
//
//   build/bench/wifi_bench [--benchmark_filter=index]
// Accuracy figures come from `vantage localize wifi-eval` (bench/README.md).
#include <benchmark/benchmark.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "vantage/localization/wifi_ujiindoorloc.hpp"

namespace {

using namespace vantage::localization;

struct Data {
  FingerprintSet train, queries;
  int regions = 0;
};

const Data* data() {
  static std::unique_ptr<Data> d = [] {
    const std::string path = std::string(VANTAGE_SHARED_DATA) + "/wifi/ujiindoorloc-training.csv.gz";
    if (!std::filesystem::exists(path)) return std::unique_ptr<Data>();
    const UjiDataset uji = read_ujiindoorloc(path);
    UjiSplitSpec s;
    s.holdout = {13};
    const UjiFold fold = uji_split(uji, s).front();
    const UjiRegionMap regions = uji_regions(uji, &fold.train);
    auto out = std::make_unique<Data>();
    out->train = uji_fingerprints(uji, regions, &fold.train);
    out->queries = uji_fingerprints(uji, regions, &fold.test);
    out->regions = regions.size();
    return out;
  }();
  return d.get();
}

/// Arg 0: search (0 index, 1 brute force); arg 1: threads (0 = all cores).
void BM_WifiMatch(benchmark::State& state) {
  const Data* d = data();
  if (!d) {
    state.SkipWithError("shared data missing: wifi/ujiindoorloc-training.csv.gz");
    return;
  }
  WifiMatcherConfig c;
  c.search = state.range(0) ? WifiSearch::brute_force : WifiSearch::index;
  WifiMatcher m(c);
  m.train(d->train, d->regions);
  // Brute force is slow: a prefix of the queries keeps one iteration near a second.
  std::vector<std::size_t> rows;
  const std::size_t n = state.range(0) ? 400 : d->queries.size();
  for (std::size_t i = 0; i < n; ++i) rows.push_back(i);
  const int threads = state.range(1) ? static_cast<int>(state.range(1)) : tbb::info::default_concurrency();
  tbb::task_arena arena(threads);
  std::size_t hits = 0;
  for (auto _ : state) {
    std::vector<WifiEstimate> est;
    arena.execute([&] { est = m.match_all(d->queries, {}, &rows); });
    hits = 0;
    for (std::size_t q = 0; q < est.size(); ++q) hits += est[q].region == d->queries.region[rows[q]];
    benchmark::DoNotOptimize(est.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
  state.counters["queries"] = static_cast<double>(n);
  state.counters["threads"] = threads;
  state.counters["region_hit"] = static_cast<double>(hits) / static_cast<double>(n);
  state.SetLabel(state.range(0) ? "brute force" : "inverted index");
}
BENCHMARK(BM_WifiMatch)->Args({0, 1})->Args({0, 0})->Args({1, 1})->Args({1, 0})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_WifiTrain(benchmark::State& state) {
  const Data* d = data();
  if (!d) {
    state.SkipWithError("shared data missing");
    return;
  }
  for (auto _ : state) {
    WifiMatcher m;
    m.train(d->train, d->regions);
    benchmark::DoNotOptimize(m.rows());
  }
  state.counters["rows"] = static_cast<double>(d->train.size());
}
BENCHMARK(BM_WifiTrain)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
