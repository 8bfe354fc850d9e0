// Next-best-view benchmarks (seed section 5), in one run:
//  1. the fast tally against the brute-force reference on a 200 x 200 x 30 grid (box
//     buildings, three simulated scans); both on the same evenly spread subset of the
//     frontier (the brute force over all of it would take hours), tallies compared;
//  2. one full decision (frontier, tally, score) on a procedural 1 km x 1 km campus
//     (bench/campus_generator.hpp) at 1 m, 60 m high, after 64 simulated street scans.
//  3. the same decision with the mission's scanner limits (grazing angle, vertical field
//     of view) and its candidate step and range (2 m, 80 m).
// Usage: nbv_bench [threads=2] [campus_candidate_step_m=4] [campus_max_range_m=60]
//                  [mission_step_m=2] [mission_range_m=80]
#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "../test/mapping/box_world.hpp"
#include "campus_generator.hpp"
#include "vantage/mapping/integrate.hpp"
#include "vantage/planning/nbv.hpp"
#include "vantage/planning/planning_scene.hpp"

namespace {

using namespace vantage;
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

void tally_vs_brute(int threads) {
  test::BoxWorld world;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 40; ++i) {
    const double x = 10 + 170 * u(rng), y = 10 + 170 * u(rng), w = 6 + 14 * u(rng), h = 6 + 14 * u(rng);
    world.boxes.push_back({{x, y, 0}, {x + w, y + h, 5 + 20 * u(rng)}});
  }
  mapping::VoxelGrid grid(1.0);
  for (Eigen::Vector3d o : {Eigen::Vector3d(5.5, 5.5, 1.5), Eigen::Vector3d(100.2, 3.3, 1.5), Eigen::Vector3d(4.1, 120.7, 1.5)})
    if (!world.inside(o)) tbb::task_arena(threads).execute([&] { mapping::integrate_scan(grid, world.scan(o, 0.5, -45, 45), o, {.max_range = 100}); });
  const planning::DenseVolume vol = grid.to_dense({0, 0, 0}, {199, 199, 29});
  std::vector<planning::Index3> cands;
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 200; ++x)
      if (!world.inside({x + 0.5, y + 0.5, 1.5})) cands.push_back({x, y, 1});
  const auto frontier = mapping::frontier(vol);
  std::vector<planning::Index3> subset;
  const std::size_t stride = std::max<std::size_t>(1, frontier.size() / 120);
  for (std::size_t i = 0; i < frontier.size(); i += stride) subset.push_back(frontier[i]);
  planning::NbvConfig cfg;  // 1-100 m, no grazing limit
  auto t0 = Clock::now();
  const planning::Tally brute = planning::tally_brute_force(vol, subset, cands, cfg);
  const double t_brute = since(t0);
  planning::Tally fast;
  double t_fast1 = 0, t_fast = 0;
  t0 = Clock::now();
  tbb::task_arena(1).execute([&] { fast = planning::tally_fast(vol, subset, cands, cfg); });
  t_fast1 = since(t0);
  t0 = Clock::now();
  tbb::task_arena(threads).execute([&] { fast = planning::tally_fast(vol, subset, cands, cfg); });
  t_fast = since(t0);
  const bool same = fast.count == brute.count && fast.weighted == brute.weighted;
  t0 = Clock::now();
  tbb::task_arena(threads).execute([&] { fast = planning::tally_fast(vol, frontier, cands, cfg); });
  const double t_all = since(t0);
  std::printf("tally 200x200x30: %zu frontier voxels, %zu candidates; on %zu targets: brute force %.3f s, fast %.4f s "
              "(1 thread) / %.4f s (%d threads): %.0fx / %.0fx, tallies %s; fast on all %zu targets: %.3f s\n",
              frontier.size(), cands.size(), subset.size(), t_brute, t_fast1, t_fast, threads, t_brute / t_fast1,
              t_brute / t_fast, same ? "identical" : "DIFFERENT", frontier.size(), t_all);
}

// A 2.5-D caster for the campus: buildings rasterized to a 1 m height map; rays march in
// 0.2 m steps (the benchmark needs plausible scans, not exact ones).
struct HeightField {
  int n = 0;
  double x0 = 0, y0 = 0;
  std::vector<float> h;
  float at(double x, double y) const {
    const int i = static_cast<int>(std::floor(x - x0)), j = static_cast<int>(std::floor(y - y0));
    return (i < 0 || j < 0 || i >= n || j >= n) ? 0.f : h[static_cast<std::size_t>(j) * n + i];
  }
};

PointCloud campus_scan(const HeightField& f, const Eigen::Vector3d& o, double max_range) {
  PointCloud pc;
  const double deg = 3.14159265358979 / 180;
  for (double el = -30; el <= 30; el += 1)
    for (double az = 0; az < 360; az += 0.5) {
      const Eigen::Vector3d d(std::cos(el * deg) * std::cos(az * deg), std::cos(el * deg) * std::sin(az * deg), std::sin(el * deg));
      for (double t = 0.2; t <= max_range; t += 0.2) {
        const Eigen::Vector3d p = o + t * d;
        if (p.z() <= 0.2 || p.z() < f.at(p.x(), p.y())) {
          pc.x.push_back(static_cast<float>(p.x()));
          pc.y.push_back(static_cast<float>(p.y()));
          pc.z.push_back(static_cast<float>(std::max(p.z(), 0.2)));
          break;
        }
      }
    }
  return pc;
}

void campus_decision(int threads, double step, double range, bool mission) {
  const SiteMap map = fixtures::make_campus({.cols = 25, .rows = 25, .cell = 40.0});
  HeightField f;
  f.n = 1030;
  f.x0 = f.y0 = -15;
  f.h.assign(static_cast<std::size_t>(f.n) * f.n, 0.f);
  const planning::PlanningScene scene(map, 0.3, 0.0);
  for (const MapFeature* b : map.obstacles()) {
    Point2 lo = b->polygon.outer.front(), hi = lo;
    for (const Point2& p : b->polygon.outer) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    for (int j = static_cast<int>(lo.y() - f.y0); j <= static_cast<int>(hi.y() - f.y0); ++j)
      for (int i = static_cast<int>(lo.x() - f.x0); i <= static_cast<int>(hi.x() - f.x0); ++i)
        if (!scene.is_free({i + f.x0 + 0.5, j + f.y0 + 0.5}) && i >= 0 && j >= 0 && i < f.n && j < f.n)
          f.h[static_cast<std::size_t>(j) * f.n + i] = static_cast<float>(b->height.value_or(10.0));
  }
  auto t0 = Clock::now();
  mapping::VoxelGrid grid(1.0);
  std::size_t points = 0;
  for (int r = 1; r <= 24; r += 3)
    for (int c = 1; c <= 24; c += 3) {
      const Eigen::Vector3d o(c * 40.0, r * 40.0, 1.5);
      const PointCloud pc = campus_scan(f, o, 100.0);
      points += pc.size();
      tbb::task_arena(threads).execute([&] { mapping::integrate_scan(grid, pc, o, {.max_range = 100}); });
    }
  const double t_scan = since(t0);
  t0 = Clock::now();
  const planning::DenseVolume vol = grid.to_dense({-15, -15, 0}, {1014, 1014, 59});
  planning::NbvConfig cfg;
  cfg.max_range = range;
  cfg.candidate_step = step;
  if (mission) {  // the mission's scanner limits (hw::ScannerModel, MissionConfig::Stage2)
    cfg.max_grazing = 70 * M_PI / 180;
    cfg.min_elevation = -M_PI / 4;
    cfg.max_elevation = M_PI / 3;
  }
  std::vector<planning::Index3> cands;
  tbb::task_arena(threads).execute([&] { cands = planning::nbv_candidates(scene, vol, 1, cfg.candidate_cells(vol.voxel_size)); });
  const double t_prep = since(t0);
  t0 = Clock::now();
  // Process CPU time too: on the shared VM other jobs take cores, and wall time alone
  // then says more about them than about the decision (CPU time / threads is the wall
  // time with the cores to itself, when both are kept busy).
  const std::clock_t c0 = std::clock();
  planning::NbvResult r;
  tbb::task_arena(threads).execute([&] { r = planning::next_best_view(vol, cands, cfg); });
  const double t_nbv = since(t0);
  const double cpu_nbv = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  std::printf("%s 1 km x 1 km x 60 m at 1 m: 64 scans (%zu points, simulated + integrated in %.1f s), %llu seen voxels; "
              "dense volume + %zu candidates (every %.2g m) in %.2f s; decision (frontier %zu, tally to %.0f m, score) "
              "%.2f s on %d threads (%.2f s of CPU) -> best (%.1f, %.1f) gain %lld\n",
              mission ? "campus with the mission's limits (grazing 70 deg, elevation -45 to +60 deg)," : "campus", points, t_scan, static_cast<unsigned long long>(grid.seen_count()), cands.size(), step, t_prep, r.frontier,
              range, t_nbv, threads, cpu_nbv, r.best_position.x(), r.best_position.y(), static_cast<long long>(r.gain));
}

}  // namespace

int main(int argc, char** argv) {
  const int threads = argc > 1 ? std::atoi(argv[1]) : 2;
  const double step = argc > 2 ? std::atof(argv[2]) : 4.0;
  const double range = argc > 3 ? std::atof(argv[3]) : 60.0;
  tally_vs_brute(threads);
  campus_decision(threads, step, range, false);
  campus_decision(threads, argc > 4 ? std::atof(argv[4]) : 2.0, argc > 5 ? std::atof(argv[5]) : 80.0, true);
  return 0;
}
