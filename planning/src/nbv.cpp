// Next-best view (seed section 5): candidates, constraints and the weighted score.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "vantage/engine/error.hpp"
#include "vantage/planning/nbv.hpp"
#include "vantage/planning/planning_scene.hpp"

namespace vantage::planning {

void NbvConfig::validate() const {
  auto fail = [](const char* what) { throw bad_input(std::string("NbvConfig.") + what); };
  if (!(min_range >= 0) || !(max_range > min_range) || !std::isfinite(max_range))
    fail("min_range/max_range: need 0 <= min_range < max_range < inf (metres)");
  if (!std::isfinite(scanner_height)) fail("scanner_height must be finite (metres)");
  if (!(max_grazing > 0) || max_grazing > std::numbers::pi / 2 + 1e-12)
    fail("max_grazing must be in (0, pi/2] radians");
  if (!(overlap_weight >= 0) || !(travel_weight >= 0) || !(localization_weight >= 0) ||
      !std::isfinite(overlap_weight + travel_weight + localization_weight))
    fail("overlap_weight, travel_weight and localization_weight must be finite and >= 0");
  if (min_gain < 0) fail("min_gain must be >= 0");
  if (!(min_elevation >= -std::numbers::pi / 2) || !(max_elevation <= std::numbers::pi / 2) ||
      !(min_elevation < max_elevation))
    fail("min_elevation/max_elevation: need -pi/2 <= min_elevation < max_elevation <= pi/2 radians");
  if (!(candidate_step > 0) || !std::isfinite(candidate_step)) fail("candidate_step must be a finite length > 0 (metres)");
}

int NbvConfig::candidate_cells(double voxel_size) const {
  if (!(voxel_size > 0) || !std::isfinite(voxel_size)) throw bad_input("voxel size must be > 0 metres");
  const double cells = std::round(candidate_step / voxel_size);
  return cells < 1 ? 1 : cells > 1e6 ? 1000000 : static_cast<int>(cells);
}

std::vector<Index3> nbv_candidates(const PlanningScene& scene, const DenseVolume& v, int layer, int step) {
  if (step < 1) throw bad_input("candidate step must be >= 1 ground cell, got " + std::to_string(step));
  if (!v.contains({v.origin.x(), v.origin.y(), layer}))
    throw bad_input("the scanner height lies outside the voxel volume");
  const int nx = v.dims.x(), ny = v.dims.y();
  std::vector<std::vector<Index3>> rows(static_cast<std::size_t>(ny));
  tbb::parallel_for(tbb::blocked_range<int>(0, ny, 4), [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y != r.end(); ++y) {
      if (((v.origin.y() + y) % step + step) % step != 0) continue;
      for (int x = 0; x < nx; ++x) {
        const Index3 i = v.origin + Index3(x, y, layer - v.origin.z());
        if ((i.x() % step + step) % step != 0) continue;
        const Point2 p((i.x() + 0.5) * v.voxel_size, (i.y() + 0.5) * v.voxel_size);
        if (scene.is_free(p)) rows[static_cast<std::size_t>(y)].push_back(i);
      }
    }
  });
  std::vector<Index3> out;
  for (const auto& row : rows) out.insert(out.end(), row.begin(), row.end());
  return out;
}

CoverageMap gps_sky_view(const SiteMap& map, double antenna_height, double default_height, int azimuths) {
  struct Edge {
    Point2 a, b;
    double h;
  };
  std::vector<Edge> edges;
  for (const MapFeature* f : map.obstacles()) {
    const double h = f->height.value_or(default_height) - antenna_height;
    auto add = [&](const Ring2& ring) {
      for (std::size_t i = 0; i < ring.size(); ++i) edges.push_back({ring[i], ring[(i + 1) % ring.size()], h});
    };
    add(f->polygon.outer);
    for (const Ring2& hole : f->polygon.holes) add(hole);
  }
  return [edges = std::move(edges), azimuths](const Point2& p) {
    double sum = 0;
    for (int k = 0; k < azimuths; ++k) {
      const double phi = 2 * std::numbers::pi * k / azimuths;
      const Point2 d(std::cos(phi), std::sin(phi));
      double best = 0;  // tan of the highest elevation seen along this azimuth
      for (const Edge& e : edges) {
        const Point2 ab = e.b - e.a, ap = e.a - p;
        const double den = d.x() * ab.y() - d.y() * ab.x();
        if (std::abs(den) < 1e-12 || e.h <= 0) continue;
        const double s = (ap.x() * ab.y() - ap.y() * ab.x()) / den;  // along the ray
        const double u = (ap.x() * d.y() - ap.y() * d.x()) / den;    // along the edge
        if (s > 1e-6 && u >= 0 && u <= 1) best = std::max(best, e.h / s);
      }
      sum += 1 - std::sin(std::atan(best));
    }
    return sum / azimuths;
  };
}

NbvResult next_best_view(const DenseVolume& v, const std::vector<Index3>& candidates, const NbvConfig& config,
                         const CoverageMap& localization, bool brute_force, const std::function<bool()>& cancelled) {
  return next_best_view(v, NbvTargets{mapping::frontier(v), {}}, candidates, config, localization, brute_force,
                        cancelled);
}

NbvResult next_best_view(const DenseVolume& v, const NbvTargets& goal, const std::vector<Index3>& candidates,
                         const NbvConfig& config, const CoverageMap& localization, bool brute_force,
                         const std::function<bool()>& cancelled) {
  config.validate();
  NbvResult r;
  const std::vector<Index3>& targets = goal.targets;
  r.frontier = targets.size();
  r.candidates = candidates.size();
  r.tally = brute_force ? tally_brute_force(v, targets, candidates, config, true, goal.weights)
                        : tally_fast(v, targets, candidates, config, true, cancelled, goal.weights);
  if (candidates.empty()) {
    r.done = true;
    return r;
  }
  r.found = true;
  const std::size_t n = candidates.size();
  // Overlap (seed section 5): the fraction of the seen surface visible from a candidate.
  std::vector<double> overlap(n, 0.0);
  if (config.overlap_weight > 0) {
    const std::vector<Index3> surface = seen_surface(v);
    const Tally seen = brute_force ? tally_brute_force(v, surface, candidates, config, false)
                                   : tally_fast(v, surface, candidates, config, false, cancelled);
    for (std::size_t c = 0; c < n && !surface.empty(); ++c)
      overlap[c] = static_cast<double>(seen.count[c]) / static_cast<double>(surface.size());
  }
  const double wmax = static_cast<double>(*std::max_element(r.tally.weighted.begin(), r.tally.weighted.end())) * 1e-6;
  const double diagonal = v.voxel_size * std::hypot(v.dims.x(), v.dims.y());
  r.scores.resize(n);
  for (std::size_t c = 0; c < n; ++c) {
    const Point2 p((candidates[c].x() + 0.5) * v.voxel_size, (candidates[c].y() + 0.5) * v.voxel_size);
    double extra = config.overlap_weight * overlap[c];
    // Localization only matters where there is something to gain; it may be costly.
    if (config.localization_weight > 0 && localization && r.tally.count[c] > 0)
      extra += config.localization_weight * std::clamp(localization(p), 0.0, 1.0);
    if (config.travel_weight > 0 && config.from) extra -= config.travel_weight * (p - *config.from).norm() / diagonal;
    r.scores[c] = static_cast<double>(r.tally.weighted[c]) * 1e-6 + wmax * extra;
  }
  r.best = static_cast<std::size_t>(std::max_element(r.scores.begin(), r.scores.end()) - r.scores.begin());
  r.best_voxel = candidates[r.best];
  r.best_position = (r.best_voxel.cast<double>().array() + 0.5).matrix() * v.voxel_size;
  // With target weights, gains are in weighted targets (without grazing_weight, the
  // weighted tally is the count times 1e6).
  const std::vector<std::int64_t>& gains = goal.weights.empty() ? r.tally.count : r.tally.weighted;
  const std::int64_t unit = goal.weights.empty() ? 1 : 1000000;
  r.gain = gains[r.best] / unit;
  r.score = r.scores[r.best];
  r.max_gain = *std::max_element(gains.begin(), gains.end()) / unit;
  r.done = r.max_gain < config.min_gain;
  return r;
}

}  // namespace vantage::planning
