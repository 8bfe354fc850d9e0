#include "vantage/planning/interval_set.hpp"

#include <algorithm>

namespace vantage::planning {

void IntervalSet::add(double lo, double hi) {
  if (hi - lo <= kIntervalEps) return;
  // First interval whose end reaches lo, and first whose start is past hi.
  auto first = std::lower_bound(v_.begin(), v_.end(), lo - kIntervalEps,
                                [](const Interval& a, double x) { return a.hi < x; });
  auto last = first;
  while (last != v_.end() && last->lo <= hi + kIntervalEps) {
    lo = std::min(lo, last->lo);
    hi = std::max(hi, last->hi);
    ++last;
  }
  if (first == last) {
    v_.insert(first, Interval{lo, hi});
  } else {
    *first = Interval{lo, hi};
    v_.erase(first + 1, last);
  }
}

double IntervalSet::length() const noexcept {
  double sum = 0;
  for (const Interval& i : v_) sum += i.length();
  return sum;
}

double IntervalSet::covered(double lo, double hi) const noexcept {
  double sum = 0;
  auto it = std::lower_bound(v_.begin(), v_.end(), lo,
                             [](const Interval& a, double x) { return a.hi < x; });
  for (; it != v_.end() && it->lo < hi; ++it) {
    sum += std::max(0.0, std::min(hi, it->hi) - std::max(lo, it->lo));
  }
  return sum;
}

void IntervalSet::gaps(std::uint32_t edge, double lo, double hi,
                       std::vector<EdgePiece>& out) const {
  auto it = std::lower_bound(v_.begin(), v_.end(), lo,
                             [](const Interval& a, double x) { return a.hi < x; });
  double cursor = lo;
  for (; it != v_.end() && it->lo < hi; ++it) {
    if (it->lo - cursor > kIntervalEps) out.push_back({edge, cursor, it->lo});
    cursor = std::max(cursor, it->hi);
  }
  if (hi - cursor > kIntervalEps) out.push_back({edge, cursor, hi});
}

void IntervalSet::overlaps(std::uint32_t edge, double lo, double hi,
                           std::vector<EdgePiece>& out) const {
  auto it = std::lower_bound(v_.begin(), v_.end(), lo,
                             [](const Interval& a, double x) { return a.hi < x; });
  for (; it != v_.end() && it->lo < hi; ++it) {
    const double a = std::max(lo, it->lo), b = std::min(hi, it->hi);
    if (b - a > kIntervalEps) out.push_back({edge, a, b});
  }
}

void normalize_pieces(std::vector<EdgePiece>& pieces) {
  std::sort(pieces.begin(), pieces.end(), [](const EdgePiece& a, const EdgePiece& b) {
    return a.edge != b.edge ? a.edge < b.edge : a.lo < b.lo;
  });
  std::size_t n = 0;
  for (const EdgePiece& p : pieces) {
    if (p.hi - p.lo <= kIntervalEps) continue;
    if (n > 0 && pieces[n - 1].edge == p.edge && p.lo <= pieces[n - 1].hi + kIntervalEps) {
      pieces[n - 1].hi = std::max(pieces[n - 1].hi, p.hi);
    } else {
      pieces[n++] = p;
    }
  }
  pieces.resize(n);
}

double total_length(const std::vector<EdgePiece>& pieces) noexcept {
  double sum = 0;
  for (const EdgePiece& p : pieces) sum += p.length();
  return sum;
}

}  // namespace vantage::planning
