// The batch registration's second chance for a scan no pair registered: ICP against the
// union of its registered neighbours (batch.hpp, BatchConfig::submap_neighbors). A scan
// at the end of a lane shares a few per cent of its points with each neighbour, too
// little for any one pair's overlap test, but its neighbours together see most of it.
// A scan on an island (pairs join it only to scans with no edge to the main group) gets
// the same try against the main group, so that not its priors alone place the island.
#include <tbb/parallel_for.h>

#include <algorithm>

#include "vantage/engine/error.hpp"
#include "vantage/registration/batch.hpp"

namespace vantage::registration {

namespace {

/// The finest level of each neighbour (already downsampled) moved into `T_frame_world`.
PointCloud submap_cloud(const std::vector<PreparedCloud>& prepared, const std::vector<Pose>& T_world_scan,
                        const std::vector<std::size_t>& members, const Pose& T_frame_world) {
  PointCloud out;
  for (std::size_t j : members) {
    const PointCloud level = prepared[j].level_cloud(prepared[j].levels() - 1);
    const Eigen::Isometry3f T = (T_frame_world * T_world_scan[j]).cast<float>();
    out.reserve(out.size() + level.size(), false, false);
    for (std::size_t k = 0; k < level.size(); ++k) {
      const Eigen::Vector3f p = T * level.point(k);
      out.x.push_back(p.x());
      out.y.push_back(p.y());
      out.z.push_back(p.z());
    }
  }
  return out;
}

}  // namespace

std::vector<std::size_t> submap_candidates(const BatchResult& solved, const BatchConfig& config) {
  std::vector<std::size_t> out;
  if (!solved.ok || config.submap_neighbors < 1) return out;
  const bool grouped = solved.group.size() == solved.quality.size();
  for (std::size_t i = 0; i < solved.quality.size(); ++i)
    if (solved.quality[i].status != RegistrationStatus::registered || (grouped && solved.group[i] > 0)) out.push_back(i);
  return out;
}

std::vector<PairResult> register_to_submaps(const std::vector<ScanInput>& scans, const std::vector<PreparedCloud>& prepared,
                                            const BatchResult& solved, const BatchConfig& config,
                                            const std::function<void()>& done) {
  config.validate();
  if (prepared.size() != scans.size() || solved.quality.size() != scans.size() || solved.T_world_scan.size() != scans.size())
    throw bad_input("register_to_submaps: one prepared cloud, pose and quality per scan is needed");
  const std::vector<std::size_t> failed = submap_candidates(solved, config);  // or on an island
  const bool grouped = solved.group.size() == scans.size();
  const auto island = [&](std::size_t i) { return grouped && solved.group[i] > 0; };
  std::vector<PairResult> out(failed.size());
  std::vector<char> tried(failed.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, failed.size(), 1), [&](const auto& r) {
    for (std::size_t f = r.begin(); f < r.end(); ++f) {
      const std::size_t i = failed[f];
      const Eigen::Vector3d at = scans[i].T_world_scan.translation();
      std::vector<std::pair<double, std::size_t>> near;
      for (std::size_t j = 0; j < scans.size(); ++j) {
        if (solved.quality[j].status != RegistrationStatus::registered) continue;
        if (island(i) && solved.group[j] != 0) continue;  // an island's own scans cannot place it
        const double d = (solved.T_world_scan[j].translation() - at).norm();
        if (d <= 2 * config.max_pair_distance) near.emplace_back(d, j);  // a union sees farther than one scan
      }
      std::sort(near.begin(), near.end());
      if (near.size() > static_cast<std::size_t>(config.submap_neighbors))
        near.resize(static_cast<std::size_t>(config.submap_neighbors));
      if (near.empty()) continue;
      std::vector<std::size_t> members;
      for (const auto& [d, j] : near) members.push_back(j);
      const std::size_t k = members.front();
      const Pose T_k_world = solved.T_world_scan[k].inverse();
      const PointCloud target = submap_cloud(prepared, solved.T_world_scan, members, T_k_world);
      out[f].target = k;
      out[f].source = i;
      out[f].submap_scans = members.size();
      out[f].icp = align(PreparedCloud(target, config.icp), prepared[i], T_k_world * scans[i].T_world_scan, config.icp);
      tried[f] = 1;
      if (done) done();
    }
  });
  std::vector<PairResult> kept;
  for (std::size_t f = 0; f < out.size(); ++f)
    if (tried[f]) kept.push_back(std::move(out[f]));
  return kept;
}

}  // namespace vantage::registration
