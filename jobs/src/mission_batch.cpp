// The mission's last registration: after the last scan, all of them in one pose graph.
// Registering each scan against the scans before it (mission_model.cpp) is what the
// robot needs while it drives; the graph over all scans, with every overlap as an edge
// and the GPS-fused poses as priors, spreads the errors over the whole site instead of
// inheriting the first scans' (seed section 6: "a registration component is needed").
#include "mission_batch.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>

#include "mission_model.hpp"
#include "vantage/registration/batch.hpp"

namespace vantage::jobs::mission {

registration::BatchConfig mission_batch_config() {
  registration::BatchConfig cfg;
  // Stage-1 views are planned to overlap little; the gate on the priors keeps the wider
  // search from adding wrong edges.
  cfg.max_pair_distance = 60;
  // A street scan's ICP is good to millimetres in the directions its facades fix, but
  // pairs of the mission's scans are often a street canyon apart: an edge is taken as no
  // better than 3 cm and 3 mrad, about the robot's own fused estimate, so that the graph
  // spreads the error instead of trusting the edge (bench/README.md, "Real sites").
  cfg.graph.edge_translation_floor = 0.03;
  cfg.graph.edge_rotation_floor = 0.003;
  return cfg;
}

namespace {

nlohmann::json registration_json(const RegistrationQuality& q) {
  return {{"status", "registered"}, {"rmse", q.rmse}, {"inlier_fraction", q.inlier_fraction}, {"note", q.note}};
}

/// What places scan i, the first that holds: the graph; its registration against the
/// model while driving; its match to the map. Writes the store and the view's record for
/// the graph and the map, sets `pose`; returns "pose graph", "model", "map" or null.
const char* place_scan(ScanStore& store, const ScanInfo& info, const registration::BatchResult& b, std::size_t i,
                       ViewRecord* view, Pose& pose) {
  if (b.ok && b.quality[i].status == RegistrationStatus::registered) {
    store.set_registration(info.id, b.T_world_scan[i], b.quality[i]);
    pose = b.T_world_scan[i];
    if (view) view->registration = registration_json(b.quality[i]);
    return "pose graph";
  }
  // No pair edge, but its registration against the model while the robot drove stands.
  if (info.registration.status == RegistrationStatus::registered) return "model";
  if (!view || !registered_to_map(*view)) return nullptr;
  // Neither: its own returns on the map's walls fixed the pose it was taken at.
  RegistrationQuality q;
  q.status = RegistrationStatus::registered;
  q.rmse = view->map_match.value("rmse_m", 0.0);
  q.inlier_fraction = view->map_match.value("inliers", 0.0) / std::max(1.0, view->map_match.value("returns", 1.0));
  char note[160];
  std::snprintf(note, sizeof note,
                "to the map: %.0f %% of its returns at body height on the map's walls, %.1f mm rmse; no scan registered it",
                100 * q.inlier_fraction, 1000 * q.rmse);
  q.note = note;
  store.set_registration(info.id, info.meta.T_world_scan, q);
  pose = info.meta.T_world_scan;
  view->registration = registration_json(q);
  return "map";
}

}  // namespace

nlohmann::json register_all_scans(Context& ctx) {
  const auto t0 = std::chrono::steady_clock::now();
  ScanStore& store = *ctx.store;
  std::vector<registration::ScanInput> scans;
  const std::vector<ScanInfo> infos = store.scans();
  for (const ScanInfo& info : infos) scans.push_back(registration::scan_input(store, info));
  nlohmann::json out = {{"scans", scans.size()}};
  registration::BatchResult b;
  const registration::BatchConfig cfg = mission_batch_config();
  if (scans.size() >= 2) ctx.engine.execute([&] { b = registration::register_batch(scans, cfg); });
  std::vector<std::int64_t> ids;
  std::vector<const PointCloud*> clouds;
  std::vector<Pose> poses;
  std::map<std::string, std::size_t> by;  // "pose graph", "model", "map"
  {
    ScanStore::Transaction tx(store);
    for (std::size_t i = 0; i < scans.size(); ++i) {
      ViewRecord* view = view_of_scan(ctx.state, scans[i].id);
      Pose pose = final_pose(infos[i]);  // the incremental result, unless the graph does better
      const char* placed = place_scan(store, infos[i], b, i, view, pose);
      if (placed) ++by[placed];
      if (view) {
        if (placed) {
          view->registration["by"] = placed;
          if (const auto truth = ctx.model->truth(view->scan_id)) view->pose_error = pose_error_json(*truth, pose);
        } else if (view->registration.is_object()) {
          view->registration["status"] = "failed";
        }
      }
      ids.push_back(scans[i].id);
      clouds.push_back(&scans[i].points);
      poses.push_back(pose);
    }
    tx.commit();
  }
  std::vector<double> after;
  ctx.engine.execute([&] { after = ctx.model->rebuild(ids, clouds, poses); });
  // The coverage curve and stage 1's share, now at the final poses.
  for (std::size_t i = 0; i < ids.size() && i < after.size(); ++i)
    if (ViewRecord* v = view_of_scan(ctx.state, ids[i])) {
      v->coverage_after = after[i];
      if (v->stage == 1) ctx.state.stage1_coverage = after[i];
    }
  // "registered": by any of the three; the others say by which.
  const std::size_t registered = by["pose graph"] + by["model"] + by["map"];
  out["registered"] = registered;
  out["registered_by_graph"] = by["pose graph"];
  out["registered_by_model_only"] = by["model"];
  out["registered_to_map_only"] = by["map"];
  out["failed"] = scans.size() - registered;
  out["pairs"] = b.pairs.size();
  out["edges"] = b.edges;
  out["solved"] = b.ok;
  out["note"] = b.message;
  out["time_s"] = seconds_since(t0);
  return out;
}

}  // namespace vantage::jobs::mission
