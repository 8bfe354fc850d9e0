// An A/B of the batch registration on the scans of finished missions (bench/real_sites.sh
// leaves them in OUT/SITE-seedN/site.vantage): the same scans and initial poses, the
// mission's registration settings (edges floored at 3 cm / 3 mrad) with pairs only
// against the same with the submap pass for scans no pair registered
// (BatchConfig::submap_neighbors). Pose error against the simulator's truth, which the
// mission checkpoint holds; the notes of the scans left failed go to stderr.
//
//   build/bench/batch_registration_ab STORE...
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>

#include "vantage/engine/engine.hpp"
#include "vantage/registration/batch.hpp"
#include "vantage/storage/scan_store.hpp"

using namespace vantage;

namespace {

struct Errors {
  double mean = 0, p95 = 0, max = 0;
};

Errors errors(const std::vector<Pose>& poses, const std::vector<Pose>& truth) {
  std::vector<double> e;
  for (std::size_t i = 0; i < poses.size(); ++i) e.push_back((poses[i].translation() - truth[i].translation()).norm());
  std::vector<double> sorted = e;
  std::sort(sorted.begin(), sorted.end());
  Errors out;
  for (double x : e) out.mean += x / static_cast<double>(e.size());
  out.p95 = sorted[static_cast<std::size_t>(0.95 * static_cast<double>(sorted.size() - 1))];
  out.max = sorted.back();
  return out;
}

/// The true scanner poses, in scan order: the simulator's scan truth in the checkpoint
/// (the mission's looks at obstacles are scans too, so a store whose counts differ is
/// skipped).
std::vector<Pose> truth_of(const ScanStore& store) {
  const auto cp = nlohmann::json::parse(store.checkpoint("mission").value_or("{}"));
  std::vector<Pose> out;
  for (const auto& t : cp.at("sim").at("scan_truth")) {
    Pose T = Pose::Identity();
    T.linear() = Eigen::Quaterniond(t[7].get<double>(), t[4].get<double>(), t[5].get<double>(), t[6].get<double>())
                     .normalized()
                     .toRotationMatrix();
    T.translation() = Eigen::Vector3d(t[1].get<double>(), t[2].get<double>(), t[3].get<double>());
    out.push_back(T);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: batch_registration_ab STORE...\n");
    return 2;
  }
  Engine engine({.threads = 0});
  std::printf("| store | scans | initial mean / p95 / max (m) | pairs only: mean / p95 / max, registered | with submaps: mean / p95 / max, registered |\n|---|---:|---|---|---|\n");
  for (int a = 1; a < argc; ++a) {
    const ScanStore store(argv[a], StoreOptions{.read_only = true});
    const std::vector<Pose> truth = truth_of(store);
    std::vector<registration::ScanInput> scans;
    for (const ScanInfo& info : store.scans()) scans.push_back(registration::scan_input(store, info));
    if (truth.size() != scans.size()) {
      std::printf("| %s | %zu | skipped: %zu true poses (looks at obstacles) |\n", argv[a], scans.size(), truth.size());
      continue;
    }
    std::vector<Pose> initial;
    for (const auto& s : scans) initial.push_back(s.T_world_scan);
    const Errors e0 = errors(initial, truth);
    std::string cells[2];
    for (int variant = 0; variant < 2; ++variant) {
      registration::BatchConfig cfg;
      cfg.max_pair_distance = 60;  // as jobs/src/mission_batch.cpp
      cfg.graph.edge_translation_floor = 0.03;
      cfg.graph.edge_rotation_floor = 0.003;
      if (variant == 0) cfg.submap_neighbors = 0;
      registration::BatchResult b;
      engine.execute([&] { b = registration::register_batch(scans, cfg); });
      std::size_t registered = 0;
      for (std::size_t i = 0; i < b.quality.size(); ++i) {
        const auto& q = b.quality[i];
        registered += q.status == RegistrationStatus::registered;
        if (variant == 1 && q.status != RegistrationStatus::registered)
          std::fprintf(stderr, "%s scan %lld (%.2f m off): %s\n", argv[a], static_cast<long long>(scans[i].id),
                       (initial[i].translation() - truth[i].translation()).norm(), q.note.c_str());
      }
      for (const auto& p : b.pairs)
        if (p.submap_scans > 0)
          std::fprintf(stderr, "%s scan %lld against a submap of %zu: %s, %.1f %% matched, rmse %.3f m, %d iterations\n",
                       argv[a], static_cast<long long>(scans[p.source].id), p.submap_scans,
                       to_string(p.icp.status), 100 * p.icp.inlier_fraction, p.icp.rmse, p.icp.iterations);
      const Errors e = errors(b.T_world_scan, truth);
      char buf[160];
      std::snprintf(buf, sizeof buf, "%.3f / %.3f / %.3f, %zu", e.mean, e.p95, e.max, registered);
      cells[variant] = buf;
    }
    std::printf("| %s | %zu | %.3f / %.3f / %.3f | %s | %s |\n", argv[a], scans.size(), e0.mean, e0.p95, e0.max,
                cells[0].c_str(), cells[1].c_str());
    std::fflush(stdout);
  }
  return 0;
}
