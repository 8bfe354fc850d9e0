// Voxel integration (seed section 5) against OctoMap's OcTree::insertPointCloud at the
// same resolution and maximum range, on OctoMap's own example scan
// (shared/data/octomap/spherical_scan.graph), in one run. Points are put in the world
// frame once, outside the timings; each side's best of `reps` runs into a fresh map is
// reported; then a simulated campus-style scan (about 1 M points by default) at coarse
// voxels, one run per side. Usage: voxel_bench [reps] [campus_points]
#include <octomap/OcTree.h>
#include <octomap/ScanGraph.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "vantage/mapping/integrate.hpp"

namespace {

using Clock = std::chrono::steady_clock;

template <class F>
double best_of(int reps, F&& f) {
  double best = 1e30;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = Clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return best;
}

// One side-by-side row: OctoMap against Vantage on 1 and 2 threads, best of `reps`.
void compare(const char* name, const std::vector<octomap::Pointcloud>& oct_clouds,
             const std::vector<octomap::point3d>& oct_origins, const std::vector<vantage::PointCloud>& clouds,
             const std::vector<Eigen::Vector3d>& origins, std::size_t points, double res, double range, int reps) {
  std::size_t oct_leaves = 0;
  const double t_oct = best_of(reps, [&] {
    octomap::OcTree tree(res);
    for (std::size_t s = 0; s < oct_clouds.size(); ++s) tree.insertPointCloud(oct_clouds[s], oct_origins[s], range);
    oct_leaves = tree.getNumLeafNodes();
  });
  double t_v[2];
  std::uint64_t seen = 0;
  for (int threads : {1, 2}) {
    tbb::task_arena arena(threads);  // started outside the timing, as the engine's is
    arena.execute([&] {
      t_v[threads - 1] = best_of(reps, [&] {
        vantage::mapping::VoxelGrid grid(res);
        for (std::size_t s = 0; s < clouds.size(); ++s)
          vantage::mapping::integrate_scan(grid, clouds[s], origins[s], {.max_range = range > 0 ? range : 0, .grain = 512});
        seen = grid.seen_count();
      });
    });
  }
  char range_text[32] = "none";
  if (range > 0) std::snprintf(range_text, sizeof range_text, "%.1f", range);
  std::printf("%-9s %-8.2f %-9s %14.0f %14.0f %14.0f %9.2fx %9.2fx   (octomap %zu leaves, vantage %llu seen voxels)\n", name,
              res, range_text, points / t_oct, points / t_v[0],
              points / t_v[1], t_oct / t_v[0], t_oct / t_v[1], oct_leaves, static_cast<unsigned long long>(seen));
}

// A campus-style scan, simulated: a scanner 1.5 m above the ground in a street grid of
// box buildings (40 m blocks, 8-30 m high), a 360 x 60 degree fan of rays cast exactly
// against the ground plane and the boxes; rays with no return within 100 m are dropped.
octomap::Pointcloud campus_scan(const octomap::point3d& o, std::size_t target_points) {
  struct Box { float lo[3], hi[3]; };
  std::vector<Box> boxes;
  for (int i = -3; i <= 3; ++i)
    for (int j = -3; j <= 3; ++j) {
      const float h = 8.f + static_cast<float>((i * 7 + j * 13 + 100) % 23);
      boxes.push_back({{i * 40.f + 8, j * 40.f + 8, 0}, {i * 40.f + 32, j * 40.f + 32, h}});
    }
  const double deg = 3.14159265358979 / 180;
  const int el_n = 600, az_n = static_cast<int>(target_points / el_n) + 1;
  octomap::Pointcloud pc;
  for (int e = 0; e < el_n; ++e)
    for (int a = 0; a < az_n; ++a) {
      const double el = (-30 + 60.0 * e / el_n) * deg, az = 2 * 3.14159265358979 * a / az_n;
      const float d[3] = {static_cast<float>(std::cos(el) * std::cos(az)), static_cast<float>(std::cos(el) * std::sin(az)),
                          static_cast<float>(std::sin(el))};
      float best = 100.f;
      if (d[2] < 0) best = std::min(best, -o.z() / d[2]);
      for (const Box& b : boxes) {  // slab test
        float t0 = 0, t1 = best;
        for (int k = 0; k < 3 && t0 <= t1; ++k) {
          const float inv = 1.f / d[k], ta = (b.lo[k] - o(k)) * inv, tb = (b.hi[k] - o(k)) * inv;
          t0 = std::max(t0, std::min(ta, tb));
          t1 = std::min(t1, std::max(ta, tb));
        }
        if (t0 <= t1 && t0 > 0) best = t0;
      }
      if (best < 100.f) pc.push_back(o.x() + best * d[0], o.y() + best * d[1], o.z() + best * d[2]);
    }
  return pc;
}

vantage::PointCloud to_vantage(const octomap::Pointcloud& pc) {
  vantage::PointCloud v;
  for (std::size_t i = 0; i < pc.size(); ++i) {
    v.x.push_back(pc[i].x());
    v.y.push_back(pc[i].y());
    v.z.push_back(pc[i].z());
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::atoi(argv[1]) : 3;
  const std::size_t campus_points = argc > 2 ? static_cast<std::size_t>(std::atoll(argv[2])) : 1000000;
  const std::string path = std::string(VANTAGE_SHARED_DATA) + "/octomap/spherical_scan.graph";
  octomap::ScanGraph graph;
  if (!graph.readBinary(path)) {
    std::fprintf(stderr, "cannot read %s\n", path.c_str());
    return 1;
  }
  // World-frame points and origins, for both sides.
  std::vector<octomap::Pointcloud> oct_clouds;
  std::vector<octomap::point3d> oct_origins;
  std::vector<vantage::PointCloud> clouds;
  std::vector<Eigen::Vector3d> origins;
  std::size_t points = 0;
  for (const octomap::ScanNode* node : graph) {
    octomap::Pointcloud pc(*node->scan);
    pc.transform(node->pose);
    points += pc.size();
    clouds.push_back(to_vantage(pc));
    oct_origins.push_back(node->pose.trans());
    origins.emplace_back(node->pose.trans().x(), node->pose.trans().y(), node->pose.trans().z());
    oct_clouds.push_back(std::move(pc));
  }
  std::printf("spherical_scan.graph: %zu scan(s), %zu points\n", clouds.size(), points);
  std::printf("%-9s %-8s %-9s %14s %14s %14s %10s %10s\n", "scan", "voxel_m", "range_m", "octomap_pts/s",
              "vantage1_pts/s", "vantage2_pts/s", "ratio_1t", "ratio_2t");
  const double cases[][2] = {{0.1, -1}, {0.1, 10}, {0.25, -1}, {1.0, -1}};
  for (const auto& c : cases) compare("spherical", oct_clouds, oct_origins, clouds, origins, points, c[0], c[1], reps);
  // Simulated campus scan (one scan, about campus_points points), once per side.
  const octomap::point3d o(20.f, 20.f, 1.5f);
  const octomap::Pointcloud campus = campus_scan(o, campus_points);
  std::printf("campus scan (simulated): 1 scan, %zu points\n", campus.size());
  const std::vector<octomap::Pointcloud> cc{campus};
  const std::vector<octomap::point3d> co{o};
  const std::vector<vantage::PointCloud> vc{to_vantage(campus)};
  const std::vector<Eigen::Vector3d> vo{Eigen::Vector3d(o.x(), o.y(), o.z())};
  const double campus_cases[][2] = {{1.0, 60}, {0.5, 60}};
  for (const auto& c : campus_cases) compare("campus", cc, co, vc, vo, campus.size(), c[0], c[1], 1);
  return 0;
}
