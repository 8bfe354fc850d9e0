#pragma once
// The travelling-salesman solver behind the tour of views (seed section 4.2.3; issue 4
// "Tour"). On a symmetric distance matrix (metres of drivable path, or TSPLIB's integer
// distances) it builds a tour by nearest neighbour, improves it by 2-opt and Or-opt
// local search with neighbour lists and don't-look bits (Lin and Kernighan's
// ingredients as Bentley and Johnson-McGeoch use them), then runs iterated local
// search: double-bridge kicks (Martin, Otto and Felten) followed by local search,
// keeping a kicked tour when it is no longer than the current one (Johnson and
// McGeoch, "The TSP: a case study in local optimization", 1997). Instances of at most
// `exact_max_nodes` nodes are solved exactly by Held-Karp dynamic programming.
//
// Open tours start at node 0 (the robot) and end anywhere; closed tours return to
// their first node. Open tours are solved as closed tours on one more node, a dummy
// joined to node 0 at no cost and to every other node at a cost larger than any tour,
// so that every optimal closed tour passes 0 - dummy - end.
//
// Determinism: the budget is a count of kicks per restart, so results depend only on
// the matrix and the config (seed included), never on the thread count or the clock.
// `restarts` independent searches, each with its own seed, run in parallel
// (tbb::parallel_for in the caller's arena) and the shortest wins, ties to the lower
// restart index. `time_limit_s` is only an upper bound that may cut the kicks short (a
// restart that starts after the limit keeps its first local optimum); a run that hit it
// (TspResult::time_limited) may differ between runs and thread counts.
//
// Thread-safety: every function here may run concurrently on different inputs.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "vantage/engine/cancellation.hpp"

namespace vantage::planning {

/// A dense symmetric matrix of non-negative finite distances, row-major.
class DistanceMatrix {
 public:
  /// The most nodes a matrix may have: 10,000^2 doubles are 800 MB (issue 17).
  static constexpr std::size_t kMaxNodes = 10000;

  DistanceMatrix() = default;
  /// n x n zeros; BadInput for more than kMaxNodes nodes.
  explicit DistanceMatrix(std::size_t n);
  std::size_t size() const noexcept { return n_; }
  double operator()(std::size_t i, std::size_t j) const noexcept { return d_[i * n_ + j]; }
  /// Sets both (i, j) and (j, i).
  void set(std::size_t i, std::size_t j, double v) noexcept { d_[i * n_ + j] = d_[j * n_ + i] = v; }
  const double* row(std::size_t i) const noexcept { return d_.data() + i * n_; }
  /// BadInput naming the first entry that is negative, not finite or not symmetric.
  void validate() const;

 private:
  std::size_t n_ = 0;
  std::vector<double> d_;
};

struct TspConfig {
  bool closed = true;          ///< false: an open tour from node 0, ending anywhere
  std::uint64_t seed = 1;      ///< of every random choice (restart r uses seed + r)
  /// Double-bridge kicks per restart; 0: automatic, max(1000, 20 per node).
  std::size_t kicks = 0;
  int restarts = 4;            ///< independent searches; the best one wins
  int neighbours = 10;         ///< candidate list length of the local search
  double time_limit_s = 0;     ///< wall-clock upper bound of the search, 0: none
  /// Held-Karp at or below this many nodes (<= 16); instances of at most 7 nodes are
  /// always solved exactly (the local search needs room for its moves).
  std::size_t exact_max_nodes = 12;
  /// Polled between kicks; a cancelled run throws a Cancelled Error.
  CancellationToken cancel;

  /// Throws a BadInput Error naming the field that is out of range.
  void validate() const;
  /// The kick budget of one restart for an n-node instance: kicks, or max(1000, 20 n) when 0.
  std::size_t kick_budget(std::size_t n) const noexcept;
};

struct TspResult {
  bool success = false;          ///< false until solved
  std::vector<std::size_t> order;  ///< every node once; order[0] == 0
  double length = 0;             ///< open: sum of order's edges; closed: plus the return
  double construction_length = 0;  ///< of the nearest-neighbour tour it started from
  double local_search_length = 0;  ///< restart 0 after its first local search, before kicks
  bool exact = false;            ///< solved by Held-Karp
  bool time_limited = false;     ///< the time limit cut the kicks short
  std::size_t kicks = 0;         ///< kicks run, all restarts together
  int best_restart = 0;
  double time_s = 0;

  /// One line: length, construction and local-search lengths, kicks, time.
  std::string brief_report() const;
};

/// Length of `order` (a permutation of the nodes); closed adds the return edge.
double tour_length(const DistanceMatrix& d, const std::vector<std::size_t>& order, bool closed);

/// The nearest-neighbour tour from node 0 (ties to the lower index).
std::vector<std::size_t> nearest_neighbour_tour(const DistanceMatrix& d);

/// Exact optimum by Held-Karp dynamic programming, O(2^n n^2) time; open tours start
/// at node 0. BadInput for more than 16 nodes. Ties go to the lexicographically
/// first predecessor, so the result is deterministic.
TspResult held_karp(const DistanceMatrix& d, bool closed);

/// The heuristic described above (Held-Karp when n <= config.exact_max_nodes).
TspResult solve_tsp(const DistanceMatrix& d, const TspConfig& config);

/// A TSPLIB95 instance of EDGE_WEIGHT_TYPE EUC_2D.
struct TsplibInstance {
  std::string name;
  std::vector<double> x, y;  ///< node i is (x[i], y[i]), in the file's order
  /// TSPLIB's distance: nint(sqrt(dx*dx + dy*dy)).
  DistanceMatrix distances() const;
};

/// Reads the specification part (NAME, TYPE, DIMENSION, EDGE_WEIGHT_TYPE) and the
/// NODE_COORD_SECTION. BadInput naming the file and line for malformed input, a
/// TYPE other than TSP, or an EDGE_WEIGHT_TYPE other than EUC_2D.
TsplibInstance read_tsplib(const std::string& path);

}  // namespace vantage::planning
