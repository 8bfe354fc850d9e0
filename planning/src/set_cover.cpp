#include "vantage/planning/set_cover.hpp"

#include <algorithm>
#include <queue>

namespace vantage::planning {

namespace {

struct Eval {
  double gain = 0, overlap = 0;
};

Eval evaluate(const Candidate& c, const std::vector<IntervalSet>& covered) {
  Eval e;
  for (const EdgePiece& p : c.pieces) {
    const double cov = covered[p.edge].covered(p.lo, p.hi);
    e.gain += p.length() - cov;
    e.overlap += cov;
  }
  e.gain = std::max(0.0, e.gain);
  return e;
}

CoverStep take(std::size_t index, const Candidate& c, std::vector<IntervalSet>& covered) {
  CoverStep step;
  step.candidate = index;
  for (const EdgePiece& p : c.pieces) covered[p.edge].gaps(p.edge, p.lo, p.hi, step.newly_covered);
  step.new_length = total_length(step.newly_covered);
  step.overlap_length = std::max(0.0, c.visible_length - step.new_length);
  for (const EdgePiece& p : step.newly_covered) covered[p.edge].add(p.lo, p.hi);
  return step;
}

struct Entry {
  double bound;
  std::size_t index;
  bool operator<(const Entry& o) const {  // max-heap on bound, then lower index
    return bound != o.bound ? bound < o.bound : index > o.index;
  }
};

}  // namespace

std::vector<CoverStep> greedy_cover(const std::vector<Candidate>& candidates,
                                    std::size_t edge_count, const CoverOptions& options) {
  std::vector<IntervalSet> covered(edge_count);
  std::vector<CoverStep> steps;
  const bool overlap_rule = options.overlap > 0;
  // score = new + w * overlap = visible - (1 - w) * overlap: never grows as the cover
  // grows (w <= 1), so the last evaluated score bounds every later one.
  const double w = overlap_rule ? options.overlap_weight : 0.0;
  const double min_gain = std::max(options.min_gain, kIntervalEps);
  std::priority_queue<Entry> heap;
  for (std::size_t i = 0; i < candidates.size(); ++i)
    if (candidates[i].visible_length > min_gain) heap.push({candidates[i].visible_length, i});
  std::vector<Entry> deferred;  // meet the gain but not (yet) the overlap rule
  while (!heap.empty()) {
    bool chosen = false;
    while (!heap.empty()) {
      const Entry top = heap.top();
      heap.pop();
      const Eval e = evaluate(candidates[top.index], covered);
      if (e.gain <= min_gain) continue;  // gains only shrink: never useful again
      const double score = e.gain + w * e.overlap;
      const Entry now{score, top.index};
      if (overlap_rule && !steps.empty() && e.overlap < options.overlap) {
        deferred.push_back(now);
        continue;
      }
      if (heap.empty() || heap.top() < now) {
        steps.push_back(take(top.index, candidates[top.index], covered));
        chosen = true;
        break;
      }
      heap.push(now);
    }
    for (const Entry& d : deferred) heap.push(d);
    deferred.clear();
    if (!chosen) break;
  }
  return steps;
}

std::vector<CoverStep> replay_cover(const std::vector<Candidate>& candidates,
                                    const std::vector<std::size_t>& order, std::size_t edge_count) {
  std::vector<IntervalSet> covered(edge_count);
  std::vector<CoverStep> steps;
  steps.reserve(order.size());
  for (std::size_t i : order) steps.push_back(take(i, candidates[i], covered));
  return steps;
}

std::vector<CoverStep> greedy_order(const std::vector<Candidate>& candidates,
                                    const std::vector<std::size_t>& chosen, std::size_t edge_count) {
  std::vector<IntervalSet> covered(edge_count);
  std::vector<std::size_t> left = chosen;
  std::sort(left.begin(), left.end());
  std::vector<CoverStep> steps;
  while (!left.empty()) {
    std::size_t best = 0;
    double best_gain = -1;
    for (std::size_t k = 0; k < left.size(); ++k) {
      const double g = evaluate(candidates[left[k]], covered).gain;
      if (g > best_gain) best_gain = g, best = k;
    }
    steps.push_back(take(left[best], candidates[left[best]], covered));
    left.erase(left.begin() + static_cast<std::ptrdiff_t>(best));
  }
  return steps;
}

std::vector<IntervalSet> covered_sets(const std::vector<CoverStep>& steps, std::size_t edge_count) {
  std::vector<IntervalSet> covered(edge_count);
  for (const CoverStep& s : steps)
    for (const EdgePiece& p : s.newly_covered) covered[p.edge].add(p.lo, p.hi);
  return covered;
}

}  // namespace vantage::planning
