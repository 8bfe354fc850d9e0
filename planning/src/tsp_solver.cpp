// The TSP heuristic of tsp.hpp: nearest neighbour, 2-opt + Or-opt, then iterated local
// search with double-bridge kicks (Johnson and McGeoch's ILS), `restarts` seeded
// searches in parallel, the best one kept.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "tsp_local_search.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/planning/tsp.hpp"

namespace vantage::planning {

namespace {

using Clock = std::chrono::steady_clock;

struct RestartResult {
  std::vector<int> tour;  ///< closed tour on the (possibly augmented) matrix
  double length = std::numeric_limits<double>::infinity();
  double local_search_length = 0;
  std::size_t kicks = 0;
  bool time_limited = false;
};

std::vector<int> nearest_neighbour_from(const DistanceMatrix& d, std::size_t start) {
  const std::size_t n = d.size();
  std::vector<char> used(n, 0);
  std::vector<int> tour{static_cast<int>(start)};
  used[start] = 1;
  for (std::size_t k = 1; k < n; ++k) {
    const std::size_t a = static_cast<std::size_t>(tour.back());
    std::size_t best = n;
    for (std::size_t j = 0; j < n; ++j)
      if (!used[j] && (best == n || d(a, j) < d(a, best))) best = j;
    used[best] = 1;
    tour.push_back(static_cast<int>(best));
  }
  return tour;
}

// The open tour from node 0 as a closed tour on n + 1 nodes: the dummy n costs 0 to
// node 0 and `big` (more than any Hamiltonian path) to every other node.
DistanceMatrix augment_open(const DistanceMatrix& d) {
  const std::size_t n = d.size();
  double dmax = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) dmax = std::max(dmax, d(i, j));
  const double big = (dmax + 1.0) * static_cast<double>(n) + 1.0;
  DistanceMatrix a(n + 1);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) a.set(i, j, d(i, j));
  for (std::size_t i = 1; i < n; ++i) a.set(n, i, big);
  return a;
}

// The tour as node order from 0: open tours leave 0 away from the dummy.
std::vector<std::size_t> extract_order(const std::vector<int>& tour, std::size_t n, bool closed) {
  const std::size_t m = tour.size();
  std::size_t p0 = 0;
  while (tour[p0] != 0) ++p0;
  int step = 1;
  if (!closed && static_cast<std::size_t>(tour[(p0 + 1) % m]) == n) step = -1;
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t p = (p0 + m + static_cast<std::size_t>(step) * k) % m;
    const int v = tour[p];
    if (static_cast<std::size_t>(v) < n) order.push_back(static_cast<std::size_t>(v));
  }
  return order;
}

RestartResult run_restart(const DistanceMatrix& d, const DistanceMatrix& m, const TspConfig& config,
                          int r, std::size_t budget, Clock::time_point deadline,
                          bool has_deadline) {
  const bool open = m.size() != d.size();
  const std::size_t n = m.size();
  std::uint64_t rng = config.seed * 0x2545f4914f6cdd1dULL + static_cast<std::uint64_t>(r);
  detail::next_random(rng);
  // Open: the tour starts at 0 next to the dummy; closed restarts start the nearest
  // neighbour at different nodes for diversity.
  const std::size_t start = (open || r == 0) ? 0 : detail::next_random(rng) % n;
  std::vector<int> tour = nearest_neighbour_from(d, start);
  if (open) tour.insert(tour.begin(), static_cast<int>(n - 1));  // the dummy, before 0
  detail::LocalSearch ls(m, config.neighbours, open ? static_cast<int>(n - 1) : -1, open ? 0 : -1);
  ls.set_tour(tour);
  ls.optimise();
  RestartResult out;
  out.local_search_length = tour_length(d, extract_order(ls.tour(), d.size(), !open), !open);
  double current = ls.length();
  const double eps = 1e-9 * std::max(1.0, std::abs(current));
  for (std::size_t k = 0; k < budget; ++k) {
    if ((k & 15) == 0) {
      if (config.cancel.cancelled()) throw Error(ErrorKind::Cancelled, "TSP search cancelled");
      if (has_deadline && Clock::now() >= deadline) {
        out.time_limited = true;
        break;
      }
    }
    ls.save();
    ls.kick(rng);
    ls.optimise();
    ++out.kicks;
    if (ls.length() <= current + eps) current = std::min(current, ls.length());
    else ls.restore();
  }
  out.tour = ls.tour();
  out.length = current;
  return out;
}

}  // namespace

DistanceMatrix::DistanceMatrix(std::size_t n) : n_(n) {
  if (n > kMaxNodes)
    throw bad_input(std::to_string(n) + " nodes are too many for a dense distance matrix (at most " +
                    std::to_string(kMaxNodes) + ", 800 MB)");
  d_.assign(n * n, 0.0);
}

void DistanceMatrix::validate() const {
  for (std::size_t i = 0; i < n_; ++i)
    for (std::size_t j = 0; j < n_; ++j) {
      const double v = (*this)(i, j);
      if (!std::isfinite(v) || v < 0)
        throw bad_input("distance matrix entry (" + std::to_string(i) + ", " + std::to_string(j) +
                        ") is " + std::to_string(v) + "; distances must be finite and >= 0");
      if (v != (*this)(j, i))
        throw bad_input("distance matrix is not symmetric at (" + std::to_string(i) + ", " +
                        std::to_string(j) + ")");
    }
}

void TspConfig::validate() const {
  if (restarts < 1 || restarts > 1024) throw bad_input("restarts must be in [1, 1024]");
  if (neighbours < 2) throw bad_input("neighbours must be >= 2");
  if (!std::isfinite(time_limit_s) || time_limit_s < 0)
    throw bad_input("time_limit_s must be finite and >= 0 (0: no limit)");
  if (exact_max_nodes > 16) throw bad_input("exact_max_nodes must be <= 16");
}

std::size_t TspConfig::kick_budget(std::size_t n) const noexcept {
  return kicks != 0 ? kicks : std::max<std::size_t>(1000, 20 * n);
}

std::string TspResult::brief_report() const {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "length %.6g (nearest neighbour %.6g, local search %.6g), %s%zu kicks, %.3f s%s",
                length, construction_length, local_search_length, exact ? "exact, " : "", kicks,
                time_s, time_limited ? " (time limit reached)" : "");
  return buf;
}

double tour_length(const DistanceMatrix& d, const std::vector<std::size_t>& order, bool closed) {
  double len = 0;
  for (std::size_t k = 0; k + 1 < order.size(); ++k) len += d(order[k], order[k + 1]);
  if (closed && order.size() > 1) len += d(order.back(), order.front());
  return len;
}

std::vector<std::size_t> nearest_neighbour_tour(const DistanceMatrix& d) {
  std::vector<std::size_t> order;
  if (d.size() == 0) return order;
  for (int v : nearest_neighbour_from(d, 0)) order.push_back(static_cast<std::size_t>(v));
  return order;
}

TspResult solve_tsp(const DistanceMatrix& d, const TspConfig& config) {
  config.validate();
  d.validate();
  if (d.size() == 0) throw bad_input("TSP instance has no nodes");
  const auto t0 = Clock::now();
  const std::size_t n = d.size();
  const double nn_length = tour_length(d, nearest_neighbour_tour(d), config.closed);
  // The local search needs room for its moves; tiny instances are solved exactly.
  if (n <= std::max<std::size_t>(config.exact_max_nodes, 7)) {
    TspResult r = held_karp(d, config.closed);
    r.construction_length = r.local_search_length = nn_length;
    r.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
    return r;
  }
  const bool open = !config.closed;
  const DistanceMatrix augmented = open ? augment_open(d) : DistanceMatrix();
  const DistanceMatrix& m = open ? augmented : d;
  const bool has_deadline = config.time_limit_s > 0;
  const auto deadline =
      t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(config.time_limit_s));
  const std::size_t budget = config.kick_budget(n);
  std::vector<RestartResult> runs(static_cast<std::size_t>(config.restarts));
  tbb::parallel_for(0, config.restarts, [&](int r) {
    runs[static_cast<std::size_t>(r)] = run_restart(d, m, config, r, budget, deadline, has_deadline);
  });
  TspResult result;
  std::size_t best = 0;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    result.kicks += runs[r].kicks;
    result.time_limited = result.time_limited || runs[r].time_limited;
    if (runs[r].length < runs[best].length) best = r;  // ties: the lower index
  }
  result.order = extract_order(runs[best].tour, n, config.closed);
  result.length = tour_length(d, result.order, config.closed);
  result.construction_length = nn_length;
  result.local_search_length = runs[0].local_search_length;
  result.best_restart = static_cast<int>(best);
  result.success = true;
  result.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return result;
}

}  // namespace vantage::planning
