// TSDF integration (Curless & Levoy 1996; mapping/tsdf.hpp) against its own serial
// reference (TsdfVolume::integrate_serial, the same arithmetic on one thread) in one
// run, on simulated scans of examples/campus (hw simulator, 1 cm range noise): points
// per second at 1 and 2 threads and the ratio to serial, a check that every variant
// gives the bit-identical volume, the time of normal estimation and meshing, and the
// mesh's error against the scene's true surfaces (hw/surface_distance.hpp).
// Usage: tsdf_bench [voxel_m=0.05] [scans=2] [resolution_deg=0.2] [max_range_m=30] [reps=2]
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "vantage/hw/sim_models.hpp"
#include "vantage/hw/site_scene.hpp"
#include "vantage/hw/surface_distance.hpp"
#include "vantage/mapping/tsdf.hpp"

namespace {

using namespace vantage;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct Scan {
  PointCloud points;  // world frame
  Eigen::Vector3d origin;
};

}  // namespace

int main(int argc, char** argv) {
  const double voxel = argc > 1 ? std::atof(argv[1]) : 0.05;
  const int n_scans = argc > 2 ? std::atoi(argv[2]) : 2;
  const double res_deg = argc > 3 ? std::atof(argv[3]) : 0.2;
  const double max_range = argc > 4 ? std::atof(argv[4]) : 30;
  const int reps = argc > 5 ? std::atoi(argv[5]) : 2;

  const hw::SiteInput site = hw::load_site(std::string(VANTAGE_SOURCE_DIR) + "/examples/campus");
  std::unique_ptr<hw::Scene> scene;
  tbb::task_arena two(2);
  two.execute([&] { scene = std::make_unique<hw::Scene>(hw::build_scene_mesh(site.map, site.scene)); });

  // Street positions between the campus blocks (as sim_bench), 1 m above the ground.
  const double xs[] = {42, 122, 202, 282};
  hw::ScanSettings s;
  s.h_resolution = s.v_resolution = res_deg * 3.14159265358979323846 / 180;
  s.max_range = max_range;
  s.range_noise = 0.01;
  s.intensity = false;
  std::vector<Scan> scans;
  std::size_t points = 0;
  for (int k = 0; k < n_scans; ++k) {
    Pose T = Pose::Identity();
    const double x = xs[k % 4], y = 40.0 + 80 * (k % 3);
    T.translation() = Eigen::Vector3d(x, y, scene->ground_height(x, y) + 1.0);
    hw::ScanResult r;
    two.execute([&] { r = hw::simulate_scan(*scene, T, s, 7 + k); });
    Scan w;
    w.origin = T.translation();
    for (std::size_t i = 0; i < r.cloud.size(); ++i) {
      const Eigen::Vector3f p = (T * r.cloud.point(i).cast<double>()).cast<float>();
      w.points.x.push_back(p.x());
      w.points.y.push_back(p.y());
      w.points.z.push_back(p.z());
    }
    points += w.points.size();
    scans.push_back(std::move(w));
  }
  std::printf("campus: %d scan(s) at %.2f deg, max range %.0f m, %zu points; voxel %.3f m, truncation %.0f voxels\n",
              n_scans, res_deg, max_range, points, voxel, mapping::TsdfConfig{}.truncation);

  const mapping::TsdfConfig cfg{.voxel_size = voxel};
  auto best_of = [&](auto&& run) {
    double best = 1e30;
    for (int r = 0; r < reps; ++r) best = std::min(best, run());
    return best;
  };
  mapping::TsdfVolume serial(cfg);
  const double t_serial = best_of([&] {
    serial = mapping::TsdfVolume(cfg);
    const auto t0 = Clock::now();
    for (const Scan& sc : scans) serial.integrate_serial(sc.points, sc.origin);
    return seconds_since(t0);
  });
  std::printf("%-22s %10s %14s %10s %10s\n", "variant", "time_s", "points/s", "vs_serial", "identical");
  std::printf("%-22s %10.3f %14.0f %9.2fx %10s\n", "serial reference", t_serial, points / t_serial, 1.0, "-");
  mapping::TsdfVolume parallel(cfg);
  for (int threads : {1, 2}) {
    tbb::task_arena arena(threads);
    double t = 0;
    arena.execute([&] {
      t = best_of([&] {
        parallel = mapping::TsdfVolume(cfg);
        const auto t0 = Clock::now();
        for (const Scan& sc : scans) parallel.integrate(sc.points, sc.origin);
        return seconds_since(t0);
      });
    });
    const std::string name = "parallel, " + std::to_string(threads) + " thread(s)";
    std::printf("%-22s %10.3f %14.0f %9.2fx %10s\n", name.c_str(), t, points / t, t_serial / t,
                parallel == serial ? "yes" : "NO");
  }

  double t_normals = 0, t_mesh = 0;
  mapping::Mesh mesh;
  two.execute([&] {
    t_normals = best_of([&] {
      const auto t0 = Clock::now();
      for (const Scan& sc : scans) mapping::estimate_normals(sc.points, sc.origin, cfg.normal_cell * voxel);
      return seconds_since(t0);
    });
    t_mesh = best_of([&] {
      const auto t0 = Clock::now();
      mesh = parallel.extract_mesh();
      return seconds_since(t0);
    });
  });
  std::printf("normal estimation (2 threads): %.3f s (%.0f points/s), part of the integration above\n", t_normals,
              points / t_normals);
  std::printf("mesh extraction (2 threads): %.3f s for %llu voxels -> %zu triangles, %.0f m2\n", t_mesh,
              static_cast<unsigned long long>(parallel.voxel_count()), mesh.triangles.size(), mesh.area());

  // Quality against the truth, and the truth's own speed (point queries, 1 and 2 threads).
  const auto tb = Clock::now();
  std::unique_ptr<hw::SurfaceDistance> truth;
  two.execute([&] { truth = std::make_unique<hw::SurfaceDistance>(*scene); });
  const double t_build = seconds_since(tb);
  hw::SurfaceError area, vert;
  double t_q[2] = {0, 0};
  for (int threads : {1, 2}) {
    tbb::task_arena arena(threads);
    arena.execute([&] {
      const auto t0 = Clock::now();
      vert = hw::surface_error(*truth, mesh.vertices);
      t_q[threads - 1] = seconds_since(t0);
    });
  }
  two.execute([&] { area = hw::mesh_surface_error(*truth, mesh.vertices, mesh.triangles); });
  std::printf("mesh error vs truth: area-weighted mean %.4f m, p95 %.4f m; per vertex mean %.4f m, p95 %.4f m\n",
              area.mean, area.p95, vert.mean, vert.p95);
  std::printf("surface distance: BVH of %zu triangles in %.3f s; %.0f queries/s (1 thread), %.0f (2 threads)\n",
              scene->mesh().triangle_count(), t_build, mesh.vertices.size() / t_q[0], mesh.vertices.size() / t_q[1]);
  return 0;
}
