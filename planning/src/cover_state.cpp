#include "cover_state.hpp"

#include <algorithm>

namespace vantage::planning {

namespace {

// The pieces of candidate c on edge e (pieces are sorted by edge).
std::pair<const EdgePiece*, const EdgePiece*> pieces_on(const Candidate& c, std::uint32_t e) {
  auto lo = std::lower_bound(c.pieces.begin(), c.pieces.end(), e,
                             [](const EdgePiece& p, std::uint32_t edge) { return p.edge < edge; });
  auto hi = lo;
  while (hi != c.pieces.end() && hi->edge == e) ++hi;
  return {c.pieces.data() + (lo - c.pieces.begin()), c.pieces.data() + (hi - c.pieces.begin())};
}

void edges_of(const Candidate& c, std::vector<std::uint32_t>& out) {
  for (const EdgePiece& p : c.pieces)
    if (out.empty() || out.back() != p.edge) out.push_back(p.edge);
}

}  // namespace

CoverState::CoverState(const std::vector<Candidate>& candidates, std::size_t edge_count,
                       std::vector<std::size_t> selection)
    : cands_(candidates), sel_(std::move(selection)), on_edge_(edge_count) {
  for (std::size_t c : sel_) link(c);
}

void CoverState::link(std::size_t c) {
  if (in_.size() <= c) in_.resize(std::max(c + 1, cands_.size()), 0);
  in_[c] = 1;
  std::vector<std::uint32_t> edges;
  edges_of(cands_[c], edges);
  for (std::uint32_t e : edges) on_edge_[e].push_back(c);
}

void CoverState::unlink(std::size_t c) {
  in_[c] = 0;
  std::vector<std::uint32_t> edges;
  edges_of(cands_[c], edges);
  for (std::uint32_t e : edges) std::erase(on_edge_[e], c);
}

void CoverState::remove(std::size_t c) {
  unlink(c);
  std::erase(sel_, c);
}

void CoverState::replace(std::size_t a, std::size_t b, std::size_t c) {
  unlink(a);
  unlink(b);
  link(c);
  *std::find(sel_.begin(), sel_.end(), a) = c;
  std::erase(sel_, b);
}

template <class F>
void CoverState::atoms_of(std::uint32_t e, F&& f) const {
  struct Span {
    double lo, hi;
    std::size_t view;
  };
  thread_local std::vector<Span> spans;
  thread_local std::vector<double> cuts;
  spans.clear();
  cuts.clear();
  for (std::size_t v : on_edge_[e]) {
    const auto [first, last] = pieces_on(cands_[v], e);
    for (const EdgePiece* p = first; p != last; ++p) {
      spans.push_back({p->lo, p->hi, v});
      cuts.push_back(p->lo);
      cuts.push_back(p->hi);
    }
  }
  std::sort(cuts.begin(), cuts.end());
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    if (cuts[i + 1] - cuts[i] <= kIntervalEps) continue;
    const double mid = 0.5 * (cuts[i] + cuts[i + 1]);
    std::size_t views[2] = {0, 0}, count = 0;
    for (const Span& s : spans)
      if (s.lo <= mid && mid <= s.hi) {  // a view's pieces are disjoint: one hit per view
        if (count < 2) views[count] = s.view;
        ++count;
      }
    f(cuts[i], cuts[i + 1], views, count);
  }
}

std::vector<EdgePiece> CoverState::only(std::size_t a, std::size_t b) const {
  std::vector<std::uint32_t> edges;
  edges_of(cands_[a], edges);
  if (b != a) {
    edges_of(cands_[b], edges);
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  }
  std::vector<EdgePiece> out;
  for (std::uint32_t e : edges)
    atoms_of(e, [&](double lo, double hi, const std::size_t* views, std::size_t count) {
      const bool mine = count >= 1 && count <= 2 && (views[0] == a || views[0] == b) &&
                        (count == 1 || views[1] == a || views[1] == b);
      if (!mine) return;
      if (!out.empty() && out.back().edge == e && out.back().hi >= lo - kIntervalEps)
        out.back().hi = hi;
      else
        out.push_back({e, lo, hi});
    });
  return out;
}

std::vector<CoverState::RareAtom> CoverState::rare_atoms() const {
  std::vector<RareAtom> out;
  for (std::uint32_t e = 0; e < on_edge_.size(); ++e)
    atoms_of(e, [&](double lo, double hi, const std::size_t* views, std::size_t count) {
      if (count == 1) out.push_back({{e, lo, hi}, views[0], views[0]});
      if (count == 2) out.push_back({{e, lo, hi}, views[0], views[1]});
    });
  return out;
}

std::vector<std::pair<std::size_t, std::size_t>> CoverState::neighbour_pairs() const {
  std::vector<std::size_t> rank(in_.size(), 0);
  for (std::size_t i = 0; i < sel_.size(); ++i) rank[sel_[i]] = i;
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (const auto& views : on_edge_)
    for (std::size_t i = 0; i < views.size(); ++i)
      for (std::size_t j = i + 1; j < views.size(); ++j) {
        std::size_t a = views[i], b = views[j];
        if (rank[a] > rank[b]) std::swap(a, b);
        pairs.emplace_back(a, b);
      }
  std::sort(pairs.begin(), pairs.end(), [&](const auto& x, const auto& y) {
    return rank[x.first] != rank[y.first] ? rank[x.first] < rank[y.first]
                                          : rank[x.second] < rank[y.second];
  });
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

}  // namespace vantage::planning
