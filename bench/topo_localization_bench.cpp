// Topological localization by image histograms on the bundled site (examples/quad, 13
// regions, the default 4 m reference grid of `vantage localize build-db`, built once
// into a temporary file): the k = 5 nearest references of a query panorama
//   nearest_brute_force: every reference at every one of the 32 shifts (the baseline),
//   nearest_pruned: the classifier's search (level-0 lower bound order + early
//                   abandoning of shifts), the same neighbours (tested),
// and describe: one 128 x 32 panorama to its descriptor. Queries are references left
// out of the search (leave-one-out), 1 thread. evaluations_per_query counts the
// references compared at all shifts. cpu_ms_per_query divides the process CPU time,
// which stays meaningful on a loaded VM.
#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <ctime>
#include <filesystem>
#include <memory>

#include "vantage/jobs/localize_job.hpp"
#include "vantage/localization/localization_db.hpp"

namespace {

using namespace vantage;
namespace loc = vantage::localization;

struct Setup {
  loc::LocalizationDb db;
  std::vector<loc::ImageDescriptor> descriptors;
  std::unique_ptr<loc::ImageRegionClassifier> pruned, brute;
};

const Setup& setup() {
  static const std::unique_ptr<Setup> s = [] {
    auto out = std::make_unique<Setup>();
    const std::string path = (std::filesystem::temp_directory_path() / "vantage-topo-bench.db").string();
    Engine engine;
    jobs::LocalizeDbRequest req;
    req.site_path = std::string(VANTAGE_SOURCE_DIR) + "/examples/quad";
    req.out_path = path;
    jobs::build_localization_db(engine, req);
    out->db = loc::read_localization_db(path);
    std::filesystem::remove(path);
    loc::ImageClassifierConfig c;
    std::vector<int> labels;
    for (std::size_t i = 0; i < out->db.samples.size(); ++i) {
      out->descriptors.push_back(loc::describe_image(out->db.image(i), c.histogram));
      labels.push_back(out->db.samples[i].region);
    }
    const int regions = static_cast<int>(out->db.regions.size());
    out->pruned = std::make_unique<loc::ImageRegionClassifier>(c, out->descriptors, labels, regions);
    c.brute_force = true;
    out->brute = std::make_unique<loc::ImageRegionClassifier>(c, out->descriptors, labels, regions);
    return out;
  }();
  return *s;
}

void nearest(benchmark::State& state, bool brute) {
  const Setup& s = setup();
  const auto& cl = brute ? *s.brute : *s.pruned;
  tbb::task_arena arena(1);
  std::size_t q = 0, queries = 0;
  const std::size_t before = loc::ImageRegionClassifier::evaluations();
  const std::clock_t cpu0 = std::clock();
  for (auto _ : state) {
    arena.execute([&] {
      const std::size_t i = (q * 97) % s.descriptors.size();  // spread over the site
      benchmark::DoNotOptimize(cl.nearest(s.descriptors[i], 5, static_cast<long>(i)));
    });
    ++q;
    ++queries;
  }
  const double cpu_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  state.counters["references"] = static_cast<double>(s.descriptors.size());
  state.counters["evaluations_per_query"] =
      static_cast<double>(loc::ImageRegionClassifier::evaluations() - before) / std::max<std::size_t>(queries, 1);
  state.counters["cpu_ms_per_query"] = 1e3 * cpu_s / std::max<std::size_t>(queries, 1);
}

void BM_nearest_brute_force(benchmark::State& state) { nearest(state, true); }
void BM_nearest_pruned(benchmark::State& state) { nearest(state, false); }

void BM_describe(benchmark::State& state) {
  const Setup& s = setup();
  const loc::HistogramConfig c;
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(loc::describe_image(s.db.image(i++ % s.db.samples.size()), c));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

BENCHMARK(BM_nearest_brute_force)->Unit(benchmark::kMillisecond)->Iterations(40);
BENCHMARK(BM_nearest_pruned)->Unit(benchmark::kMillisecond)->Iterations(200);
BENCHMARK(BM_describe)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
