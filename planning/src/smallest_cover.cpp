// Stage 1's cover made smaller (set_cover.hpp, smallest_cover): the fewest views found
// that image every stretch of boundary a given cover images. Greedy set cover is within a
// logarithmic factor of the optimum and in practice 5-10 % above it on street maps; the
// views it spends beyond that are ones the robot drives to and scans.
//
// As a unicost set-covering problem: the rows are atoms, the stretches between consecutive
// piece endpoints of all candidates on an edge, each imaged by the same candidates all
// along; the columns are candidates. First the classic reductions: identical rows merge, a
// row that contains another is implied by it, and a candidate whose rows another candidate
// has too is never needed (the lower index kept on a tie). Then a row-weighting local
// search (Gao, Weise and Li, "An efficient local search heuristic with row weighting for
// the unicost set covering problem", EJOR 2015): from a cover of k views, drop one and
// repair by swaps (drop the view whose loss is least, add the best view for a random
// uncovered row), raising the weight of rows left uncovered so the search leaves local
// minima; each cover found is a new start with one view fewer. Deterministic: seeded, and
// bounded by a count of swaps, not by time. (An integer program solved by COIN-OR Cbc found
// covers of the same size on the quad, in 8-13 s instead of under one, and not the same
// cover twice under load.)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>
#include <numeric>
#include <random>

#include "vantage/planning/set_cover.hpp"

namespace vantage::planning {

namespace {

using Row = std::vector<std::uint32_t>;  // candidate indices, sorted

/// Rows that hold another (smaller) row are dropped; `alive` is updated. Rows are unique.
/// Returns false, dropping nothing, when the count of steps would pass `budget`.
bool drop_implied_rows(const std::vector<Row>& rows, std::vector<char>& alive, std::size_t n_cols,
                       std::size_t budget) {
  std::vector<std::vector<std::uint32_t>> col_rows(n_cols);
  for (std::uint32_t r = 0; r < rows.size(); ++r)
    if (alive[r])
      for (std::uint32_t c : rows[r]) col_rows[c].push_back(r);
  std::size_t work = 0;
  for (std::uint32_t r = 0; r < rows.size(); ++r)
    if (alive[r])
      for (std::uint32_t c : rows[r]) work += col_rows[c].size();
  if (work > budget) return false;
  std::vector<std::uint32_t> order;
  for (std::uint32_t r = 0; r < rows.size(); ++r)
    if (alive[r]) order.push_back(r);
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return rows[a].size() < rows[b].size(); });
  std::vector<std::uint32_t> count(rows.size(), 0), touched;
  for (std::uint32_t r : order) {  // smaller rows first: their status is final when a larger one asks
    touched.clear();
    for (std::uint32_t c : rows[r])
      for (std::uint32_t s : col_rows[c])
        if (s != r && alive[s] && rows[s].size() < rows[r].size() && count[s]++ == 0) touched.push_back(s);
    bool implied = false;
    for (std::uint32_t s : touched) {
      implied = implied || count[s] == rows[s].size();
      count[s] = 0;
    }
    if (implied) alive[r] = 0;
  }
  return true;
}

/// Candidates whose live rows another live candidate also has are dropped; dominator[c]
/// names the candidate that replaces a dropped c. Returns false as drop_implied_rows.
bool drop_dominated_columns(const std::vector<Row>& rows, const std::vector<char>& alive_rows,
                            std::vector<char>& alive_cols, std::vector<std::uint32_t>& dominator, std::size_t budget) {
  const std::size_t n_cols = alive_cols.size();
  std::vector<std::vector<std::uint32_t>> col_rows(n_cols);
  for (std::uint32_t r = 0; r < rows.size(); ++r)
    if (alive_rows[r])
      for (std::uint32_t c : rows[r])
        if (alive_cols[c]) col_rows[c].push_back(r);
  std::size_t work = 0;
  for (std::uint32_t r = 0; r < rows.size(); ++r)
    if (alive_rows[r]) work += rows[r].size() * rows[r].size();
  if (work > budget) return false;
  std::vector<std::uint32_t> order;
  for (std::uint32_t c = 0; c < n_cols; ++c)
    if (alive_cols[c]) order.push_back(c);
  // Larger columns first, then by index: a column's possible dominators are decided before it.
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return col_rows[a].size() > col_rows[b].size(); });
  std::vector<std::uint32_t> count(n_cols, 0), touched;
  for (std::uint32_t b : order) {
    if (col_rows[b].empty()) {  // images nothing that is still needed
      alive_cols[b] = 0;
      continue;
    }
    touched.clear();
    for (std::uint32_t r : col_rows[b])
      for (std::uint32_t a : rows[r])
        if (a != b && alive_cols[a] && count[a]++ == 0) touched.push_back(a);
    std::uint32_t by = b;
    for (std::uint32_t a : touched) {
      const bool bigger = col_rows[a].size() > col_rows[b].size() || (col_rows[a].size() == col_rows[b].size() && a < b);
      if (by == b && count[a] == col_rows[b].size() && bigger) by = a;
      count[a] = 0;
    }
    if (by != b) {
      alive_cols[b] = 0;
      dominator[b] = by;
    }
  }
  return true;
}

/// A lower bound on any cover: rows that share no column, packed greedily (fewest columns first).
std::size_t disjoint_rows(const std::vector<std::vector<int>>& row_cols, std::size_t n_cols) {
  std::vector<std::size_t> order(row_cols.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return row_cols[a].size() < row_cols[b].size(); });
  std::vector<char> used(n_cols, 0);
  std::size_t n = 0;
  for (std::size_t r : order) {
    if (std::any_of(row_cols[r].begin(), row_cols[r].end(), [&](int c) { return used[static_cast<std::size_t>(c)] != 0; }))
      continue;
    for (int c : row_cols[r]) used[static_cast<std::size_t>(c)] = 1;
    ++n;
  }
  return n;
}

/// The row-weighting local search over a covering problem given both ways (the rows of
/// each column, the columns of each row).
class RowWeightingSearch {
 public:
  RowWeightingSearch(const std::vector<std::vector<int>>& col_rows, const std::vector<std::vector<int>>& row_cols)
      : col_rows_(col_rows), row_cols_(row_cols), weight_(row_cols.size(), 1), score_(col_rows.size(), 0),
        cover_(row_cols.size(), 0), in_(col_rows.size(), 0), stamp_(col_rows.size(), 0), slot_(row_cols.size(), -1) {
    for (std::size_t r = 0; r < row_cols_.size(); ++r) {
      mark_uncovered(static_cast<int>(r));
      for (int c : row_cols_[r]) score_[static_cast<std::size_t>(c)] += weight_[r];
    }
  }

  /// From `start` (a cover), at most `max_swaps` swaps; returns the smallest cover found.
  std::vector<std::uint32_t> run(const std::vector<std::uint32_t>& start, std::size_t max_swaps, std::uint64_t seed,
                                 std::size_t& swaps) {
    const auto none = static_cast<std::uint32_t>(col_rows_.size());
    std::size_t now = 1;  // the start's views share one stamp
    for (std::uint32_t c : start) add(c, now);
    std::vector<std::uint32_t> best = sel_;
    std::mt19937_64 rng(seed);
    std::uint32_t just_added = none;
    swaps = 0;
    while (swaps < max_swaps && sel_.size() > 1) {
      if (uncovered_.empty()) {  // a cover: keep it, and try one view fewer
        best = sel_;
        drop(least_loss(none), ++now);
        continue;
      }
      ++swaps;
      const std::uint32_t out = least_loss(just_added);
      drop(out, ++now);
      const int r = uncovered_[std::uniform_int_distribution<std::size_t>(0, uncovered_.size() - 1)(rng)];
      just_added = best_for(r, out);
      add(just_added, ++now);
      for (int u : uncovered_) {  // what is still uncovered weighs more
        ++weight_[static_cast<std::size_t>(u)];
        for (int o : row_cols_[static_cast<std::size_t>(u)]) ++score_[static_cast<std::size_t>(o)];
      }
    }
    if (uncovered_.empty() && sel_.size() < best.size()) best = sel_;
    return best;
  }

 private:
  void mark_uncovered(int r) {
    slot_[static_cast<std::size_t>(r)] = static_cast<int>(uncovered_.size());
    uncovered_.push_back(r);
  }
  void mark_covered(int r) {
    const int k = slot_[static_cast<std::size_t>(r)];
    uncovered_[static_cast<std::size_t>(k)] = uncovered_.back();
    slot_[static_cast<std::size_t>(uncovered_.back())] = k;
    uncovered_.pop_back();
    slot_[static_cast<std::size_t>(r)] = -1;
  }
  // score: for a chosen column minus the weight only it covers, else the weight of the
  // uncovered rows it would cover.
  void add(std::uint32_t c, std::size_t now) {
    in_[c] = 1;
    stamp_[c] = now;
    sel_.push_back(c);
    score_[c] = -score_[c];
    for (int r : col_rows_[c]) {
      const auto ru = static_cast<std::size_t>(r);
      if (cover_[ru] == 0) {
        mark_covered(r);
        for (int o : row_cols_[ru])
          if (static_cast<std::uint32_t>(o) != c) score_[static_cast<std::size_t>(o)] -= weight_[ru];
      } else if (cover_[ru] == 1) {
        for (int o : row_cols_[ru])
          if (in_[static_cast<std::size_t>(o)] && static_cast<std::uint32_t>(o) != c) score_[static_cast<std::size_t>(o)] += weight_[ru];
      }
      ++cover_[ru];
    }
  }
  void drop(std::uint32_t c, std::size_t now) {
    in_[c] = 0;
    stamp_[c] = now;
    sel_.erase(std::find(sel_.begin(), sel_.end(), c));
    score_[c] = -score_[c];
    for (int r : col_rows_[c]) {
      const auto ru = static_cast<std::size_t>(r);
      --cover_[ru];
      if (cover_[ru] == 0) {
        mark_uncovered(r);
        for (int o : row_cols_[ru])
          if (static_cast<std::uint32_t>(o) != c) score_[static_cast<std::size_t>(o)] += weight_[ru];
      } else if (cover_[ru] == 1) {
        for (int o : row_cols_[ru])
          if (in_[static_cast<std::size_t>(o)]) score_[static_cast<std::size_t>(o)] -= weight_[ru];
      }
    }
  }
  bool better(std::uint32_t c, std::uint32_t than) const {  // higher score, then the older stamp
    return score_[c] > score_[than] || (score_[c] == score_[than] && stamp_[c] < stamp_[than]);
  }
  /// The chosen column whose loss is least, not `tabu`.
  std::uint32_t least_loss(std::uint32_t tabu) const {
    std::uint32_t best = sel_.front() == tabu && sel_.size() > 1 ? sel_[1] : sel_.front();
    for (std::uint32_t c : sel_)
      if (c != tabu && better(c, best)) best = c;
    return best;
  }
  /// The column to add for uncovered row r: the best of its columns but `out`, just dropped.
  std::uint32_t best_for(int r, std::uint32_t out) const {
    const auto& cols = row_cols_[static_cast<std::size_t>(r)];
    auto pick = static_cast<std::uint32_t>(col_rows_.size());
    for (int o : cols) {
      const auto c = static_cast<std::uint32_t>(o);
      if (c == out && cols.size() > 1) continue;
      if (pick == col_rows_.size() || better(c, pick)) pick = c;
    }
    return pick;
  }

  const std::vector<std::vector<int>>& col_rows_;
  const std::vector<std::vector<int>>& row_cols_;
  std::vector<long long> weight_, score_;
  std::vector<int> cover_;
  std::vector<char> in_;
  std::vector<std::size_t> stamp_;  // when each column last went in or out
  std::vector<std::uint32_t> sel_;
  std::vector<int> uncovered_, slot_;  // uncovered rows, for a random pick in O(1); each row's place
};

/// The atoms of the boundary (the stretches between all candidates' piece endpoints on
/// each edge), whether `start` images each (longer than kMinAtom), and which candidates
/// image each required one.
struct Atoms {
  std::vector<char> required;
  std::vector<Row> by_atom;
};

Atoms required_atoms(const std::vector<Candidate>& cands, const std::vector<CoverStep>& start, std::size_t edge_count) {
  std::vector<std::vector<double>> cuts(edge_count);
  for (const Candidate& c : cands)
    for (const EdgePiece& p : c.pieces) {
      cuts[p.edge].push_back(p.lo);
      cuts[p.edge].push_back(p.hi);
    }
  for (auto& v : cuts) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end(), [](double a, double b) { return b - a <= kIntervalEps; }), v.end());
  }
  std::vector<std::size_t> first_atom(edge_count + 1, 0);
  for (std::size_t e = 0; e < edge_count; ++e) first_atom[e + 1] = first_atom[e] + (cuts[e].empty() ? 0 : cuts[e].size() - 1);
  Atoms out;
  out.required.assign(first_atom[edge_count], 0);
  out.by_atom.resize(first_atom[edge_count]);
  const std::vector<IntervalSet> covered = covered_sets(start, edge_count);
  for (std::size_t e = 0; e < edge_count; ++e)
    for (std::size_t k = 0; k + 1 < cuts[e].size(); ++k) {
      const double lo = cuts[e][k], hi = cuts[e][k + 1];
      out.required[first_atom[e] + k] = hi - lo > kMinAtom && covered[e].covered(lo, hi) >= hi - lo - 1e-9;
    }
  const auto index_of = [&](std::uint32_t e, double x) {
    return static_cast<std::size_t>(std::lower_bound(cuts[e].begin(), cuts[e].end(), x - kIntervalEps) - cuts[e].begin());
  };
  for (std::uint32_t c = 0; c < cands.size(); ++c)
    for (const EdgePiece& p : cands[c].pieces)
      for (std::size_t k = index_of(p.edge, p.lo), end = index_of(p.edge, p.hi); k < end; ++k)
        if (out.required[first_atom[p.edge] + k]) out.by_atom[first_atom[p.edge] + k].push_back(c);
  return out;
}

/// A few rounds of the reductions (a dropped column can make rows equal or nested): `rows`
/// unique and without dropped columns on return, `alive_rows` per row, `alive_cols` and
/// `dominator` per candidate.
void reduce(std::vector<Row>& rows, std::vector<char>& alive_rows, std::vector<char>& alive_cols,
            std::vector<std::uint32_t>& dominator, std::size_t budget) {
  alive_rows.assign(rows.size(), 1);
  for (int round = 0; round < 3; ++round) {
    std::vector<Row> live;
    for (std::size_t r = 0; r < rows.size(); ++r) {
      if (!alive_rows[r]) continue;
      Row kept;
      for (std::uint32_t c : rows[r])
        if (alive_cols[c]) kept.push_back(c);
      live.push_back(std::move(kept));
    }
    std::sort(live.begin(), live.end());
    live.erase(std::unique(live.begin(), live.end()), live.end());
    rows = std::move(live);
    alive_rows.assign(rows.size(), 1);
    const bool r_done = drop_implied_rows(rows, alive_rows, alive_cols.size(), budget);
    const bool c_done = drop_dominated_columns(rows, alive_rows, alive_cols, dominator, budget);
    if (!r_done && !c_done) break;
  }
}

/// The reduced problem, its columns renumbered: both ways round.
struct Problem {
  std::vector<std::uint32_t> cols;  ///< column -> candidate
  std::vector<int> col_of;          ///< candidate -> column, -1 if dropped
  std::vector<std::vector<int>> col_rows, row_cols;
};

Problem compact(const std::vector<Row>& rows, const std::vector<char>& alive_rows, const std::vector<char>& alive_cols) {
  Problem pb;
  pb.col_of.assign(alive_cols.size(), -1);
  for (std::uint32_t c = 0; c < alive_cols.size(); ++c)
    if (alive_cols[c]) {
      pb.col_of[c] = static_cast<int>(pb.cols.size());
      pb.cols.push_back(c);
    }
  pb.col_rows.resize(pb.cols.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (!alive_rows[r]) continue;
    const int row = static_cast<int>(pb.row_cols.size());
    pb.row_cols.emplace_back();
    for (std::uint32_t c : rows[r])
      if (pb.col_of[c] >= 0) pb.col_rows[static_cast<std::size_t>(pb.col_of[c])].push_back(row);
  }
  for (std::size_t c = 0; c < pb.col_rows.size(); ++c)
    for (int r : pb.col_rows[c]) pb.row_cols[static_cast<std::size_t>(r)].push_back(static_cast<int>(c));
  return pb;
}

/// Whether the chosen candidates image every required atom (checked, not assumed).
bool images_every_atom(const Atoms& atoms, const std::vector<std::size_t>& chosen, std::size_t n_cands) {
  std::vector<char> picked(n_cands, 0);
  for (std::size_t c : chosen) picked[c] = 1;
  for (std::size_t a = 0; a < atoms.by_atom.size(); ++a)
    if (atoms.required[a] && !atoms.by_atom[a].empty() &&
        std::none_of(atoms.by_atom[a].begin(), atoms.by_atom[a].end(), [&](std::uint32_t c) { return picked[c] != 0; }))
      return false;
  return true;
}

}  // namespace

std::vector<CoverStep> smallest_cover(const std::vector<Candidate>& cands, const std::vector<CoverStep>& start,
                                   std::size_t edge_count, const SmallestCoverOptions& options, SmallestCoverStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  SmallestCoverStats st;
  st.views_before = st.views_after = start.size();
  auto finish = [&](std::vector<CoverStep> steps) {
    st.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (stats) *stats = st;
    return steps;
  };
  if (start.size() < 2) return finish(start);

  const Atoms atoms = required_atoms(cands, start, edge_count);
  std::vector<Row> rows;
  for (std::size_t a = 0; a < atoms.by_atom.size(); ++a)
    if (atoms.required[a] && !atoms.by_atom[a].empty()) rows.push_back(atoms.by_atom[a]);
  st.atoms = rows.size();
  std::vector<char> alive_rows, alive_cols(cands.size(), 1);
  std::vector<std::uint32_t> dominator(cands.size());
  std::iota(dominator.begin(), dominator.end(), 0u);
  reduce(rows, alive_rows, alive_cols, dominator, options.reduction_budget);
  const Problem pb = compact(rows, alive_rows, alive_cols);
  st.rows = pb.row_cols.size();
  st.columns = pb.cols.size();

  // The given cover, each dropped view replaced by the candidate that dominates it.
  std::vector<std::uint32_t> start_cols;
  for (const CoverStep& s : start) {
    std::uint32_t c = static_cast<std::uint32_t>(s.candidate);
    while (dominator[c] != c) c = dominator[c];
    if (pb.col_of[c] >= 0) start_cols.push_back(static_cast<std::uint32_t>(pb.col_of[c]));
  }
  std::sort(start_cols.begin(), start_cols.end());
  start_cols.erase(std::unique(start_cols.begin(), start_cols.end()), start_cols.end());
  st.lower_bound = static_cast<double>(disjoint_rows(pb.row_cols, pb.cols.size()));
  const std::vector<std::uint32_t> best =
      RowWeightingSearch(pb.col_rows, pb.row_cols).run(start_cols, options.max_swaps, options.seed, st.swaps);
  std::vector<std::size_t> chosen;
  for (std::uint32_t c : best) chosen.push_back(pb.cols[c]);
  st.optimal = static_cast<double>(chosen.size()) <= st.lower_bound;

  // Kept only when smaller and when it images every required atom (checked, not assumed).
  if (chosen.empty() || chosen.size() >= start.size()) {
    st.note = "no smaller cover found";
    return finish(start);
  }
  if (!images_every_atom(atoms, chosen, cands.size())) {
    st.note = "the search's cover missed a stretch; the given cover is kept";
    return finish(start);
  }
  st.views_after = chosen.size();
  char buf[160];
  std::snprintf(buf, sizeof buf, "%zu views instead of %zu (no cover has fewer than %.0f)", chosen.size(), start.size(),
                st.lower_bound);
  st.note = buf;
  return finish(greedy_order(cands, chosen, edge_count));
}

}  // namespace vantage::planning
