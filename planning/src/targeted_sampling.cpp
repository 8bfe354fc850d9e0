#include "vantage/planning/targeted_sampling.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include "vantage/engine/error.hpp"
#include "vantage/planning/visibility.hpp"

namespace vantage::planning {

namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

struct PieceResult {
  std::vector<Candidate> candidates;
  std::vector<EdgePiece> unreachable;
  std::size_t targets = 0;
};

// One position in M's imaging region (on `edge`): a direction in the grazing cone
// around the wall's normal, then a distance between the minimum range and the first
// obstacle that way, log-uniform; none when that interval is empty or the field of view
// would not point at M. The robot's fit (free space) is the caller's test.
std::optional<Point2> draw_in_region(const PlanningScene& scene, const ScannerModel& model,
                                     const BoundaryEdge& edge, const Point2& m,
                                     const VisibilityFan& fan, std::mt19937_64& rng) {
  const double cone = std::min(model.max_grazing, std::numbers::pi / 2 - 1e-6);
  const double r_min = std::max({model.min_range, scene.robot_radius(), 0.01});
  std::uniform_real_distribution<double> angle(-cone, cone), unit(0.0, 1.0);
  const double a = angle(rng), u = unit(rng);
  const Point2 dir = std::cos(a) * edge.normal + std::sin(a) * edge.dir;
  const double reach = std::min(model.max_range, ray_distance(scene, fan, dir));
  if (!(reach > r_min)) return std::nullopt;
  const Point2 pos = m + r_min * std::pow(reach / r_min, u) * dir;
  if (model.fov < 2 * std::numbers::pi) {
    const Point2 look = m - pos;
    const double off =
        std::remainder(std::atan2(look.y(), look.x()) - model.heading, 2 * std::numbers::pi);
    if (std::abs(off) > model.fov / 2) return std::nullopt;
  }
  return pos;
}

// Up to `keep` valid positions that image M, from `tries` draws.
std::vector<Point2> sample_region(const PlanningScene& scene, const ScannerModel& model,
                                  const BoundaryEdge& edge, const Point2& m,
                                  const VisibilityFan& fan, int tries, int keep,
                                  std::mt19937_64& rng) {
  std::vector<Point2> found;
  for (int i = 0; i < tries && static_cast<int>(found.size()) < keep; ++i) {
    const std::optional<Point2> pos = draw_in_region(scene, model, edge, m, fan, rng);
    if (pos && scene.is_free(*pos)) found.push_back(*pos);
  }
  return found;
}

bool inside_window(const ScanWindow& w, const EdgePiece& p) {
  for (int i = 0; i < w.count; ++i)
    if (w.parts[i].lo <= p.lo + 1e-9 && w.parts[i].hi >= p.hi - 1e-9) return true;
  return false;
}

PieceResult target_piece(const PlanningScene& scene, const ScannerModel& model,
                         const EdgePiece& piece, const TargetedOptions& opt, std::uint64_t seed,
                         const PlanHooks& hooks, SegmentSearch search) {
  PieceResult out;
  std::mt19937_64 rng(seed);
  const BoundaryEdge& edge = scene.edges()[piece.edge];
  IntervalSet seen;  // what this piece's new candidates image on its edge
  const auto chunks =
      static_cast<std::size_t>(std::max(1.0, std::ceil(piece.length() / opt.chunk - 1e-9)));
  const double step = piece.length() / static_cast<double>(chunks);
  for (std::size_t c = 0; c < chunks && !hooks.stop(); ++c) {
    const double lo = piece.lo + step * static_cast<double>(c), hi = lo + step;
    const double mid = 0.5 * (lo + hi);
    if (seen.covered(mid - 1e-6, mid + 1e-6) > 0) continue;
    ++out.targets;
    const Point2 m = edge.a + mid * edge.dir;
    const VisibilityFan fan = visibility_fan(scene, m, model.max_range, search);
    std::vector<Point2> found = sample_region(scene, model, edge, m, fan, opt.tries, opt.keep, rng);
    if (found.empty())
      found = sample_region(scene, model, edge, m, fan, opt.dense_tries, opt.keep, rng);
    if (found.empty()) {
      out.unreachable.push_back({piece.edge, lo, hi});
      continue;
    }
    for (const Point2& pos : found) {
      Candidate cand;
      cand.position = pos;
      cand.targeted = true;
      cand.pieces = scanned_boundary(scene, pos, model, search);
      cand.visible_length = total_length(cand.pieces);
      for (const EdgePiece& p : cand.pieces)
        if (p.edge == piece.edge) seen.add(p.lo, p.hi);
      out.candidates.push_back(std::move(cand));
    }
    hooks.done(found.size());
  }
  return out;
}

}  // namespace

std::optional<Candidate> sample_covering(const PlanningScene& scene, const ScannerModel& model,
                                         const std::vector<EdgePiece>& must_see, int tries,
                                         std::uint64_t seed, SegmentSearch search) {
  if (must_see.empty()) return std::nullopt;
  Point2 lo = Point2::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const EdgePiece& p : must_see) {
    const BoundaryEdge& e = scene.edges()[p.edge];
    for (const double s : {p.lo, p.hi}) {
      lo = lo.cwiseMin(e.a + s * e.dir);
      hi = hi.cwiseMax(e.a + s * e.dir);
    }
  }
  if ((hi - lo).norm() > 2 * model.max_range) return std::nullopt;  // out of any one's reach
  const EdgePiece& longest = *std::max_element(
      must_see.begin(), must_see.end(),
      [](const EdgePiece& a, const EdgePiece& b) { return a.length() < b.length(); });
  const BoundaryEdge& edge = scene.edges()[longest.edge];
  const Point2 m = edge.a + 0.5 * (longest.lo + longest.hi) * edge.dir;
  const VisibilityFan fan = visibility_fan(scene, m, model.max_range, search);
  std::mt19937_64 rng(splitmix64(seed));
  for (int t = 0; t < tries; ++t) {
    const std::optional<Point2> pos = draw_in_region(scene, model, edge, m, fan, rng);
    if (!pos) continue;
    const bool in_windows = std::all_of(must_see.begin(), must_see.end(), [&](const EdgePiece& p) {
      return inside_window(scan_window(*pos, scene.edges()[p.edge], model), p);
    });
    if (!in_windows) continue;
    const bool in_sight = std::all_of(must_see.begin(), must_see.end(), [&](const EdgePiece& p) {
      const BoundaryEdge& e = scene.edges()[p.edge];
      const double margin = std::min(1e-6, 0.25 * p.length());
      return scene.line_of_sight(*pos, e.a + (p.lo + margin) * e.dir) &&
             scene.line_of_sight(*pos, e.a + 0.5 * (p.lo + p.hi) * e.dir) &&
             scene.line_of_sight(*pos, e.a + (p.hi - margin) * e.dir);
    });
    if (!in_sight || !scene.is_free(*pos)) continue;
    Candidate c;
    c.position = *pos;
    c.targeted = true;
    c.pieces = scanned_boundary(scene, c.position, model, search);
    c.visible_length = total_length(c.pieces);
    if (std::all_of(must_see.begin(), must_see.end(),
                    [&](const EdgePiece& p) { return images(c, p); }))
      return c;
  }
  return std::nullopt;
}

void TargetedOptions::validate() const {
  auto fail = [](const char* field, const std::string& value, const char* rule) {
    throw bad_input(std::string("targeted.") + field + " = " + value + " is out of range: " + rule);
  };
  if (!(chunk > 0) || !std::isfinite(chunk)) fail("chunk", std::to_string(chunk), "must be > 0 m");
  if (tries < 1) fail("tries", std::to_string(tries), "must be >= 1");
  if (dense_tries < 1) fail("dense_tries", std::to_string(dense_tries), "must be >= 1");
  if (keep < 1) fail("keep", std::to_string(keep), "must be >= 1");
  if (exchange_tries < 0) fail("exchange_tries", std::to_string(exchange_tries), "must be >= 0");
}

TargetedBatch targeted_candidates(const PlanningScene& scene, const ScannerModel& model,
                                  const std::vector<EdgePiece>& uncovered,
                                  const TargetedOptions& options, std::uint64_t seed,
                                  const PlanHooks& hooks, SegmentSearch search) {
  std::vector<PieceResult> results(uncovered.size());
  tbb::parallel_for(std::size_t{0}, uncovered.size(), [&](std::size_t i) {
    if (hooks.stop()) return;
    results[i] = target_piece(scene, model, uncovered[i], options, splitmix64(seed ^ splitmix64(i)),
                              hooks, search);
  });
  hooks.throw_if_cancelled();
  TargetedBatch batch;
  for (PieceResult& r : results) {
    batch.targets += r.targets;
    for (Candidate& c : r.candidates) batch.candidates.push_back(std::move(c));
    batch.unreachable.insert(batch.unreachable.end(), r.unreachable.begin(), r.unreachable.end());
  }
  normalize_pieces(batch.unreachable);
  return batch;
}

}  // namespace vantage::planning
