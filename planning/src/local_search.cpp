// Local improvement of the greedy cover (seed section 4.1 takes the greedy as is):
// pruning of redundant views, and a 2-for-1 exchange: the greedy takes the view with
// the largest gain first, which can leave slivers that several later views cover
// piecemeal; replacing two views by one candidate that images everything only they
// image keeps the coverage and saves a view.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <map>
#include <optional>
#include <unordered_map>

#include "cover_state.hpp"
#include "vantage/planning/set_cover.hpp"

namespace vantage::planning {

namespace {

constexpr int kMaxPasses = 6;      // passes over all pairs
constexpr int kSampledPasses = 3;  // of which the sampler joins the first

bool overlap_holds(const std::vector<CoverStep>& steps, const CoverOptions& options) {
  for (std::size_t i = 1; i < steps.size(); ++i)
    if (options.overlap > 0 && steps[i].overlap_length < options.overlap) return false;
  return true;
}

bool images_all(const Candidate& c, const std::vector<EdgePiece>& pieces) {
  return std::all_of(pieces.begin(), pieces.end(),
                     [&](const EdgePiece& p) { return images(c, p); });
}

// The selection in greedy order (largest gain first), when that keeps every view.
std::vector<CoverStep> greedy_order(const std::vector<Candidate>& cands,
                                    const std::vector<std::size_t>& sel, std::size_t edge_count,
                                    const CoverOptions& options) {
  std::vector<Candidate> subset;
  for (std::size_t i : sel) subset.push_back(cands[i]);
  CoverOptions all = options;
  all.min_gain = 0;
  std::vector<CoverStep> steps = greedy_cover(subset, edge_count, all);
  if (steps.size() != sel.size()) return replay_cover(cands, sel, edge_count);
  for (CoverStep& s : steps) s.candidate = sel[s.candidate];
  return steps;
}

struct Proposal {
  std::size_t a = 0, b = 0;
  std::vector<EdgePiece> missing;  // what only a and b image
  std::optional<std::size_t> pool;
  std::optional<Candidate> fresh;
};

}  // namespace

bool images(const Candidate& c, const EdgePiece& piece) {
  const EdgePiece probe{piece.edge, piece.lo + 1e-9, piece.hi};
  auto it = std::upper_bound(c.pieces.begin(), c.pieces.end(), probe,
                             [](const EdgePiece& x, const EdgePiece& p) {
                               return x.edge != p.edge ? x.edge < p.edge : x.lo < p.lo;
                             });
  if (it == c.pieces.begin()) return false;
  --it;
  return it->edge == piece.edge && it->lo <= piece.lo + 1e-9 && it->hi >= piece.hi - 1e-9;
}

std::vector<CoverStep> prune_redundant(const std::vector<Candidate>& cands,
                                       const std::vector<CoverStep>& steps, std::size_t edge_count,
                                       const CoverOptions& options) {
  std::vector<std::size_t> sel;
  for (const CoverStep& s : steps) sel.push_back(s.candidate);
  CoverState state(cands, edge_count, sel);
  for (std::size_t k = sel.size(); k-- > 0;) {  // latest first
    const std::size_t v = sel[k];
    if (!state.only(v, v).empty()) continue;
    if (options.overlap > 0) {
      std::vector<std::size_t> trial = state.selection();
      std::erase(trial, v);
      if (!overlap_holds(replay_cover(cands, trial, edge_count), options)) continue;
    }
    state.remove(v);
  }
  return replay_cover(cands, state.selection(), edge_count);
}

std::vector<CoverStep> exchange_pairs(std::vector<Candidate>& cands,
                                      const std::vector<CoverStep>& steps, std::size_t edge_count,
                                      const CoverOptions& options, const ReplacementSampler& sample,
                                      std::size_t sampled_pairs) {
  std::vector<std::size_t> sel;
  for (const CoverStep& s : steps) sel.push_back(s.candidate);
  CoverState state(cands, edge_count, sel);
  // Which candidates image something of each edge (to find replacements fast).
  std::vector<std::vector<std::uint32_t>> seen_by(edge_count);
  auto index = [&](std::uint32_t c) {
    for (std::size_t i = 0; i < cands[c].pieces.size(); ++i)
      if (i == 0 || cands[c].pieces[i].edge != cands[c].pieces[i - 1].edge)
        seen_by[cands[c].pieces[i].edge].push_back(c);
  };
  for (std::uint32_t c = 0; c < cands.size(); ++c) index(c);

  for (int pass = 0; pass < kMaxPasses; ++pass) {
    // What only a and b image = what only a does + only b + exactly a and b.
    std::unordered_map<std::size_t, std::vector<EdgePiece>> unique;
    std::map<std::pair<std::size_t, std::size_t>, std::vector<EdgePiece>> shared;
    for (const CoverState::RareAtom& r : state.rare_atoms()) {
      if (r.a == r.b)
        unique[r.a].push_back(r.piece);
      else
        shared[{std::min(r.a, r.b), std::max(r.a, r.b)}].push_back(r.piece);
    }
    auto append = [](std::vector<EdgePiece>& out, const auto& map, const auto& key) {
      if (auto it = map.find(key); it != map.end())
        out.insert(out.end(), it->second.begin(), it->second.end());
    };
    const auto pairs = state.neighbour_pairs();
    std::vector<Proposal> props(pairs.size());
    tbb::parallel_for(std::size_t{0}, pairs.size(), [&](std::size_t k) {
      Proposal& p = props[k];
      p.a = pairs[k].first;
      p.b = pairs[k].second;
      append(p.missing, unique, p.a);
      append(p.missing, unique, p.b);
      append(p.missing, shared, std::make_pair(std::min(p.a, p.b), std::max(p.a, p.b)));
      normalize_pieces(p.missing);
      if (p.missing.empty()) return;  // pruning's business
      const EdgePiece& longest = *std::max_element(
          p.missing.begin(), p.missing.end(),
          [](const EdgePiece& x, const EdgePiece& y) { return x.length() < y.length(); });
      for (std::uint32_t c : seen_by[longest.edge])
        if (!state.selected(c) && images_all(cands[c], p.missing)) {
          p.pool = c;
          break;
        }
    });
    if (sample && pass < kSampledPasses) {  // pairs with least to replace, none in the pool
      std::vector<std::size_t> order;
      for (std::size_t k = 0; k < props.size(); ++k)
        if (!props[k].pool && !props[k].missing.empty()) order.push_back(k);
      std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
        return total_length(props[x].missing) < total_length(props[y].missing);
      });
      order.resize(std::min(order.size(), sampled_pairs));
      tbb::parallel_for(std::size_t{0}, order.size(), [&](std::size_t i) {
        Proposal& p = props[order[i]];
        p.fresh =
            sample(p.missing, (p.a * 0x9E3779B97F4A7C15ull) ^ (p.b + (std::uint64_t(pass) << 40)));
      });
    }
    bool improved = false;
    for (Proposal& p : props) {
      if ((!p.pool && !p.fresh) || !state.selected(p.a) || !state.selected(p.b)) continue;
      std::size_t c = p.pool.value_or(0);
      if (p.fresh) {
        cands.push_back(std::move(*p.fresh));
        c = cands.size() - 1;
        index(static_cast<std::uint32_t>(c));
      }
      if (state.selected(c) || !images_all(cands[c], state.only(p.a, p.b))) continue;
      if (options.overlap > 0) {
        std::vector<std::size_t> trial = state.selection();
        *std::find(trial.begin(), trial.end(), p.a) = c;
        std::erase(trial, p.b);
        if (!overlap_holds(replay_cover(cands, trial, edge_count), options)) continue;
      }
      state.replace(p.a, p.b, c);
      improved = true;
    }
    if (!improved) break;
  }
  return greedy_order(cands, state.selection(), edge_count, options);
}

}  // namespace vantage::planning
