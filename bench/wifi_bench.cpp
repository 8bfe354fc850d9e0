// WiFi fingerprint search on the real UJIIndoorLoc training file (issue 6): the
// inverted-index search of WifiMatcher against (a) its brute-force reference mode
// (every row, every one of the 520 APs, double sums, identical results) and (b) a
// vectorised dense scan written here (float, 8 lanes, same powed/Sorensen distance, the
// k = 11 nearest), serial and parallel, in the same run. Phone 13 (4,516 rows) is held
// out and matched against the other 15,421 rows.
//
//   build/bench/wifi_bench [--benchmark_filter=index]
// Accuracy figures come from `vantage localize wifi-eval` (bench/README.md).
#include <benchmark/benchmark.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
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
/// The peer: a dense scan of a transformed float matrix (not heard = 0), 8 partial sums
/// per row so that the compiler vectorises the loop, the 11 nearest by insertion.
void BM_WifiDenseScan(benchmark::State& state) {
  const Data* d = data();
  if (!d) {
    state.SkipWithError("shared data missing");
    return;
  }
  const WifiMatcherConfig c;
  const std::size_t aps = d->train.access_points, lanes = 8, width = (aps + lanes - 1) / lanes * lanes;
  auto transform = [&](std::span<const float> in, float* out) {
    for (std::size_t a = 0; a < width; ++a) out[a] = 0;
    for (std::size_t a = 0; a < aps; ++a)
      if (in[a] <= 0 && in[a] > c.missing_dbm)
        out[a] = static_cast<float>(std::pow((in[a] - c.missing_dbm) / -c.missing_dbm, c.powed_beta));
  };
  std::vector<float> train(d->train.size() * width), queries(d->queries.size() * width);
  for (std::size_t r = 0; r < d->train.size(); ++r) transform(d->train.row(r), &train[r * width]);
  for (std::size_t q = 0; q < d->queries.size(); ++q) transform(d->queries.row(q), &queries[q * width]);
  const std::size_t n = 1000;
  const int threads = state.range(0) ? static_cast<int>(state.range(0)) : tbb::info::default_concurrency();
  tbb::task_arena arena(threads);
  std::vector<int> best_region(n);
  for (auto _ : state) {
    arena.execute([&] {
      tbb::parallel_for(std::size_t(0), n, [&](std::size_t q) {
        const float* x = &queries[q * width];
        std::array<std::pair<float, std::uint32_t>, 11> top;
        top.fill({2.0f, 0});
        for (std::uint32_t r = 0; r < d->train.size(); ++r) {
          const float* t = &train[r * width];
          float num[lanes] = {}, den[lanes] = {};
          for (std::size_t a = 0; a < width; a += lanes)
            for (std::size_t j = 0; j < lanes; ++j) {
              num[j] += std::abs(x[a + j] - t[a + j]);
              den[j] += x[a + j] + t[a + j];
            }
          float nn = 0, dd = 0;
          for (std::size_t j = 0; j < lanes; ++j) {
            nn += num[j];
            dd += den[j];
          }
          const float dist = dd > 0 ? nn / dd : 0;
          if (dist < top.back().first) {
            top.back() = {dist, r};
            std::sort(top.begin(), top.end());
          }
        }
        best_region[q] = d->train.region[top.front().second];
      });
    });
    benchmark::DoNotOptimize(best_region.data());
  }
  std::size_t hits = 0;
  for (std::size_t q = 0; q < n; ++q) hits += best_region[q] == d->queries.region[q];
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
  state.counters["queries"] = static_cast<double>(n);
  state.counters["threads"] = threads;
  state.counters["top1_region_hit"] = static_cast<double>(hits) / static_cast<double>(n);
  state.SetLabel("dense float scan (peer)");
}
BENCHMARK(BM_WifiDenseScan)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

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
