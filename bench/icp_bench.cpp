// Pairwise ICP against PCL in the same run (issue 7): same pairs, same initial guesses,
// same coarse-to-fine schedule, time and final error for
//   vantage    registration::align (point-to-plane, nanoflann, TBB) at 2 threads and 1,
//   pcl p2p    pcl::IterativeClosestPoint<PointXYZ> (point-to-point),
//   pcl p2pl   pcl::IterativeClosestPointWithNormals<PointNormal> (point-to-plane, the
//              target's normals from pcl::NormalEstimation, k = 10, as ours).
// The pairs are simulated 360-degree scans of examples/quad (hw::simulate_scan, 0.5 deg
// grid, 5 mm range noise, 60 m range, returns up to 88 deg of grazing as a real scanner
// gives on the ground), about 100k points each, with an initial guess off by 0.5 m and
// 3 deg. PCL runs each level of IcpConfig's default schedule on the very point sets ours
// builds (voxel centroids, computed outside PCL's timing), so both solve the same problem;
// Vantage's time includes its downsampling, normals and k-d trees. Error is against the
// simulator's ground truth.
//
// Run: build/bench/icp_bench [--repeat N]
#include <pcl/features/normal_3d.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/search/kdtree.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>
#include <string>
#include <vector>

#include "vantage/hw/sim_models.hpp"
#include "vantage/hw/site_scene.hpp"
#include "vantage/registration/icp.hpp"
#include "vantage/registration/preprocess.hpp"

namespace {

using namespace vantage;
using registration::IcpConfig;

struct Pair {
  std::string name;
  PointCloud target, source;  // scanner frames
  Pose truth, init;           // T_target_source
};

Pose scan_pose(const hw::Scene& scene, double x, double y, double heading) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, scene.ground_height(x, y) + 1.0);
  return T;
}

std::vector<Pair> make_pairs() {
  const auto site = hw::load_site(std::string(VANTAGE_SOURCE_DIR) + "/examples/quad");
  const hw::Scene scene(hw::build_scene_mesh(site.map, site.scene));
  hw::ScanSettings s;
  s.h_resolution = s.v_resolution = 0.5 * M_PI / 180;
  s.max_range = 60;
  s.max_grazing = 88 * M_PI / 180;
  struct Spec {
    const char* name;
    double x0, y0, h0, x1, y1, h1;
    Eigen::Vector3d axis, dt;
  };
  const Spec specs[] = {{"street, 24 m apart", 54, 53, 0.3, 78, 53, 1.2, {0.3, 0.2, 0.93}, {0.3, -0.4, 0.0}},
                        {"around a corner, 27 m apart", 54, 77, -0.5, 66, 101, 2.0, {-0.2, 0.1, 0.97}, {-0.35, 0.2, 0.3}}};
  std::vector<Pair> pairs;
  std::uint64_t seed = 1;
  for (const auto& sp : specs) {
    const Pose A = scan_pose(scene, sp.x0, sp.y0, sp.h0), B = scan_pose(scene, sp.x1, sp.y1, sp.h1);
    Pair p;
    p.name = sp.name;
    p.target = hw::simulate_scan(scene, A, s, seed++).cloud;
    p.source = hw::simulate_scan(scene, B, s, seed++).cloud;
    p.truth = A.inverse() * B;
    Pose err = Pose::Identity();
    err.linear() = Eigen::AngleAxisd(3 * M_PI / 180, sp.axis.normalized()).toRotationMatrix();
    err.translation() = sp.dt.normalized() * 0.5;
    p.init = p.truth * err;
    pairs.push_back(std::move(p));
  }
  return pairs;
}

struct Outcome {
  Pose T = Pose::Identity();
  int iterations = 0;
  double wall = 1e30, cpu = 1e30;  // best of the repeats, seconds
};

double cpu_now() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

Outcome timed(int repeat, const std::function<Outcome()>& fn) {
  Outcome best;
  for (int r = 0; r < repeat; ++r) {
    const auto w0 = std::chrono::steady_clock::now();
    const double c0 = cpu_now();
    Outcome o = fn();
    o.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    o.cpu = cpu_now() - c0;
    if (o.wall < best.wall) best = o;
  }
  return best;
}

template <typename P>
typename pcl::PointCloud<P>::Ptr to_pcl(const PointCloud& c) {
  typename pcl::PointCloud<P>::Ptr out(new pcl::PointCloud<P>);
  out->resize(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    (*out)[i].x = c.x[i];
    (*out)[i].y = c.y[i];
    (*out)[i].z = c.z[i];
  }
  return out;
}

/// PCL's ICP level by level of `config`, each level starting where the last ended.
template <typename Icp, typename P>
Outcome run_pcl(const std::vector<PointCloud>& tgt_levels, const std::vector<PointCloud>& src_levels,
                const Pose& init, const IcpConfig& config, bool normals) {
  Eigen::Matrix4f guess = init.matrix().cast<float>();
  Outcome o;
  for (std::size_t k = 0; k < config.levels.size(); ++k) {
    auto tgt = to_pcl<P>(tgt_levels[k]);
    auto src = to_pcl<P>(src_levels[k]);
    if constexpr (std::is_same_v<P, pcl::PointNormal>) {
      if (normals) {
        pcl::NormalEstimation<P, P> ne;
        ne.setSearchMethod(typename pcl::search::KdTree<P>::Ptr(new pcl::search::KdTree<P>));
        ne.setKSearch(config.normal_neighbors);
        ne.setInputCloud(tgt);
        ne.compute(*tgt);
      }
    }
    Icp icp;
    icp.setInputSource(src);
    icp.setInputTarget(tgt);
    icp.setMaxCorrespondenceDistance(config.levels[k].max_distance);
    icp.setMaximumIterations(config.levels[k].max_iterations);
    // Our convergence test: a step under 1e-5 m and 1e-6 rad, or a relative change of
    // the error under 1e-7.
    icp.setTransformationEpsilon(config.translation_epsilon * config.translation_epsilon);
    icp.setTransformationRotationEpsilon(std::cos(config.rotation_epsilon));
    icp.getConvergeCriteria()->setRelativeMSE(config.error_epsilon);
    pcl::PointCloud<P> aligned;
    icp.align(aligned, guess);
    guess = icp.getFinalTransformation();
    o.iterations += icp.nr_iterations_;
  }
  o.T.matrix() = guess.cast<double>();
  return o;
}

template <typename Icp, typename P>
struct ExposedIcp : Icp {
  using Icp::nr_iterations_;
};

void report(const char* method, const Outcome& o, const Pair& p, double base_wall) {
  const Pose d = p.truth.inverse() * o.T;
  std::printf("  %-34s %8.3f s wall %8.3f s cpu %5d it  %7.2f mm %7.4f deg  %6.2fx\n", method, o.wall, o.cpu,
              o.iterations, 1000 * d.translation().norm(), Eigen::AngleAxisd(d.rotation()).angle() * 180 / M_PI,
              o.wall / base_wall);
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 3;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--repeat") repeat = std::max(1, std::stoi(argv[i + 1]));
  const IcpConfig config;
  const auto pairs = make_pairs();
  std::printf("ICP: %zu levels (voxel/max distance m: ", config.levels.size());
  for (const auto& l : config.levels) std::printf("%.2f/%.2f ", l.voxel_size, l.max_distance);
  std::printf("), best of %d; ratio = wall time / vantage's at 2 threads\n", repeat);
  for (const auto& p : pairs) {
    std::printf("%s: target %zu points, source %zu points\n", p.name.c_str(), p.target.size(), p.source.size());
    auto vantage_at = [&](int threads) {
      tbb::task_arena arena(threads);
      return timed(repeat, [&] {
        Outcome o;
        arena.execute([&] {
          const auto r = registration::align(p.target, p.source, p.init, config);
          o.T = r.T_target_source;
          o.iterations = r.iterations;
        });
        return o;
      });
    };
    const Outcome v2 = vantage_at(2), v1 = vantage_at(1);
    // The point sets ours registers at each level, for PCL.
    std::vector<PointCloud> tl, sl;
    for (const auto& l : config.levels) {
      tl.push_back(registration::voxel_downsample(p.target, l.voxel_size));
      sl.push_back(registration::voxel_downsample(p.source, l.voxel_size));
    }
    using P2P = ExposedIcp<pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>, pcl::PointXYZ>;
    using P2Pl = ExposedIcp<pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal>, pcl::PointNormal>;
    const Outcome pp = timed(repeat, [&] { return run_pcl<P2P, pcl::PointXYZ>(tl, sl, p.init, config, false); });
    const Outcome pl = timed(repeat, [&] { return run_pcl<P2Pl, pcl::PointNormal>(tl, sl, p.init, config, true); });
    Outcome start;
    start.T = p.init;
    start.wall = start.cpu = 0;
    report("initial guess", start, p, v2.wall);
    report("vantage align, 2 threads", v2, p, v2.wall);
    report("vantage align, 1 thread", v1, p, v2.wall);
    report("pcl::IterativeClosestPoint", pp, p, v2.wall);
    report("pcl::IterativeClosestPointWithNormals", pl, p, v2.wall);
  }
  return 0;
}
