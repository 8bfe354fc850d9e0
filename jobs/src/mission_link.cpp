// Link views (mission_link.hpp).
#include "mission_link.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>

#include "mission_batch.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::jobs::mission {

namespace {

/// The point `at` metres along `path` (its end when the path is shorter).
Point2 along(const std::vector<Point2>& path, double at) {
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double leg = (path[i] - path[i - 1]).norm();
    if (at <= leg && leg > 0) return path[i - 1] + (path[i] - path[i - 1]) * (at / leg);
    at -= leg;
  }
  return path.back();
}

Point2 xy(const Pose& p) { return p.translation().head<2>(); }

/// The pairs the final pose graph will try for scan `lone` (its candidate pairs at the
/// fused poses), registered and gated as the graph does: {"pairs", "accepted", "note"}.
nlohmann::json check_pairs(Context& ctx, const std::vector<ScanInfo>& infos, std::size_t lone) {
  const registration::BatchConfig cfg = mission_batch_config();
  std::vector<Pose> T;
  std::vector<BoundingBox> boxes;
  for (const ScanInfo& s : infos) {
    T.push_back(s.meta.T_world_scan);
    boxes.push_back(s.bbox);
  }
  // The scans of lone's pairs, lone first, and the pairs in their indices.
  std::vector<std::size_t> subset{lone};
  std::vector<registration::ScanPair> pairs;
  for (const auto& [a, b] : registration::candidate_pairs(T, boxes, cfg)) {
    if (a != lone && b != lone) continue;
    subset.push_back(a == lone ? b : a);
    pairs.emplace_back(0, subset.size() - 1);
  }
  if (pairs.empty()) return {{"pairs", 0}, {"accepted", 0}, {"note", "no overlapping scan near its fused pose"}};
  std::vector<registration::ScanInput> scans;
  std::vector<Pose> Tsub;
  for (std::size_t i : subset) {
    scans.push_back(registration::scan_input(*ctx.store, infos[i]));
    Tsub.push_back(T[i]);
  }
  registration::BatchResult solved;
  ctx.engine.execute([&] {
    const auto prepared = registration::prepare_scans(scans, cfg.icp);
    solved = registration::solve_batch(scans, registration::register_pairs(prepared, Tsub, pairs, cfg.icp), cfg);
  });
  return {{"pairs", pairs.size()}, {"accepted", solved.edges}, {"note", solved.quality[0].note}};
}

/// Where the link view for `lone` stands, and towards which placed scan: on the roadmap
/// path to the placed scan (of the five nearest, straight) the roadmap reaches soonest.
std::optional<LinkView> link_for(Context& ctx, const std::vector<ScanInfo>& infos, const ScanInfo& lone) {
  const MissionConfig::Stage2& c = ctx.request.config.stage2;
  const Point2 from = xy(lone.meta.T_world_scan);
  std::vector<std::pair<double, const ScanInfo*>> placed;
  for (const ScanInfo& other : infos)
    if (other.id != lone.id && placed_while_driving(other, view_of_scan(ctx.state, other.id)))
      placed.emplace_back((xy(final_pose(other)) - from).norm(), &other);
  std::sort(placed.begin(), placed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  if (placed.empty() || placed.front().first < c.link_min_apart_m) return std::nullopt;
  std::optional<LinkView> best;
  planning::Path best_path;
  for (std::size_t k = 0; k < placed.size() && k < 5; ++k) {
    planning::Path path;
    try {
      path = ctx.roadmap->shortest_path(from, xy(final_pose(*placed[k].second)));
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::BadInput) throw;
      continue;  // no way between them on the roadmap
    }
    if (path.points.size() < 2 || (best && path.length_m >= best->apart_m)) continue;
    best = LinkView{{0, 0}, lone.id, placed[k].second->id, path.length_m};
    best_path = std::move(path);
  }
  if (!best) return std::nullopt;
  best->target = along(best_path.points, std::min(0.5 * best->apart_m, c.link_reach_m));
  return best;
}

}  // namespace

nlohmann::json LinkView::json() const { return {{"scan", scan}, {"to", to}, {"apart_m", apart_m}}; }

bool is_link_view(const ViewRecord& v) { return v.link.is_object(); }

bool placed_while_driving(const ScanInfo& info, const ViewRecord* view) {
  return info.registration.status == RegistrationStatus::registered || (view && registered_to_map(*view));
}

std::optional<LinkView> next_link_view(Context& ctx) {
  auto& judged = ctx.state.lone_scans;
  auto judged_already = [&](std::int64_t id) {
    return std::any_of(judged.begin(), judged.end(), [&](const auto& r) { return r.value("scan", std::int64_t{0}) == id; });
  };
  const std::vector<ScanInfo> infos = ctx.store->scans();
  for (std::size_t i = 0; i < infos.size(); ++i) {
    const ScanInfo& scan = infos[i];
    const ViewRecord* view = view_of_scan(ctx.state, scan.id);
    if (!view || is_link_view(*view) || placed_while_driving(scan, view) || judged_already(scan.id)) continue;
    nlohmann::json record = check_pairs(ctx, infos, i);
    record["scan"] = scan.id;
    record["link"] = nullptr;
    if (record["accepted"].get<std::size_t>() == 0)
      if (const auto link = link_for(ctx, infos, scan)) {
        record["link"] = link->json();
        record["link"]["target"] = point_json(link->target);
      }
    judged.push_back(std::move(record));
  }
  // The first link needed whose view was not taken (or tried) yet.
  for (const auto& r : judged) {
    if (!r["link"].is_object()) continue;
    const std::int64_t id = r["scan"].get<std::int64_t>();
    const bool taken = std::any_of(ctx.state.views.begin(), ctx.state.views.end(), [&](const ViewRecord& v) {
      return is_link_view(v) && v.link.value("scan", std::int64_t{0}) == id;
    });
    if (taken) continue;
    const auto& l = r["link"];
    return LinkView{{l["target"][0].get<double>(), l["target"][1].get<double>()}, id, l["to"].get<std::int64_t>(),
                    l["apart_m"].get<double>()};
  }
  return std::nullopt;
}

}  // namespace vantage::jobs::mission
