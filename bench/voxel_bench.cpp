// Voxel integration (seed section 5) against OctoMap's OcTree::insertPointCloud at the
// same resolution and maximum range, on OctoMap's own example scan
// (shared/data/octomap/spherical_scan.graph), in one run. Points are put in the world
// frame once, outside the timings; each side's best of `reps` runs into a fresh map is
// reported. Usage: voxel_bench [reps]
#include <octomap/OcTree.h>
#include <octomap/ScanGraph.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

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

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::atoi(argv[1]) : 3;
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
    vantage::PointCloud v;
    for (std::size_t i = 0; i < pc.size(); ++i) {
      v.x.push_back(pc[i].x());
      v.y.push_back(pc[i].y());
      v.z.push_back(pc[i].z());
    }
    points += pc.size();
    oct_origins.push_back(node->pose.trans());
    origins.emplace_back(node->pose.trans().x(), node->pose.trans().y(), node->pose.trans().z());
    oct_clouds.push_back(std::move(pc));
    clouds.push_back(std::move(v));
  }
  std::printf("spherical_scan.graph: %zu scan(s), %zu points\n", clouds.size(), points);
  std::printf("%-8s %-9s %14s %14s %14s %10s %10s\n", "voxel_m", "range_m", "octomap_pts/s", "vantage1_pts/s",
              "vantage2_pts/s", "ratio_1t", "ratio_2t");
  const double cases[][2] = {{0.1, -1}, {0.1, 10}, {0.25, -1}, {1.0, -1}};
  for (const auto& c : cases) {
    const double res = c[0], range = c[1];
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
    std::printf("%-8.2f %-9s %14.0f %14.0f %14.0f %9.2fx %9.2fx   (octomap %zu leaves, vantage %llu seen voxels)\n", res,
                range > 0 ? std::to_string(range).substr(0, 4).c_str() : "none", points / t_oct, points / t_v[0],
                points / t_v[1], t_oct / t_v[0], t_oct / t_v[1], oct_leaves, static_cast<unsigned long long>(seen));
  }
  return 0;
}
