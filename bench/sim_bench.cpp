// Simulated scans on the bundled campus (examples/campus): rays per second of the
// seed's scanner grid (360 x 105 deg at 0.2 deg, 946,800 rays) through
//   single_serial: one rtcIntersect1 per ray on one thread (the baseline),
//   packets_serial: simulate_scan (rtcIntersect16 packets) in a 1-thread arena,
//   packets_parallel: simulate_scan in a 2-thread arena (the 2-core goal: 5 M rays/s).
// The scene's triangle count is reported as a counter. rays_per_cpu_s divides by the
// process CPU time (all threads, std::clock), which stays meaningful on a loaded VM
// where the wall-clock rate depends on what else runs.
#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <ctime>
#include <memory>

#include "vantage/hw/sim_models.hpp"
#include "vantage/hw/site_scene.hpp"

namespace {

using namespace vantage;

const hw::Scene& campus() {
  static const std::unique_ptr<hw::Scene> scene = [] {
    const hw::SiteInput site = hw::load_site(std::string(VANTAGE_SOURCE_DIR) + "/examples/campus");
    return std::make_unique<hw::Scene>(hw::build_scene_mesh(site.map, site.scene));
  }();
  return *scene;
}

Pose scan_pose(int k) {
  // Street positions between the campus blocks, 1 m above the ground.
  const double xs[] = {42, 122, 202, 282};
  Pose p = Pose::Identity();
  p.translation() = Eigen::Vector3d(xs[k % 4], 40.0 + 80 * (k % 3), 1.0);
  return p;
}

void report(benchmark::State& state, std::uint64_t rays, std::clock_t cpu) {
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
  state.counters["rays_per_cpu_s"] = static_cast<double>(rays) * CLOCKS_PER_SEC / static_cast<double>(cpu);
  state.counters["triangles"] = static_cast<double>(campus().mesh().triangle_count());
}

void single_serial(benchmark::State& state) {
  const hw::Scene& scene = campus();
  const hw::ScanSettings s;
  const std::size_t cols = s.columns(), rows = s.rows();
  std::uint64_t rays = 0, hits = 0;
  int k = 0;
  const std::clock_t c0 = std::clock();
  for (auto _ : state) {
    const Pose T = scan_pose(k++);
    for (std::size_t c = 0; c < cols; ++c) {
      const double az = -s.h_fov / 2 + c * s.h_resolution;
      for (std::size_t r = 0; r < rows; ++r) {
        const double el = s.v_min + r * s.v_resolution;
        hw::Ray ray;
        ray.origin = T.translation().cast<float>();
        ray.direction = Eigen::Vector3f(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        ray.tnear = static_cast<float>(s.min_range);
        ray.tfar = static_cast<float>(s.max_range);
        hits += scene.intersect(ray).hit();
      }
    }
    rays += cols * rows;
  }
  const std::clock_t cpu = std::clock() - c0;
  benchmark::DoNotOptimize(hits);
  report(state, rays, cpu);
}

void packets(benchmark::State& state) {
  const hw::Scene& scene = campus();
  tbb::task_arena arena(static_cast<int>(state.range(0)));
  const hw::ScanSettings s;
  std::uint64_t rays = 0, points = 0;
  int k = 0;
  const std::clock_t c0 = std::clock();
  for (auto _ : state) {
    arena.execute([&] {
      const hw::ScanResult r = hw::simulate_scan(scene, scan_pose(k++), s, 1);
      rays += r.rays;
      points += r.cloud.size();
    });
  }
  const std::clock_t cpu = std::clock() - c0;
  state.counters["points_per_scan"] = static_cast<double>(points) / static_cast<double>(state.iterations());
  report(state, rays, cpu);
}

BENCHMARK(single_serial)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(packets)->Name("packets_serial")->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(packets)->Name("packets_parallel")->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
