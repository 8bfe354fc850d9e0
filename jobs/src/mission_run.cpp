// The mission's loop: stage 1 over the tour, stage 2 over next-best views, then the
// deliverables. Each step is a graph on the engine; the robot's part runs as `device`
// jobs, registration and integration as `cpu` jobs, overlapping the drive in stage 1.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "mission_context.hpp"
#include "mission_deliver.hpp"
#include "mission_link.hpp"
#include "mission_localize.hpp"
#include "mission_model.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/storage/store_lock.hpp"

namespace vantage::jobs::mission {

namespace {

/// Runs `graph`; a failure is rethrown, and so is a cancellation (a Cancelled Error): a
/// step whose graph was cut short is abandoned before it writes the checkpoint, and
/// run_mission stops there, so a resume redoes the whole step from the last checkpoint.
void run_graph(Context& ctx, JobGraph& graph) {
  RunOptions o;
  o.cancel = ctx.options.cancel;
  ctx.engine.run(graph, o).rethrow_if_failed();
}

/// Applies what processing the scans gave: the view records, the registration as a pose
/// measurement of the filter.
void apply_outcomes(Context& ctx, const std::vector<ScanOutcome>& outcomes) {
  for (const ScanOutcome& o : outcomes) {
    auto& pending = ctx.state.pending_registration;
    pending.erase(std::remove(pending.begin(), pending.end(), o.scan_id), pending.end());
    ViewRecord* v = view_of_scan(ctx.state, o.scan_id);
    if (!v) continue;
    v->registration = {{"status", to_string(o.quality.status)}, {"rmse", o.quality.rmse},
                       {"inlier_fraction", o.quality.inlier_fraction}, {"note", o.quality.note}};
    v->pose_error_initial = pose_error_json(o.truth, o.initial);
    v->pose_error = o.registered ? pose_error_json(o.truth, *o.registered) : nlohmann::json(nullptr);
    v->coverage_after = o.coverage_after;
    v->surface_after = o.surface_after;
    if (o.registered) {
      if (!ctx.localizer->add_registration(o.scan_id, *o.registered, o.covariance))
        ctx.state.count_fault("registration_gated");
    } else {
      ctx.state.count_fault("registration_failed");
    }
  }
}

/// The step's graph: process the pending scans [cpu] while `robot_part` runs [device].
void step_graph(Context& ctx, const std::string& robot_job, const std::function<void()>& robot_part) {
  std::vector<ScanOutcome> outcomes;
  const std::vector<std::int64_t> pending = ctx.state.pending_registration;
  JobGraph g;
  if (!pending.empty())
    g.add("register and integrate", ResourceClass::cpu, {}, [&](JobContext& job) {
      job.set_total(pending.size());
      for (std::int64_t id : pending) {
        outcomes.push_back(ctx.model->process(id));
        job.add_done(1);
      }
    });
  if (robot_part) g.add(robot_job, ResourceClass::device, {}, [&](JobContext&) { robot_part(); });
  if (g.size() > 0) run_graph(ctx, g);
  apply_outcomes(ctx, outcomes);
}

void device_job(Context& ctx, const std::string& name, const std::function<void()>& fn) {
  JobGraph g;
  g.add(name, ResourceClass::device, {}, [&](JobContext&) { fn(); });
  run_graph(ctx, g);
}

void skip(Context& ctx, ViewRecord& v, const std::string& why) {
  v.status = "skipped";
  v.skip_reason = why;
  ctx.state.count_fault("views_skipped");
  ctx.state.views.push_back(v);
  ScanStore::Transaction tx(*ctx.store);
  save_checkpoint(ctx);
  tx.commit();
}

int stage_views(const MissionState& s, int stage) {
  int n = 0;
  for (const auto& v : s.views) n += v.stage == stage && v.index >= 0;
  return n;
}

/// Stage 1: the tour. Returns false when stopped by a cancellation.
bool run_stage1(Context& ctx) {
  auto& s = ctx.state;
  while (s.next_tour < s.tour.size()) {
    const auto t0 = std::chrono::steady_clock::now();
    if (ctx.cancelled()) return false;
    if (const std::string b = ctx.budget_spent(); !b.empty()) {
      s.stop_reason = b;
      break;
    }
    ViewRecord v;
    v.stage = 1;
    v.index = stage_views(s, 1);
    v.target = s.tour[s.next_tour];
    bool reached = false;
    std::string why;
    step_graph(ctx, "drive to view " + std::to_string(v.index + 1),
               [&] { reached = drive_to(ctx, v.target, v, why); });
    ++s.next_tour;
    if (!reached) {
      skip(ctx, v, why);
    } else {
      device_job(ctx, "scan view " + std::to_string(v.index + 1), [&] {
        if (scan_and_store(ctx, v))
          if (const auto truth = ctx.true_scan_pose()) ctx.model->record_truth(v.scan_id, *truth);
      });
    }
    s.add_time("stage1", seconds_since(t0));
  }
  const auto t0 = std::chrono::steady_clock::now();
  step_graph(ctx, "", {});
  s.stage1_coverage = ctx.model->coverage();
  if (s.stop_reason.empty() && ctx.request.method != "vantage")
    s.stop_reason = "method " + ctx.request.method + ": no stage 2";
  s.phase = s.stop_reason.empty() ? "stage2" : "model";
  s.add_time("stage1", seconds_since(t0));
  save_checkpoint(ctx);
  return true;
}

/// A stage 2 that makes no progress: views in a row not scanned, or scans that grow the
/// model's seen facade by next to nothing (issue 14, item 5). What the robot knows, not
/// the simulator's truth: the occupied voxels of its own model near the map's walls. The stop reason, else
/// empty. Needs every stage-2 scan processed (surface_after set), as at the top of the loop.
std::string stage2_stalled(const Context& ctx) {
  const MissionState& s = ctx.state;
  const MissionConfig::Stage2& c = ctx.request.config.stage2;
  int unscanned = 0;
  std::size_t stage2_scans = 0;
  std::vector<std::int64_t> after;  // seen facade after each scan of both stages, in order
  for (const auto& v : s.views) {
    if (v.index < 0 || is_link_view(v)) continue;  // a link view is not for the facade
    if (v.stage == 2) unscanned = v.status == "scanned" ? 0 : unscanned + 1;
    if (v.status != "scanned" || v.surface_after < 0) continue;
    after.push_back(v.surface_after);
    stage2_scans += v.stage == 2;
  }
  if (unscanned >= c.max_unscanned_in_row)
    return std::to_string(unscanned) + " views in a row not scanned (unreachable, blocked or scanner failures)";
  const auto n = static_cast<std::size_t>(c.stall_views);
  if (n > 0 && stage2_scans >= n && after.size() > n) {
    const std::int64_t before = after[after.size() - n - 1];
    const double gain = static_cast<double>(after.back() - before) / static_cast<double>(std::max<std::int64_t>(1, before));
    if (gain < c.stall_gain) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "the last %zu views grew the seen facade by %.2f %% (< %.2f %%)", n, 100 * gain,
                    100 * c.stall_gain);
      return buf;
    }
  }
  return {};
}

/// Stage 2: next-best views until the gain is too small, the stage stalls or a budget is
/// spent.
bool run_stage2(Context& ctx) {
  auto& s = ctx.state;
  while (true) {
    const auto t0 = std::chrono::steady_clock::now();
    if (ctx.cancelled()) return false;
    if (const std::string b = ctx.budget_spent(); !b.empty()) {
      s.stop_reason = b;
      break;
    }
    step_graph(ctx, "", {});
    ViewRecord v;
    v.stage = 2;
    v.index = stage_views(s, 2);
    const MissionConfig::Stage2& c = ctx.request.config.stage2;
    if (const auto link = c.link_views ? next_link_view(ctx) : std::nullopt) {
      v.target = link->target;
      v.link = link->json();
    } else {
      if (const std::string stall = stage2_stalled(ctx); !stall.empty()) {
        s.stop_reason = stall;
        s.add_time("stage2", seconds_since(t0));
        break;
      }
      const auto est = ctx.localizer->estimate();
      NbvChoice choice;
      {
        JobGraph g;
        g.add("next-best view " + std::to_string(v.index + 1), ResourceClass::cpu, {},
              [&](JobContext&) { choice = ctx.model->next_best_view(Point2(est.x, est.y), v.index + 1); });
        run_graph(ctx, g);
      }
      const auto& nbv = choice.nbv;
      if (!nbv.found || nbv.done) {
        s.stop_reason = nbv.found ? "best gain " + std::to_string(nbv.gain) + " < min gain " +
                                        std::to_string(ctx.model->min_gain())
                                  : "no reachable candidate position left";
        s.add_time("stage2", seconds_since(t0));
        break;
      }
      v.target = nbv.best_position.head<2>();
      v.nbv = {{"gain", nbv.gain}, {"score", nbv.score}, {"frontier", nbv.frontier},
               {"candidates", nbv.candidates}, {"figure", choice.figure}, {"time_s", choice.time_s},
               {"tally_time_s", choice.tally_s}};
    }
    bool reached = false;
    std::string why;
    device_job(ctx, "drive to view " + std::to_string(v.index + 1),
               [&] { reached = drive_to(ctx, v.target, v, why); });
    if (!reached) {
      skip(ctx, v, why);
    } else {
      device_job(ctx, "scan view " + std::to_string(v.index + 1), [&] {
        if (scan_and_store(ctx, v))
          if (const auto truth = ctx.true_scan_pose()) ctx.model->record_truth(v.scan_id, *truth);
      });
    }
    s.add_time("stage2", seconds_since(t0));
  }
  const auto t0 = std::chrono::steady_clock::now();
  step_graph(ctx, "", {});
  s.phase = "model";
  s.add_time("stage2", seconds_since(t0));
  save_checkpoint(ctx);
  return true;
}

}  // namespace

}  // namespace vantage::jobs::mission

namespace vantage::jobs {

hw::ScanSettings MissionRequest::mission_scan_settings() {
  hw::ScanSettings s;
  s.max_range = 80;
  return s;
}

void MissionRequest::validate() const {
  if (site.empty()) throw bad_input("mission: the site is missing");
  if (out_dir.empty()) throw bad_input("mission: the output folder (-o) is missing");
  if (max_views < 0) throw bad_input("mission: --max-views must be >= 0");
  if (!(max_distance >= 0) || !std::isfinite(max_distance)) throw bad_input("mission: --max-distance must be >= 0 metres");
  if (!(time_limit >= 0) || !std::isfinite(time_limit)) throw bad_input("mission: --time-limit must be >= 0 seconds");
  if (!(voxel_size >= 0.05 && voxel_size <= 10)) throw bad_input("mission: --voxel must be in 0.05..10 metres");
  if (scan_attempts < 1) throw bad_input("mission: scan_attempts must be >= 1");
  config.validate();
  if (samples < 10) throw bad_input("mission: --samples must be >= 10");
  if (!(speed > 0)) throw bad_input("mission: speed must be > 0 m/s");
  if (method != "vantage" && method != "stage1" && method != "seed")
    throw bad_input("mission: --method must be vantage, stage1 or seed, got '" + method + "'");
  scan.validate();
}

MissionResult run_mission(Engine& engine, const MissionRequest& request, const RunOptions& options) {
  using namespace mission;
  request.validate();
  // A resume takes the store's writer lock before any work, so that a second writer
  // fails at once; declared before the context, it outlives the context's store.
  std::optional<StoreWriterLock> lock;
  if (request.resume && std::filesystem::exists(Paths(request.out_dir).store)) lock.emplace(Paths(request.out_dir).store);
  Context ctx(request, engine, options);
  set_up(ctx);
  bool running = true;
  try {
    if (ctx.state.phase == "stage1") running = run_stage1(ctx);
    if (running && ctx.state.phase == "stage2") running = run_stage2(ctx);
    if (running && ctx.state.phase == "model") {
      deliver(ctx);
    } else if (running && ctx.state.phase == "done") {
      write_summary_and_report(ctx);  // --resume of a finished mission: they may be missing
    }
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::Cancelled || !ctx.cancelled()) throw;
    running = false;  // stopped inside a step: the checkpoint before it stands
  }
  MissionResult r;
  r.finished = running && ctx.state.phase == "done";
  r.stop_reason = running ? ctx.state.stop_reason : "stopped on request; continue with --resume";
  r.stage1_views = stage_views(ctx.state, 1);
  r.stage2_views = stage_views(ctx.state, 2);
  r.distance_m = ctx.state.distance_m;
  r.surface_coverage = ctx.model->coverage();
  r.summary_json = summary_json(ctx).dump(2);
  return r;
}

}  // namespace vantage::jobs
