// Surface coverage (hw/facade_coverage.hpp) on the bundled quad: the stage-1 views of
// `vantage plan-views examples/quad/site.geojson --samples 1000 --seed 1`, each scanned
// at its true pose (heading 0, 1 m above the ground) with the default ScanSettings.
//
// First a report on stdout: coverage after each view, per building, and why the
// uncovered facade is missed (no view within range/grazing/facing, above every facing
// view's v_max, or occluded). Then the timings:
//   build: cutting the facades into patches and hashing them (2 threads),
// cpu_s counters are process CPU seconds (all threads) per build or per scan.
//   add_serial: one scan's points through FacadeCoverage::add in a 1-thread arena (the
//     baseline), add_parallel: the same in a 2-thread arena (goal: < 0.3 s per scan).
// VANTAGE_UNCOVERED_PLY=path also writes the uncovered patch centres as a PLY.
#include <benchmark/benchmark.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <memory>
#include <string>

#include "vantage/hw/facade_coverage.hpp"
#include "vantage/hw/sim_models.hpp"
#include "vantage/hw/site_scene.hpp"
#include "vantage/planning/view_planner.hpp"
#include "vantage/storage/point_io.hpp"
#include "vantage/storage/polygon2.hpp"

namespace {

using namespace vantage;
using Clock = std::chrono::steady_clock;

struct Quad {
  hw::SiteInput site;
  std::unique_ptr<hw::Scene> scene;
  std::vector<Point2> views;
  std::vector<Pose> poses;
  std::vector<PointCloud> scans;  // scanner frame
  hw::ScanSettings settings;
};

// Process CPU time (all threads): meaningful on a loaded VM where wall time is not.
double cpu_seconds(std::clock_t c0) { return static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC; }

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

Quad& quad() {
  static Quad q = [] {
    Quad d;
    d.site = hw::load_site(std::string(VANTAGE_SOURCE_DIR) + "/examples/quad");
    d.scene = std::make_unique<hw::Scene>(hw::build_scene_mesh(d.site.map, d.site.scene));
    planning::InitialViewConfig cfg;  // plan-views defaults: 1000 samples, seed 1
    const auto plan = planning::plan_initial_views(d.site.map, cfg);
    for (const auto& v : plan.views) d.views.push_back(v.position);
    d.settings.intensity = false;
    const auto t0 = Clock::now();
    for (std::size_t i = 0; i < d.views.size(); ++i) {
      Pose T = Pose::Identity();
      const Point2& p = d.views[i];
      T.translation() = Eigen::Vector3d(p.x(), p.y(), d.scene->ground_height(p.x(), p.y()) + 1.0);
      d.poses.push_back(T);
      d.scans.push_back(hw::simulate_scan(*d.scene, T, d.settings, i + 1).cloud);
    }
    std::printf("quad: %zu stage-1 views (%s), %zu scans simulated in %.1f s\n", d.views.size(),
                plan.brief_report().c_str(), d.scans.size(), seconds_since(t0));
    return d;
  }();
  return q;
}

// Why a patch is missed: no view faces it within range and grazing angle; every such
// view sees it outside the scanner's elevation band; or, for the nearest view that could
// have seen it, what the line of sight hits first (a "grid gap" when nothing does).
std::string reason(const Quad& q, const hw::FacadePatch& p) {
  bool facing = false;
  double best = 1e300;
  std::string why = "outside v_min..v_max";
  const Eigen::Vector3d c = p.centre.cast<double>() + 0.05 * p.normal.cast<double>();
  const Eigen::Vector3d n = p.normal.cast<double>();
  for (const Pose& T : q.poses) {
    const Eigen::Vector3d r = T.translation() - c;
    const double dist = r.norm();
    if (dist < q.settings.min_range || dist > q.settings.max_range) continue;
    if (n.dot(r) / dist < std::cos(q.settings.max_grazing)) continue;
    facing = true;
    const double el = std::asin(-r.z() / dist);
    if (el < q.settings.v_min || el > q.settings.v_max || dist >= best) continue;
    best = dist;
    hw::Ray ray;
    ray.origin = T.translation().cast<float>();
    ray.direction = (-r / dist).cast<float>();
    ray.tfar = static_cast<float>(dist - 0.02);
    const hw::Hit h = q.scene->intersect(ray);
    why = h.hit() ? "blocked by " + q.scene->mesh().objects[h.object].kind : "grid gap";
  }
  return facing ? why : "no view in range and grazing";
}

bool in_courtyard(const SiteMap& map, const Point2& p) {
  for (const MapFeature* f : map.obstacles()) {
    for (const Ring2& hole : f->polygon.holes) {
      if (in_ring(hole, p)) return true;
    }
  }
  return false;
}

// A ceiling for any ground-based plan: the share of facade (every 16th patch, by area)
// that some position of a `step` grid in the site, outside obstacles, keep-outs and
// closed courtyards, sees with a free line of sight within range, grazing angle and the
// elevation band.
double ceiling(const Quad& q, const hw::FacadeCoverage& cov, double step) {
  const SiteMap& map = q.site.map;
  std::vector<Eigen::Vector3d> pos;
  for (const MapFeature* site : map.of_kind(FeatureKind::site)) {
    Point2 lo = site->polygon.outer[0], hi = lo;
    for (const Point2& p : site->polygon.outer) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    for (double x = lo.x() + step / 2; x < hi.x(); x += step) {
      for (double y = lo.y() + step / 2; y < hi.y(); y += step) {
        const Point2 p(x, y);
        bool ok = in_ring(site->polygon.outer, p) && !hw::obstacle_at(map, p) && !in_courtyard(map, p);
        for (const MapFeature* k : map.of_kind(FeatureKind::keepout)) ok = ok && !in_ring(k->polygon.outer, p);
        if (ok) pos.emplace_back(x, y, q.scene->ground_height(x, y) + 1.0);
      }
    }
  }
  const auto& patches = cov.patches();
  std::vector<std::size_t> sample;
  for (std::size_t i = 0; i < patches.size(); i += 16) sample.push_back(i);
  std::vector<char> seen(sample.size(), 0);
  tbb::parallel_for(std::size_t{0}, sample.size(), [&](std::size_t k) {
    const hw::FacadePatch& p = patches[sample[k]];
    const Eigen::Vector3d c = p.centre.cast<double>() + 0.05 * p.normal.cast<double>();
    for (const Eigen::Vector3d& o : pos) {
      const Eigen::Vector3d r = c - o;
      const double dist = r.norm();
      if (dist < q.settings.min_range || dist > q.settings.max_range) continue;
      if (-p.normal.cast<double>().dot(r) / dist < std::cos(q.settings.max_grazing)) continue;
      const double el = std::asin(r.z() / dist);
      if (el < q.settings.v_min || el > q.settings.v_max) continue;
      hw::Ray ray;
      ray.origin = o.cast<float>();
      ray.direction = (r / dist).cast<float>();
      ray.tfar = static_cast<float>(dist - 0.02);
      if (!q.scene->occluded(ray)) {
        seen[k] = 1;
        break;
      }
    }
  });
  double all = 0, vis = 0;
  for (std::size_t k = 0; k < sample.size(); ++k) {
    all += patches[sample[k]].area;
    if (seen[k]) vis += patches[sample[k]].area;
  }
  std::printf("ceiling: %zu ground positions on a %.0f m grid see %.4f of the facade (sampled)\n",
              pos.size(), step, all > 0 ? vis / all : 0);
  return all > 0 ? vis / all : 0;
}

void report(const Quad& q) {
  hw::FacadeCoverage cov(*q.scene);
  std::printf("facade: %.0f m^2 in %zu patches of %.2f m, tolerance %.2f m\n", cov.facade_area(),
              cov.patch_count(), cov.config().patch_size, cov.config().tolerance);
  std::printf("coverage after each view:");
  for (std::size_t i = 0; i < q.scans.size(); ++i) {
    cov.add(q.scans[i], q.poses[i]);
    std::printf(" %.3f", cov.covered_fraction());
  }
  std::printf("\nstage-1 surface coverage: %.4f (%.0f of %.0f m^2)\n", cov.covered_fraction(),
              cov.covered_area(), cov.facade_area());
  for (const auto& b : cov.by_building()) {
    std::printf("  %-6s %7.0f m^2  %.3f\n", b.id.c_str(), b.facade_area, b.covered_fraction());
  }
  // The uncovered area by reason (overall and per building under 95 %) and by height.
  std::map<std::string, double> by_reason;
  std::map<std::pair<std::uint32_t, std::string>, double> building_reason;
  double by_height[6] = {0, 0, 0, 0, 0, 0}, height_total[6] = {0, 0, 0, 0, 0, 0};
  const double bands[] = {2, 5, 10, 15, 20, 1e9};
  for (std::size_t i = 0; i < cov.patch_count(); ++i) {
    const hw::FacadePatch& p = cov.patches()[i];
    const double h = p.centre.z() - q.scene->ground_height(p.centre.x(), p.centre.y());
    const int band = static_cast<int>(std::find_if(bands, bands + 6, [&](double b) { return h < b; }) - bands);
    height_total[band] += p.area;
    if (cov.covered(i)) continue;
    by_height[band] += p.area;
    const std::string why = reason(q, p);
    by_reason[why] += p.area;
    building_reason[{p.object, why}] += p.area;
  }
  std::printf("uncovered by reason:");
  for (const auto& [why, area] : by_reason) std::printf(" %s %.0f m^2;", why.c_str(), area);
  for (const auto& b : cov.by_building()) {
    if (b.covered_fraction() >= 0.95) continue;
    std::printf("\n  %s:", b.id.c_str());
    for (const auto& [key, area] : building_reason) {
      if (key.first == b.object && area >= 5) std::printf(" %s %.0f m^2;", key.second.c_str(), area);
    }
  }
  std::printf("\nuncovered share by height above ground (0-2, 2-5, 5-10, 10-15, 15-20, 20+ m):");
  for (int k = 0; k < 6; ++k) std::printf(" %.3f", height_total[k] > 0 ? by_height[k] / height_total[k] : 0);
  std::printf("\n");
  // A robot on the ground cannot reach a view inside a closed courtyard.
  hw::FacadeCoverage outside(*q.scene);
  std::size_t skipped = 0;
  for (std::size_t i = 0; i < q.scans.size(); ++i) {
    if (in_courtyard(q.site.map, q.views[i])) {
      ++skipped;
      std::printf("view %zu (%.1f, %.1f) lies in a closed courtyard\n", i, q.views[i].x(), q.views[i].y());
      continue;
    }
    outside.add(q.scans[i], q.poses[i]);
  }
  std::printf("coverage without the %zu courtyard view(s): %.4f\n", skipped, outside.covered_fraction());
  ceiling(q, cov, 8.0);
  if (const char* path = std::getenv("VANTAGE_UNCOVERED_PLY")) {
    const PointCloud missing = cov.uncovered_centres();
    if (!missing.empty()) write_points(path, missing);
    std::printf("wrote %zu uncovered patch centres to %s\n", missing.size(), path);
  }
}

void build(benchmark::State& state) {
  const Quad& q = quad();
  tbb::task_arena arena(2);
  std::size_t patches = 0;
  const std::clock_t c0 = std::clock();
  for (auto _ : state) {
    arena.execute([&] { patches = hw::FacadeCoverage(*q.scene).patch_count(); });
  }
  state.counters["patches"] = static_cast<double>(patches);
  state.counters["cpu_s"] = cpu_seconds(c0) / static_cast<double>(state.iterations());
}

void add(benchmark::State& state) {
  const Quad& q = quad();
  tbb::task_arena arena(static_cast<int>(state.range(0)));
  static const std::unique_ptr<hw::FacadeCoverage> cov =
      std::make_unique<hw::FacadeCoverage>(*quad().scene);
  std::size_t k = 0, points = 0;
  const std::clock_t c0 = std::clock();
  for (auto _ : state) {
    const std::size_t i = k++ % q.scans.size();
    arena.execute([&] { points += cov->add(q.scans[i], q.poses[i]).points; });
  }
  state.counters["points_per_s"] = benchmark::Counter(static_cast<double>(points), benchmark::Counter::kIsRate);
  state.counters["points_per_scan"] = static_cast<double>(points) / static_cast<double>(state.iterations());
  state.counters["cpu_s_per_scan"] = cpu_seconds(c0) / static_cast<double>(state.iterations());
}

BENCHMARK(build)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(add)->Name("add_serial")->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);
BENCHMARK(add)->Name("add_parallel")->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  {
    tbb::task_arena arena(2);
    arena.execute([] { report(quad()); });
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
