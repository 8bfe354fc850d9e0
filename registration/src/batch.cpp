#include "vantage/registration/batch.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "box.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::registration {

void BatchConfig::validate() const {
  icp.validate();
  graph.validate();
  if (!(max_pair_distance > 0) || !std::isfinite(max_pair_distance))
    throw bad_input("BatchConfig.max_pair_distance must be > 0 metres, got " + std::to_string(max_pair_distance));
  if (max_neighbors < 1) throw bad_input("BatchConfig.max_neighbors must be >= 1, got " + std::to_string(max_neighbors));
  if (!(prior_gate >= 0) || !std::isfinite(prior_gate))
    throw bad_input("BatchConfig.prior_gate must be >= 0, got " + std::to_string(prior_gate));
  if (submap_neighbors < 0)
    throw bad_input("BatchConfig.submap_neighbors must be >= 0, got " + std::to_string(submap_neighbors));
}

ScanInput scan_input(const ScanStore& store, const ScanInfo& info) {
  ScanInput in;
  in.id = info.id;
  in.points = store.read_scan(info.id);
  in.T_world_scan = info.meta.T_world_scan;
  in.covariance = info.meta.covariance;
  return in;
}

namespace {

PoseCovariance covariance_of(const ScanInput& s, const PoseGraphConfig& graph) {
  if (s.covariance) return *s.covariance;
  PoseCovariance c = PoseCovariance::Zero();
  for (int k = 0; k < 6; ++k)
    c(k, k) = std::pow(k < 3 ? graph.default_translation_sigma : graph.default_rotation_sigma, 2);
  return c;
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

/// Squared Mahalanobis distance between the source pose ICP implies (target's initial
/// pose times T_target_source) and the source's initial pose, in the store's convention
/// (world translation, left rotation vector).
double prior_disagreement(const ScanInput& target, const ScanInput& source, const Pose& T_target_source,
                          const PoseGraphConfig& graph) {
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  const Pose implied = target.T_world_scan * T_target_source;
  Vector6d d;
  d.head<3>() = implied.translation() - source.T_world_scan.translation();
  const Eigen::AngleAxisd aa(implied.rotation() * source.T_world_scan.rotation().transpose());
  d.tail<3>() = aa.angle() * aa.axis();
  // A left rotation r of the target moves the implied source by r x (t_source - t_target).
  Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Identity();
  J.block<3, 3>(0, 3) = -skew(implied.translation() - target.T_world_scan.translation());
  Eigen::Matrix<double, 6, 6> S = J * covariance_of(target, graph) * J.transpose() + covariance_of(source, graph);
  for (int k = 0; k < 6; ++k) S(k, k) += std::pow(k < 3 ? graph.edge_translation_floor : graph.edge_rotation_floor, 2);
  return d.dot(S.ldlt().solve(d));
}

/// BatchResult::group of each scan over `edges`.
std::vector<int> groups_of(const std::vector<ScanInput>& scans, const std::vector<PoseGraphEdge>& edges) {
  std::vector<std::size_t> parent(scans.size());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = i;
  const auto root = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::vector<char> joined(scans.size(), 0);
  for (const auto& e : edges) {
    parent[root(e.source)] = root(e.target);
    joined[e.source] = joined[e.target] = 1;
  }
  const std::size_t n = scans.size();
  std::vector<std::size_t> size(n, 0), roots;  // roots in the order of their first scan
  std::vector<char> fixed(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (joined[i]) {
      const std::size_t r = root(i);
      if (size[r]++ == 0) roots.push_back(r);
      fixed[r] = fixed[r] || scans[i].fixed;
    }
  // The main group first (a fixed scan, then size, then the first scan's index).
  std::stable_sort(roots.begin(), roots.end(), [&](std::size_t a, std::size_t b) {
    return fixed[a] != fixed[b] ? fixed[a] != 0 : size[a] > size[b];
  });
  std::vector<int> label(n, -1), group(n, -1);
  for (std::size_t k = 0; k < roots.size(); ++k) label[roots[k]] = static_cast<int>(k);
  for (std::size_t i = 0; i < n; ++i)
    if (joined[i]) group[i] = label[root(i)];
  return group;
}

}  // namespace


std::vector<ScanPair> candidate_pairs(const std::vector<Pose>& T, const std::vector<BoundingBox>& bbox,
                                      const BatchConfig& config) {
  config.validate();
  if (T.size() != bbox.size()) throw bad_input("candidate_pairs: one bounding box per pose is needed");
  std::vector<BoundingBox> world(T.size());
  for (std::size_t i = 0; i < T.size(); ++i) world[i] = detail::moved_box(bbox[i], T[i]);
  std::vector<ScanPair> pairs;
  for (std::size_t i = 0; i < T.size(); ++i) {
    std::vector<std::pair<double, std::size_t>> near;
    for (std::size_t j = 0; j < T.size(); ++j) {
      if (j == i) continue;
      const double d = (T[i].translation() - T[j].translation()).norm();
      if (d <= config.max_pair_distance && detail::boxes_intersect(world[i], world[j])) near.emplace_back(d, j);
    }
    std::sort(near.begin(), near.end());
    if (near.size() > static_cast<std::size_t>(config.max_neighbors)) near.resize(static_cast<std::size_t>(config.max_neighbors));
    for (const auto& [d, j] : near) pairs.emplace_back(std::min(i, j), std::max(i, j));
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

std::vector<PreparedCloud> prepare_scans(const std::vector<ScanInput>& scans, const IcpConfig& config) {
  config.validate();
  std::vector<PreparedCloud> out(scans.size());
  tbb::parallel_for(std::size_t{0}, scans.size(), [&](std::size_t i) {
    if (scans[i].points.empty()) throw bad_input("registration: the scan has no points", {.scan = scans[i].id});
    out[i] = PreparedCloud(scans[i].points, config);
  });
  return out;
}

std::vector<PairResult> register_pairs(const std::vector<PreparedCloud>& prepared, const std::vector<Pose>& T,
                                       const std::vector<ScanPair>& pairs, const IcpConfig& config,
                                       const std::function<void()>& done) {
  config.validate();
  if (prepared.size() != T.size()) throw bad_input("register_pairs: one pose per prepared scan is needed");
  std::vector<PairResult> out(pairs.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pairs.size(), 1), [&](const auto& r) {
    for (std::size_t k = r.begin(); k < r.end(); ++k) {
      const auto [i, j] = pairs[k];
      if (i >= T.size() || j >= T.size() || i == j) throw bad_input("register_pairs: pair " + std::to_string(k) + " is not valid");
      out[k].target = i;
      out[k].source = j;
      out[k].icp = align(prepared[i], prepared[j], T[i].inverse() * T[j], config);
      if (done) done();
    }
  });
  return out;
}

BatchResult solve_batch(const std::vector<ScanInput>& scans, std::vector<PairResult> pairs, const BatchConfig& config) {
  const auto start = std::chrono::steady_clock::now();
  config.validate();
  BatchResult res;
  res.pairs = std::move(pairs);
  std::vector<PoseGraphNode> nodes;
  for (const auto& s : scans) {
    nodes.push_back({s.id, s.T_world_scan, s.covariance, s.fixed});
    res.T_world_scan.push_back(s.T_world_scan);
  }
  std::vector<PoseGraphEdge> edges;
  struct Stats {
    int edges = 0, iterations = 0, tried = 0, submap = 0;
    double rmse = 0, inliers = 0;
    std::map<std::string, int> failures;
  };
  std::vector<Stats> stats(scans.size());
  for (const auto& p : res.pairs) {
    if (p.target >= scans.size() || p.source >= scans.size()) throw bad_input("solve_batch: a pair names a scan that does not exist");
    const bool consistent =
        !p.icp.converged || config.prior_gate == 0 ||
        prior_disagreement(scans[p.target], scans[p.source], p.icp.T_target_source, config.graph) <= config.prior_gate;
    const bool accepted = p.icp.converged && consistent;
    if (!consistent) ++res.rejected_by_priors;
    res.pair_edge.push_back(accepted ? static_cast<int>(edges.size()) : -1);
    res.pair_gated.push_back(!consistent);
    for (std::size_t s : {p.target, p.source}) {
      ++stats[s].tried;
      if (!accepted) {
        ++stats[s].failures[consistent ? to_string(p.icp.status) : "far from the initial poses"];
        continue;
      }
      ++stats[s].edges;
      stats[s].iterations += p.icp.iterations;
      stats[s].rmse += p.icp.rmse;
      stats[s].inliers += p.icp.inlier_fraction;
    }
    if (accepted && p.submap_scans > 0) stats[p.source].submap = static_cast<int>(p.submap_scans);
    if (accepted) edges.push_back({p.target, p.source, p.icp.T_target_source, p.icp.information});
  }
  res.edges = edges.size();
  res.group = groups_of(scans, edges);
  res.quality.resize(scans.size());
  if (scans.empty()) {
    res.message = "no scans";
    return res;
  }
  res.graph = optimize_pose_graph(nodes, edges, config.graph);
  res.ok = res.graph.ok;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    RegistrationQuality& q = res.quality[i];
    const Stats& st = stats[i];
    char buf[160];
    if (res.ok && st.edges > 0) {
      res.T_world_scan[i] = res.graph.T_world_scan[i];
      q.status = RegistrationStatus::registered;
      q.rmse = st.rmse / st.edges;
      q.inlier_fraction = st.inliers / st.edges;
      q.iterations = st.iterations;
      if (st.submap > 0 && st.edges == 1)
        std::snprintf(buf, sizeof buf, "pose graph: no pair registered, the submap of its %d nearest scans did; %zu edges in all",
                      st.submap, edges.size());
      else if (st.submap > 0)
        std::snprintf(buf, sizeof buf,
                      "pose graph: %d of %d pairs registered, an island joined by the submap of its %d nearest scans; %zu edges in all",
                      st.edges - 1, st.tried - 1, st.submap, edges.size());
      else
        std::snprintf(buf, sizeof buf, "pose graph: %d of %d pairs registered, %zu edges in all", st.edges, st.tried,
                      edges.size());
      q.note = buf;
    } else {
      q.status = RegistrationStatus::failed;
      if (!res.ok) {
        q.note = res.graph.message;
      } else if (st.tried == 0) {
        q.note = "no overlapping scan near its initial pose";
      } else {
        q.note = "no pair registered:";
        for (const auto& [why, n] : st.failures) q.note.append(" ").append(std::to_string(n)).append(" ").append(why);
      }
    }
  }
  std::size_t registered = 0;
  for (const auto& q : res.quality) registered += q.status == RegistrationStatus::registered;
  char buf[200];
  std::snprintf(buf, sizeof buf, "%zu of %zu scans registered; %zu of %zu pairs accepted (%zu converged far from the initial poses); %s",
                registered, scans.size(), edges.size(), res.pairs.size(), res.rejected_by_priors, res.graph.message.c_str());
  res.message = buf;
  res.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

BatchResult solve_with_submaps(const std::vector<ScanInput>& scans, const std::vector<PreparedCloud>& prepared,
                               std::vector<PairResult> pairs, const BatchConfig& config,
                               const std::function<void()>& done) {
  BatchResult res = solve_batch(scans, pairs, config);
  std::vector<PairResult> second = register_to_submaps(scans, prepared, res, config, done);
  if (second.empty()) return res;
  pairs.insert(pairs.end(), std::make_move_iterator(second.begin()), std::make_move_iterator(second.end()));
  return solve_batch(scans, std::move(pairs), config);
}

BatchResult register_batch(const std::vector<ScanInput>& scans, const BatchConfig& config) {
  const auto start = std::chrono::steady_clock::now();
  config.validate();
  std::vector<Pose> T;
  std::vector<BoundingBox> boxes;
  for (const auto& s : scans) {
    T.push_back(s.T_world_scan);
    boxes.push_back(BoundingBox::of(s.points));
  }
  const auto pairs = candidate_pairs(T, boxes, config);
  const auto prepared = prepare_scans(scans, config.icp);
  BatchResult res = solve_with_submaps(scans, prepared, register_pairs(prepared, T, pairs, config.icp), config);
  res.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

}  // namespace vantage::registration
