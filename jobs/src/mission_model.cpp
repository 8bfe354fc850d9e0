// Registration against the model, the voxel grid, the facade coverage and the
// next-best-view decision of the mission.
//
// The registration model is the union of the registered scans in the world frame,
// thinned to one point per 8 cm cell (first come, first kept: deterministic for the
// order of scans). A new scan is registered (ICP, point-to-plane, registration/icp.hpp)
// against the part of the model within the scanner's range of its initial position.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <unordered_map>

#include "mission_fuse.hpp"
#include "mission_model.hpp"
#include "mission_observe.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/mapping/integrate.hpp"
#include "vantage/mapping/png_image.hpp"
#include "vantage/planning/map_prior.hpp"
#include "vantage/registration/icp.hpp"
#include "vantage/storage/polygon2.hpp"

namespace vantage::jobs::mission {

namespace {

/// The registration model's thinning cell of `p`, `cell` metres.
std::uint64_t cell_key(const Eigen::Vector3d& p, double cell) {
  auto c = [cell](double v) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v / cell)) + (1 << 20)) & 0x1FFFFF; };
  return (c(p.x()) << 42) | (c(p.y()) << 21) | c(p.z());
}

/// How far around a scan the model it registers against reaches: where 95 % of its
/// points lie, and 10 m for the pose's error and the scan's own reach, at most the
/// scanner's range and that margin. The target's normals are the registration's main
/// cost (issue 14: 3/4 of stage 1 on a dense site), and the far 5 % of a scan is sparse:
/// a model 90 m around every scan cost more than it gave.
double target_radius(const PointCloud& scan, double max_range) {
  std::vector<float> r2;
  r2.reserve(scan.size() / 16 + 1);
  for (std::size_t i = 0; i < scan.size(); i += 16) r2.push_back(scan.point(i).squaredNorm());
  if (r2.empty()) return max_range + 10;
  auto at = r2.begin() + static_cast<std::ptrdiff_t>(0.95 * static_cast<double>(r2.size() - 1));
  std::nth_element(r2.begin(), at, r2.end());
  return std::min(max_range, std::sqrt(static_cast<double>(*at))) + 10;
}

/// Whether every voxel strictly between voxel `from` and the point `to` is seen-empty
/// (3-D DDA, Amanatides & Woo 1987), as the tally's occlusion constraint.
bool clear_line(const mapping::DenseVolume& v, const mapping::Index3& from, const Eigen::Vector3d& to) {
  const double vs = v.voxel_size;
  const Eigen::Vector3d a = (from.cast<double>().array() + 0.5).matrix();
  const Eigen::Vector3d b = to / vs;
  const mapping::Index3 end = b.array().floor().cast<int>();
  const Eigen::Vector3d d = b - a;
  mapping::Index3 ijk = from, step;
  Eigen::Vector3d t_max, t_delta;
  for (int k = 0; k < 3; ++k) {
    step[k] = d[k] > 0 ? 1 : (d[k] < 0 ? -1 : 0);
    t_delta[k] = step[k] != 0 ? std::abs(1.0 / d[k]) : INFINITY;
    const double boundary = step[k] > 0 ? std::floor(a[k]) + 1 : std::floor(a[k]);
    t_max[k] = step[k] != 0 ? (boundary - a[k]) / d[k] : INFINITY;
  }
  while (true) {
    int k = 0;
    if (t_max[1] < t_max[k]) k = 1;
    if (t_max[2] < t_max[k]) k = 2;
    if (t_max[k] > 1.0) return true;
    ijk[k] += step[k];
    t_max[k] += t_delta[k];
    if (ijk == end) return true;
    if (v.at(ijk) != mapping::VoxelState::empty) return false;
  }
}

PointCloud transformed(const PointCloud& cloud, const Pose& T) {
  PointCloud out;
  out.x.resize(cloud.size());
  out.y.resize(cloud.size());
  out.z.resize(cloud.size());
  const Eigen::Matrix3f R = T.rotation().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f p = R * Eigen::Vector3f(cloud.x[i], cloud.y[i], cloud.z[i]) + t;
    out.x[i] = p.x();
    out.y[i] = p.y();
    out.z[i] = p.z();
  }
  return out;
}

bool is_stage2(const ScanInfo& info) { return info.meta.name.rfind("stage2-", 0) == 0; }

}  // namespace

struct ModelBuilder::Impl {
  Context& ctx;
  mapping::VoxelGrid voxels;
  hw::FacadeCoverage coverage;
  PointCloud model;  ///< registration model, world frame
  std::unordered_map<std::uint64_t, std::uint32_t> cells;
  std::vector<Eigen::Vector3d> positions;
  std::map<std::int64_t, Pose> truth;
  /// Frontier voxels a stage-2 scan looked at (clear line of sight, within range) and
  /// did not resolve: open sky, or surfaces beyond the grazing limit. No scan will, so
  /// they are taken as resolved (seen-empty) by later decisions.
  mapping::VoxelGrid given_up;
  std::optional<double> coverage_at_truth;  ///< set by rebuild()
  /// The site map's prior with its footprints rasterized once (decision_volumes).
  mutable planning::MapPrior map_prior;
  /// The volumes of the next decision, built by give_up_unresolved right after a
  /// stage-2 scan (it needs the same volume, given-up voxels then added); any change to
  /// the model (integrate, rebuild) drops them.
  struct Decision {
    int layer = 0;
    mapping::DenseVolume volume, seen;
  };
  std::optional<Decision> next_decision;

  explicit Impl(Context& c)
      : ctx(c), voxels(c.request.voxel_size), coverage(*c.scene), given_up(c.request.voxel_size),
        map_prior(c.site.map) {}

  void add_to_model(const PointCloud& world) {
    for (std::size_t i = 0; i < world.size(); ++i) {
      const Eigen::Vector3d p(world.x[i], world.y[i], world.z[i]);
      if (!p.allFinite()) continue;
      if (cells.emplace(cell_key(p, ctx.request.config.model.registration_cell_m), static_cast<std::uint32_t>(model.size())).second) {
        model.x.push_back(world.x[i]);
        model.y.push_back(world.y[i]);
        model.z.push_back(world.z[i]);
      }
    }
  }

  PointCloud model_near(const Eigen::Vector3d& at, double radius) const {
    PointCloud out;
    const double r2 = radius * radius;
    for (std::size_t i = 0; i < model.size(); ++i) {
      const double dx = model.x[i] - at.x(), dy = model.y[i] - at.y();
      if (dx * dx + dy * dy > r2) continue;
      out.x.push_back(model.x[i]);
      out.y.push_back(model.y[i]);
      out.z.push_back(model.z[i]);
    }
    return out;
  }

  planning::NbvConfig nbv_config(const Point2& from, std::int64_t min_gain) const {
    const MissionConfig::Stage2& c = ctx.request.config.stage2;
    planning::NbvConfig cfg;
    cfg.min_range = ctx.request.scan.min_range;
    cfg.max_range = std::min(ctx.request.scan.max_range, c.nbv_range_m);
    cfg.scanner_height = ctx.robot_cfg.scanner_height;
    cfg.max_grazing = c.max_grazing_deg * M_PI / 180;
    if (c.field_of_view) {
      cfg.min_elevation = std::max(ctx.request.scan.v_min, -M_PI / 2);
      cfg.max_elevation = std::min(ctx.request.scan.v_max, M_PI / 2);
    }
    cfg.travel_weight = c.travel_weight;
    cfg.from = from;
    cfg.min_gain = min_gain;
    cfg.candidate_step = c.candidate_spacing_m;
    return cfg;
  }

  /// The decision's targets: the frontier, weighted by the facade prior when it is on.
  /// A target whose centre lies within facade_margin_m of a wall of the 2-D map (a
  /// building's, an obstacle's or the site's, not one found on the way) in the plane, and
  /// no higher than that feature's height (where the map gives one) and a voxel, counts
  /// 1; any other off_facade_weight. The map is approximate: the margin absorbs its error.
  planning::NbvTargets targets(const mapping::DenseVolume& volume) const {
    planning::NbvTargets out{mapping::frontier(volume), {}};
    const MissionConfig::Stage2& c = ctx.request.config.stage2;
    if (!c.facade_prior) return out;
    const double vs = volume.voxel_size;
    const auto far = static_cast<std::uint16_t>(std::lround(1000 * c.off_facade_weight));
    const double margin = c.facade_margin_m + 0.5 * vs;  // from the voxel's centre
    out.weights.assign(out.targets.size(), far);
    const auto& scene = *ctx.planning_scene;
    // Parallel over targets, each writing its own weight.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, out.targets.size(), 256), [&](const auto& range) {
      std::vector<std::uint32_t> near;
      for (std::size_t i = range.begin(); i != range.end(); ++i) {
        const Point2 p = ((out.targets[i].head<2>().cast<double>().array() + 0.5) * vs).matrix();
        scene.segments_near(p, margin, near);
        const double z = (out.targets[i].z() + 0.5) * vs;
        for (std::uint32_t k : near) {
          const planning::BlockingSegment& s = scene.segments()[k];
          const std::int32_t f = scene.edges()[s.edge].feature;
          if (f >= 0 && static_cast<std::size_t>(f) < ctx.map.features.size()) {
            const MapFeature& feature = ctx.map.features[static_cast<std::size_t>(f)];
            if (feature.id.rfind("found", 0) == 0) continue;  // put down on the way: not facade
            const std::optional<double> h = planning::mapped_height_at(feature, p);
            if (h && z > *h + vs) continue;
          }
          const Point2 ab = s.b - s.a;
          const double t = std::clamp((p - s.a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
          if ((p - (s.a + t * ab)).norm() <= margin) {
            out.weights[i] = 1000;
            break;
          }
        }
      }
    });
    return out;
  }

  /// The dense box the decision works on (`volume`; `seen`: the same box as observed,
  /// for the figure): the site's footprint, from the ground to the top of what has been
  /// seen. Voxels given up become occupied there: no longer
  /// targets, no new frontier next to them, and rays through them blocked as through
  /// the unseen voxels they were (the tallies of other targets do not change).
  /// The open-air prior reads the site's map as given, not the robot's: an obstacle the
  /// robot put down has no height, so its footprint would stand as an unseen column up
  /// to the volume's top, frontier no scan resolves; and a resumed mission replays its
  /// scans with every obstacle found on the robot's map, so what was given up would
  /// depend on when the mission was stopped.
  Decision decision_volumes() const {
    const auto& scene = *ctx.planning_scene;
    const double vs = voxels.voxel_size();
    Decision d;
    const int layer = d.layer = static_cast<int>(std::floor(ctx.robot_cfg.scanner_height / vs));
    mapping::Index3 lo(static_cast<int>(std::floor(scene.site_min().x() / vs)),
                       static_cast<int>(std::floor(scene.site_min().y() / vs)), 0);
    mapping::Index3 hi(static_cast<int>(std::floor(scene.site_max().x() / vs)),
                       static_cast<int>(std::floor(scene.site_max().y() / vs)), layer + 1);
    mapping::Index3 bmin, bmax;
    if (voxels.bounds(bmin, bmax)) {
      lo.z() = std::min(bmin.z(), 0);
      hi.z() = std::max(bmax.z(), layer + 1);
    }
    if (ctx.request.config.stage2.map_prior)  // up to the tallest mapped building's top
      for (const MapFeature& f : ctx.map.features)
        if (f.height) hi.z() = std::max(hi.z(), static_cast<int>(std::ceil(*f.height / vs)) + 2);
    d.seen = voxels.to_dense(lo, hi);
    d.volume = d.seen;
    if (ctx.request.config.stage2.map_prior) {
      const double v_max = ctx.request.config.stage2.field_of_view ? ctx.request.scan.v_max : M_PI / 2;
      map_prior.apply(d.volume, positions, v_max, ctx.request.scan.max_range);
    }
    mark_given_up(d.volume);
    return d;
  }

  /// The given-up voxels, still unseen in `volume`, become occupied there.
  void mark_given_up(mapping::DenseVolume& volume) const {
    given_up.for_each([&](const mapping::Index3& ijk, mapping::VoxelState) {
      if (volume.contains(ijk) && volume.at(ijk) == mapping::VoxelState::unseen) volume.set(ijk, mapping::VoxelState::occupied);
    });
  }

  /// After a stage-2 scan from `scanner`: the frontier voxels it had in clear sight
  /// within range and left unresolved are given up (see `given_up`).
  void give_up_unresolved(const Eigen::Vector3d& scanner) {
    next_decision = decision_volumes();
    mapping::DenseVolume& volume = next_decision->volume;
    const planning::NbvConfig cfg = nbv_config(scanner.head<2>(), 0);
    const double cos_grazing = std::cos(cfg.max_grazing);
    for (const mapping::Index3& t : mapping::frontier(volume)) {
      const Eigen::Vector3d c = (t.cast<double>().array() + 0.5).matrix() * volume.voxel_size;
      const double d = (c - scanner).norm();
      if (d < cfg.min_range || d > cfg.max_range) continue;
      // Out of the scanner's vertical field of view it was not in sight at all.
      const double elevation = std::atan2(c.z() - scanner.z(), (c - scanner).head<2>().norm());
      if (elevation < ctx.request.scan.v_min || elevation > ctx.request.scan.v_max) continue;
      // Seen too flat, a surface returns nothing from here but may from elsewhere.
      const Eigen::Vector3d n = planning::target_normal(volume, t);
      if (!n.isZero() && n.dot(scanner - c) < cos_grazing * d) continue;
      // The line of sight leaves through the open face the tally would use.
      const int face = planning::open_face_towards(planning::open_faces(volume, t), scanner - c);
      if (face < 0) continue;
      if (clear_line(volume, t + planning::face_offset(face), scanner)) given_up.set(t, mapping::VoxelState::occupied);
    }
    // As decision_volumes() would now build it; set after the loop, which reads the
    // volume as it was.
    mark_given_up(volume);
  }

  /// The (x, y) voxel columns within facade_margin_m of a wall of a building or obstacle
  /// of the site's map, as the site gives it (not the robot's found obstacles): where
  /// the seen facade is counted. Built on first use.
  std::optional<std::vector<std::pair<int, int>>> wall_columns;

  /// Seen-occupied voxels above the ground's layer in the wall columns: the seen facade
  /// as the robot knows it (the stall rule's measure). All occupied voxels would count
  /// the ground, which the scanner returns to 29 m: every view far from the last adds
  /// some, so a stage 2 that no longer finds facade (Oulu) never stalled.
  std::int64_t seen_facade() {
    const double vs = voxels.voxel_size();
    if (!wall_columns) {
      const double margin = ctx.request.config.stage2.facade_margin_m + 0.5 * vs;
      std::set<std::pair<int, int>> cells;
      auto add_ring = [&](const Ring2& ring) {
        if (ring.empty()) return;
        Point2 rlo = ring.front(), rhi = rlo;
        for (const Point2& p : ring) {
          rlo = rlo.cwiseMin(p);
          rhi = rhi.cwiseMax(p);
        }
        for (int y = static_cast<int>(std::floor((rlo.y() - margin) / vs)); y * vs <= rhi.y() + margin; ++y)
          for (int x = static_cast<int>(std::floor((rlo.x() - margin) / vs)); x * vs <= rhi.x() + margin; ++x)
            if (ring_distance(ring, Point2((x + 0.5) * vs, (y + 0.5) * vs)) <= margin) cells.emplace(x, y);
      };
      for (const MapFeature* f : ctx.site.map.obstacles()) {
        add_ring(f->polygon.outer);
        for (const Ring2& hole : f->polygon.holes) add_ring(hole);
      }
      wall_columns.emplace(cells.begin(), cells.end());
    }
    mapping::Index3 lo, hi;
    if (!voxels.bounds(lo, hi)) return 0;
    std::int64_t n = 0;
    for (const auto& [x, y] : *wall_columns) {
      if (x < lo.x() || x > hi.x() || y < lo.y() || y > hi.y()) continue;
      for (int z = std::max(1, lo.z()); z <= hi.z(); ++z) n += voxels.get({x, y, z}) == mapping::VoxelState::occupied;
    }
    return n;
  }

  /// Integrates scan points (scanner frame) at `pose` into every model.
  double integrate(const PointCloud& cloud, const Pose& pose, bool into_registration_model) {
    next_decision.reset();
    const PointCloud world = transformed(cloud, pose);
    mapping::integrate_scan(voxels, world, pose.translation(), {.max_range = ctx.request.scan.max_range});
    coverage.add(world);
    if (into_registration_model) add_to_model(world);
    positions.push_back(pose.translation());
    return coverage.covered_fraction();
  }
};

ModelBuilder::ModelBuilder(Context& ctx) : impl_(std::make_unique<Impl>(ctx)) {
  // A resumed mission: the scans processed before the stop, in store order, with the
  // poses they were given then (their truth comes back with the simulator's state).
  // Matched by time: the simulator also records the looks at obstacles (not stored).
  const std::vector<hw::ScanTruth> none;
  const auto& truth = ctx.sim ? ctx.sim->scan_truth() : none;
  for (const ScanInfo& info : ctx.store->scans()) {
    for (const auto& t : truth)
      if (std::abs(t.time - info.meta.acquired_at) < 1e-6) impl_->truth[info.id] = t.T_world_scan;
    const auto& pending = ctx.state.pending_registration;
    if (std::find(pending.begin(), pending.end(), info.id) != pending.end()) continue;
    const bool registered = info.registration.status == RegistrationStatus::registered;
    const Pose pose = registered && info.T_world_scan_registered ? *info.T_world_scan_registered
                                                                 : info.meta.T_world_scan;
    impl_->integrate(ctx.store->read_scan(info.id), pose, true);
    if (is_stage2(info)) impl_->give_up_unresolved(pose.translation());
  }
}

ModelBuilder::~ModelBuilder() = default;

void ModelBuilder::record_truth(std::int64_t id, const Pose& T_world_scan) { impl_->truth[id] = T_world_scan; }

std::optional<Pose> ModelBuilder::truth(std::int64_t id) const {
  const auto it = impl_->truth.find(id);
  return it == impl_->truth.end() ? std::nullopt : std::optional<Pose>(it->second);
}

std::vector<double> ModelBuilder::rebuild(const std::vector<std::int64_t>& ids,
                                          const std::vector<const PointCloud*>& clouds,
                                          const std::vector<Pose>& poses) {
  Impl& m = *impl_;
  hw::FacadeCoverage at_truth(*m.ctx.scene);
  for (std::size_t i = 0; i < clouds.size() && i < ids.size(); ++i)
    if (const auto t = truth(ids[i])) at_truth.add(*clouds[i], *t);
  m.coverage_at_truth = at_truth.covered_fraction();
  m.voxels = mapping::VoxelGrid(m.voxels.voxel_size());
  m.next_decision.reset();
  m.coverage.reset();
  m.model = PointCloud{};
  m.cells.clear();
  m.positions.clear();
  std::vector<double> after;
  for (std::size_t i = 0; i < clouds.size() && i < poses.size(); ++i) after.push_back(m.integrate(*clouds[i], poses[i], true));
  return after;
}

ScanOutcome ModelBuilder::process(std::int64_t id) {
  Impl& m = *impl_;
  ScanStore& store = *m.ctx.store;
  const ScanInfo info = store.scan(id);
  const PointCloud cloud = store.read_scan(id);
  ScanOutcome out;
  out.scan_id = id;
  out.initial = info.meta.T_world_scan;
  out.truth = m.truth.count(id) ? m.truth.at(id) : info.meta.T_world_scan;
  RegistrationQuality& q = out.quality;
  if (m.model.size() == 0) {
    // The first scan defines the model: its fused pose is taken as it is.
    q.status = RegistrationStatus::registered;
    q.note = "first scan: the model's anchor (fused pose)";
    out.registered = info.meta.T_world_scan;
    out.covariance = info.meta.covariance.value_or(PoseCovariance::Identity());
  } else {
    const PointCloud target = m.model_near(info.meta.T_world_scan.translation(), target_radius(cloud, m.ctx.request.scan.max_range));
    registration::IcpResult r;
    if (target.size() >= 100) {
      r = registration::align(target, cloud, info.meta.T_world_scan, {});
    } else {
      r.message = "no model within range";
    }
    q.iterations = r.iterations;
    q.rmse = r.rmse;
    q.inlier_fraction = r.inlier_fraction;
    q.note = r.message;
    const PoseCovariance prior_cov = info.meta.covariance.value_or(PoseCovariance::Identity());
    const FusedPose f = r.converged ? fuse_with_prior(info.meta.T_world_scan, prior_cov,
                                                      r.T_target_source, r.information)
                                    : FusedPose{};
    if (f.accepted) {
      q.status = RegistrationStatus::registered;
      out.registered = f.T_world_scan;
      out.covariance = f.covariance;
      q.note += "; " + f.note;
    } else {
      // The fused pose is kept and the scan flagged: failed, or disagreeing with it.
      q.status = RegistrationStatus::failed;
      if (r.converged) q.note = "rejected: " + f.note;
    }
  }
  store.set_registration(id, out.registered, q);
  const Pose final_pose = out.registered.value_or(info.meta.T_world_scan);
  // Scans that did not register join the model at their fused pose all the same: it is
  // the best pose there is for them, and later scans need the overlap.
  out.coverage_after = m.integrate(cloud, final_pose, true);
  if (const auto& o = m.ctx.request.observer) observe_scan(*o, id, final_pose, cloud, m.voxels);
  out.surface_after = m.seen_facade();
  if (is_stage2(info)) m.give_up_unresolved(final_pose.translation());
  return out;
}

NbvChoice ModelBuilder::next_best_view(const Point2& from, int step) {
  Impl& m = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  const planning::NbvConfig cfg = m.nbv_config(from, min_gain());
  Impl::Decision decision = m.next_decision ? std::move(*m.next_decision) : m.decision_volumes();
  m.next_decision.reset();
  const int layer = decision.layer;
  const mapping::DenseVolume& volume = decision.volume;
  const double vs = volume.voxel_size;
  std::vector<mapping::Index3> candidates =
      planning::nbv_candidates(*m.ctx.planning_scene, volume, layer, cfg.candidate_cells(vs));
  // Views already given up in either stage (unreachable, blocked, scanner failures) are
  // not proposed again: a skipped stage-1 view is re-planned once, from the voxel model.
  std::vector<Point2> skipped;
  for (const auto& v : m.ctx.state.views)
    if (v.status == "skipped") skipped.push_back(v.target);
  if (!skipped.empty())
    std::erase_if(candidates, [&](const mapping::Index3& c) {
      const Point2 p = ((c.head<2>().cast<double>().array() + 0.5) * vs).matrix();
      return std::any_of(skipped.begin(), skipped.end(), [&](const Point2& q) { return (q - p).norm() < 1.5; });
    });
  NbvChoice out;
  const planning::NbvTargets goal = m.targets(volume);
  const auto t_tally = std::chrono::steady_clock::now();
  out.nbv = planning::next_best_view(volume, goal, candidates, cfg, {}, false, [&] { return m.ctx.cancelled(); });
  out.tally_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_tally).count();
  char name[32];
  std::snprintf(name, sizeof name, "nbv/step-%02d.png", step);
  std::optional<Eigen::Vector3d> chosen;
  if (out.nbv.found && !out.nbv.done) chosen = out.nbv.best_position;
  const mapping::DenseVolume& seen = decision.seen;  // the figure: as observed
  mapping::write_png((std::filesystem::path(m.ctx.paths.out) / name).string(),
                     planning::nbv_figure(seen, layer, &m.ctx.map, m.positions, chosen));
  out.figure = name;
  if (const auto& o = m.ctx.request.observer) {
    std::vector<Eigen::Vector3d> where;
    for (const mapping::Index3& c : candidates) where.push_back((c.cast<double>().array() + 0.5) * vs);
    o->next_best_view(where, out.nbv.tally.count, out.nbv.scores, chosen);
  }
  out.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

double ModelBuilder::coverage() const { return impl_->coverage.covered_fraction(); }
std::optional<double> ModelBuilder::coverage_at_truth() const { return impl_->coverage_at_truth; }
const PointCloud& ModelBuilder::merged_cloud() const { return impl_->model; }
const hw::FacadeCoverage& ModelBuilder::facade_coverage() const { return impl_->coverage; }
mapping::VoxelGrid& ModelBuilder::voxels() { return impl_->voxels; }
const std::vector<Eigen::Vector3d>& ModelBuilder::scan_positions() const { return impl_->positions; }
std::int64_t ModelBuilder::min_gain() const {
  const double vs = impl_->voxels.voxel_size();
  return std::max<std::int64_t>(1, std::lround(impl_->ctx.request.config.stage2.min_gain_m2 / (vs * vs)));
}

}  // namespace vantage::jobs::mission
