#include "vantage/planning/view_planner.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "vantage/engine/error.hpp"

namespace vantage::planning {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

void require(bool ok, const char* field, const std::string& value, const char* rule) {
  if (!ok) throw bad_input(std::string(field) + " = " + value + " is out of range: " + rule);
}

// Uniform in free space by rejection from the site's bounding box (seed section 4.1),
// one generator in sequence: the same samples at any thread count.
std::vector<Point2> uniform_samples(const PlanningScene& scene, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(scene.site_min().x(), scene.site_max().x());
  std::uniform_real_distribution<double> uy(scene.site_min().y(), scene.site_max().y());
  std::vector<Point2> out;
  out.reserve(n);
  const std::size_t max_attempts = 10000 + 200 * n;
  for (std::size_t attempt = 0; attempt < max_attempts && out.size() < n; ++attempt) {
    const Point2 p(ux(rng), uy(rng));
    if (scene.is_free(p)) out.push_back(p);
  }
  return out;
}

void evaluate(const PlanningScene& scene, const InitialViewConfig& config,
              std::vector<Candidate>& cands, std::size_t first, const PlanHooks& hooks) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(first, cands.size(), 16),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      if (hooks.stop()) return;
                      for (std::size_t i = r.begin(); i != r.end(); ++i) {
                        cands[i].pieces = scanned_boundary(scene, cands[i].position, config.scanner,
                                                           config.search);
                        cands[i].visible_length = total_length(cands[i].pieces);
                      }
                      hooks.done(r.size());
                    });
  hooks.throw_if_cancelled();
}

// Boundary not in `covered` nor in `excluded`, as pieces.
std::vector<EdgePiece> remaining(const PlanningScene& scene,
                                 const std::vector<IntervalSet>& covered,
                                 const std::vector<EdgePiece>& excluded) {
  std::vector<IntervalSet> sets = covered;
  for (const EdgePiece& p : excluded) sets[p.edge].add(p.lo, p.hi);
  std::vector<EdgePiece> out;
  for (std::uint32_t e = 0; e < scene.edges().size(); ++e)
    sets[e].gaps(e, 0, scene.edges()[e].length, out);
  return out;
}

}  // namespace

void PlanHooks::throw_if_cancelled() const {
  if (stop()) throw Error(ErrorKind::Cancelled, "initial view planning cancelled");
}

void InitialViewConfig::validate() const {
  require(samples >= 1 && samples <= 10'000'000, "samples", std::to_string(samples),
          "must be in [1, 10000000]");
  scanner.validate();
  require(std::isfinite(robot_radius) && robot_radius >= 0, "robot_radius",
          std::to_string(robot_radius), "must be a finite distance >= 0 m");
  require(std::isfinite(overlap) && overlap >= 0, "overlap", std::to_string(overlap),
          "must be a finite length >= 0 m");
  require(overlap_weight >= 0 && overlap_weight <= 1, "overlap_weight",
          std::to_string(overlap_weight), "must be in [0, 1]");
  require(std::isfinite(min_gain) && min_gain >= 0, "min_gain", std::to_string(min_gain),
          "must be a finite length >= 0 m");
  require(targeted_rounds >= 0 && targeted_rounds <= 100, "targeted_rounds",
          std::to_string(targeted_rounds), "must be in [0, 100]");
  targeted.validate();
  require(smallest.max_swaps <= 100'000'000, "smallest.max_swaps", std::to_string(smallest.max_swaps),
          "must be at most 100000000");
}

std::string InitialViewResult::brief_report() const {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "%zu views, coverage %.2f%% of %.1f m boundary (reachable %.2f%%, %.2f m "
                "unreachable), %zu candidates (%zu targeted), %.3f s",
                views.size(), 100 * coverage, boundary_length, 100 * reachable_coverage,
                unreachable_length, candidates, targeted_candidates, time_s);
  std::string out = buf;
  if (smallest.views_before > 0) out += "; smallest cover: " + smallest.note;
  return out;
}

InitialViewResult plan_initial_views(const SiteMap& map, const InitialViewConfig& config,
                                     const PlanHooks& hooks) {
  config.validate();
  const PlanningScene scene(map, config.robot_radius, config.scanner.max_range);
  return plan_initial_views(scene, config, hooks);
}

InitialViewResult plan_initial_views(const PlanningScene& scene, const InitialViewConfig& config,
                                     const PlanHooks& hooks) {
  const auto t_start = Clock::now();
  config.validate();
  if (scene.robot_radius() != config.robot_radius)
    throw bad_input("robot_radius = " + std::to_string(config.robot_radius) +
                    " m differs from the planning scene's " +
                    std::to_string(scene.robot_radius()) + " m");
  InitialViewResult res;
  res.boundary = scene.edges();
  res.boundary_length = scene.boundary_length();
  const std::size_t n_edges = scene.edges().size();

  auto t = Clock::now();
  std::vector<Candidate> cands;
  for (const Point2& p : uniform_samples(scene, config.samples, config.seed))
    cands.push_back(Candidate{p, {}, 0, false});
  if (cands.empty())
    throw bad_input(
        "no free space: the site minus obstacles and keep-outs, shrunk by "
        "robot_radius = " +
        std::to_string(config.robot_radius) + " m, is empty");
  res.random_candidates = cands.size();
  hooks.total(cands.size());
  evaluate(scene, config, cands, 0, hooks);
  res.visibility_time_s = seconds_since(t);

  const CoverOptions cover{config.min_gain, config.overlap, config.overlap_weight};
  t = Clock::now();
  std::vector<CoverStep> steps = greedy_cover(cands, n_edges, cover);
  res.cover_time_s += seconds_since(t);

  // Targeted rounds: aim new candidates at what is left, then cover again from scratch.
  std::vector<EdgePiece> unreachable;
  const double min_target = std::max(1e-3, 0.5 * config.min_gain);
  for (int round = 1; round <= config.targeted_rounds; ++round) {
    t = Clock::now();
    std::vector<EdgePiece> uncovered;
    for (const EdgePiece& p : remaining(scene, covered_sets(steps, n_edges), unreachable))
      if (p.length() > min_target) uncovered.push_back(p);
    if (uncovered.empty()) break;
    hooks.total(cands.size() + uncovered.size());
    TargetedBatch batch =
        targeted_candidates(scene, config.scanner, uncovered, config.targeted,
                            config.seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(round),
                            hooks, config.search);
    res.rounds = round;
    res.targets += batch.targets;
    unreachable.insert(unreachable.end(), batch.unreachable.begin(), batch.unreachable.end());
    normalize_pieces(unreachable);
    res.targeted_candidates += batch.candidates.size();
    for (Candidate& c : batch.candidates) cands.push_back(std::move(c));
    res.targeted_time_s += seconds_since(t);
    if (batch.candidates.empty()) break;
    t = Clock::now();
    steps = greedy_cover(cands, n_edges, cover);
    res.cover_time_s += seconds_since(t);
  }
  hooks.throw_if_cancelled();
  if (config.improve) {
    t = Clock::now();
    steps = prune_redundant(cands, steps, n_edges, cover);
    ReplacementSampler sampler;
    if (config.targeted.exchange_tries > 0)
      sampler = [&](const std::vector<EdgePiece>& must_see, std::uint64_t key) {
        return sample_covering(scene, config.scanner, must_see, config.targeted.exchange_tries,
                               config.seed ^ key, config.search);
      };
    steps = exchange_pairs(cands, steps, n_edges, cover, sampler, config.targeted.exchange_pairs);
    steps = prune_redundant(cands, steps, n_edges, cover);
    res.cover_time_s += seconds_since(t);
  }
  if (config.smallest_cover && config.overlap == 0) {
    hooks.throw_if_cancelled();
    t = Clock::now();
    SmallestCoverOptions smallest = config.smallest;
    smallest.seed ^= config.seed;
    steps = smallest_cover(cands, steps, n_edges, smallest, &res.smallest);
    res.cover_time_s += seconds_since(t);
  }
  res.candidates = cands.size();

  const std::vector<IntervalSet> covered = covered_sets(steps, n_edges);
  for (const CoverStep& s : steps) {
    const Candidate& c = cands[s.candidate];
    res.views.push_back(PlannedView{c.position, s.new_length, c.visible_length, s.overlap_length,
                                    c.targeted, s.newly_covered});
    res.covered_length += s.new_length;
  }
  for (const EdgePiece& p : unreachable) covered[p.edge].gaps(p.edge, p.lo, p.hi, res.unreachable);
  res.unreachable_length = total_length(res.unreachable);
  res.uncovered = remaining(scene, covered, res.unreachable);
  res.coverage = res.boundary_length > 0 ? res.covered_length / res.boundary_length : 1.0;
  const double reachable = res.boundary_length - res.unreachable_length;
  res.reachable_coverage = reachable > 0 ? std::min(1.0, res.covered_length / reachable) : 1.0;
  res.time_s = seconds_since(t_start);
  res.success = true;
  return res;
}

}  // namespace vantage::planning
