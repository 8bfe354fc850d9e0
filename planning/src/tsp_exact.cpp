// Held-Karp dynamic programming (Held and Karp, 1962; Bellman, 1962): the exact TSP
// reference. cost[S][j] is the shortest path from node 0 through every node of S
// (a subset of 1..n-1) ending at j in S; the optimum closes the tour from j back to 0
// (closed) or simply ends at j (open, start fixed at 0).
#include <chrono>
#include <limits>

#include "vantage/engine/error.hpp"
#include "vantage/planning/tsp.hpp"

namespace vantage::planning {

TspResult held_karp(const DistanceMatrix& d, bool closed) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = d.size();
  if (n == 0) throw bad_input("TSP instance has no nodes");
  if (n > 16) throw bad_input("Held-Karp is limited to 16 nodes, got " + std::to_string(n));
  TspResult result;
  result.exact = true;
  result.order = {0};
  if (n > 1) {
    const std::size_t m = n - 1;  // bit b stands for node b + 1
    const std::size_t full = (std::size_t{1} << m) - 1;
    constexpr double inf = std::numeric_limits<double>::infinity();
    std::vector<double> cost((full + 1) * m, inf);
    std::vector<unsigned char> parent((full + 1) * m, 0);
    for (std::size_t j = 0; j < m; ++j) cost[(std::size_t{1} << j) * m + j] = d(0, j + 1);
    for (std::size_t s = 1; s <= full; ++s)
      for (std::size_t j = 0; j < m; ++j) {
        if (!(s >> j & 1)) continue;
        const std::size_t prev = s & ~(std::size_t{1} << j);
        if (prev == 0) continue;
        double best = inf;
        unsigned char arg = 0;
        for (std::size_t i = 0; i < m; ++i) {
          if (!(prev >> i & 1)) continue;
          const double c = cost[prev * m + i] + d(i + 1, j + 1);
          if (c < best) {  // strict: ties to the lowest predecessor
            best = c;
            arg = static_cast<unsigned char>(i);
          }
        }
        cost[s * m + j] = best;
        parent[s * m + j] = arg;
      }
    double best = inf;
    std::size_t last = 0;
    for (std::size_t j = 0; j < m; ++j) {
      const double c = cost[full * m + j] + (closed ? d(j + 1, 0) : 0.0);
      if (c < best) {
        best = c;
        last = j;
      }
    }
    std::vector<std::size_t> rev;
    std::size_t s = full, j = last;
    while (s != 0) {
      rev.push_back(j + 1);
      const std::size_t i = parent[s * m + j];
      s &= ~(std::size_t{1} << j);
      j = i;
    }
    result.order.insert(result.order.end(), rev.rbegin(), rev.rend());
  }
  result.length = tour_length(d, result.order, closed);
  result.construction_length = result.local_search_length = result.length;
  result.success = true;
  result.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace vantage::planning
