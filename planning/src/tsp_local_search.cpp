// 2-opt and Or-opt local search with neighbour lists and an active-node queue, and the
// double-bridge kick (see tsp_local_search.hpp for the methods and their sources).
#include "tsp_local_search.hpp"

#include <algorithm>

namespace vantage::planning::detail {

LocalSearch::LocalSearch(const DistanceMatrix& d, int k, int locked_u, int locked_v)
    : d_(d), n_(static_cast<int>(d.size())), locked_u_(locked_u), locked_v_(locked_v) {
  // Moves must gain more than a rounding error of the largest entry to count, so that
  // the search terminates on real-valued distances.
  double dmax = 0;
  for (std::size_t i = 0; i < d.size(); ++i)
    for (std::size_t j = 0; j < d.size(); ++j) dmax = std::max(dmax, d(i, j));
  eps_ = 1e-10 * std::max(1.0, dmax);
  const int kk = std::min(k, n_ - 1);
  neighbours_.resize(static_cast<std::size_t>(n_));
  std::vector<int> idx;
  for (int a = 0; a < n_; ++a) {
    idx.clear();
    for (int v = 0; v < n_; ++v)
      if (v != a) idx.push_back(v);
    std::partial_sort(idx.begin(), idx.begin() + kk, idx.end(), [&](int u, int v) {
      const double du = dist(a, u), dv = dist(a, v);
      return du != dv ? du < dv : u < v;
    });
    neighbours_[static_cast<std::size_t>(a)].assign(idx.begin(), idx.begin() + kk);
  }
  queued_.assign(static_cast<std::size_t>(n_), 0);
}

void LocalSearch::put(int p, int node) noexcept {
  const int q = ((p % n_) + n_) % n_;
  tour_[static_cast<std::size_t>(q)] = node;
  pos_[static_cast<std::size_t>(node)] = q;
}

void LocalSearch::set_tour(const std::vector<int>& tour) {
  tour_ = tour;
  pos_.assign(static_cast<std::size_t>(n_), 0);
  for (int p = 0; p < n_; ++p) pos_[static_cast<std::size_t>(tour_[static_cast<std::size_t>(p)])] = p;
  length_ = 0;
  for (int p = 0; p < n_; ++p) length_ += dist(at(p), at(p + 1));
  queue_.clear();
  queue_head_ = 0;
  std::fill(queued_.begin(), queued_.end(), 0);
  for (int p = 0; p < n_; ++p) activate(at(p));
}

void LocalSearch::restore() {
  tour_ = saved_tour_;
  length_ = saved_length_;
  for (int p = 0; p < n_; ++p) pos_[static_cast<std::size_t>(tour_[static_cast<std::size_t>(p)])] = p;
}

void LocalSearch::activate(int a) {
  if (queued_[static_cast<std::size_t>(a)]) return;
  queued_[static_cast<std::size_t>(a)] = 1;
  queue_.push_back(a);
}

void LocalSearch::optimise() {
  while (queue_head_ < queue_.size()) {
    const int a = queue_[queue_head_++];
    queued_[static_cast<std::size_t>(a)] = 0;
    if (try_two_opt(a) || try_or_opt(a)) activate(a);
    if (queue_head_ > 4096 && queue_head_ * 2 > queue_.size()) {
      queue_.erase(queue_.begin(), queue_.begin() + static_cast<std::ptrdiff_t>(queue_head_));
      queue_head_ = 0;
    }
  }
  queue_.clear();
  queue_head_ = 0;
}

void LocalSearch::reverse(int i, int j) {
  int len = ((j - i) % n_ + n_) % n_ + 1;
  if (2 * len > n_) {  // reversing the complement gives the same cycle
    const int ni = j + 1, nj = i - 1;
    i = ni;
    j = nj;
    len = n_ - len;
  }
  for (int k = 0; k < len / 2; ++k) {
    const int u = at(i + k), v = at(j - k);
    put(i + k, v);
    put(j - k, u);
  }
}

// 2-opt (Croes; neighbour-list form as in Johnson-McGeoch): remove (a, b) and (c, d),
// add (a, c) and (b, d), where c is one of a's near neighbours and b, d are the
// successors (or both the predecessors) of a and c.
bool LocalSearch::try_two_opt(int a) {
  for (int dir = 0; dir < 2; ++dir) {
    const int b = dir == 0 ? next(a) : prev(a);
    const double dab = dist(a, b);
    for (int c : neighbours_[static_cast<std::size_t>(a)]) {
      const double g1 = dab - dist(a, c);
      if (g1 <= eps_) break;
      const int d = dir == 0 ? next(c) : prev(c);
      if (c == b || d == a) continue;
      const double gain = g1 + dist(c, d) - dist(b, d);
      if (gain <= eps_) continue;
      if (dir == 0)
        reverse(pos_[static_cast<std::size_t>(b)], pos_[static_cast<std::size_t>(c)]);
      else
        reverse(pos_[static_cast<std::size_t>(a)], pos_[static_cast<std::size_t>(d)]);
      length_ -= gain;
      for (int v : {b, c, d}) activate(v);
      return true;
    }
  }
  return false;
}

// Or-opt (Or, 1976): a segment s1..s2 of 1-3 nodes with a at one end, between p and
// nx, is moved between neighbouring nodes x and y, forwards or reversed.
bool LocalSearch::try_or_opt(int a) {
  for (int len = 1; len <= 3 && len + 3 <= n_; ++len) {
    for (int side = 0; side < (len == 1 ? 1 : 2); ++side) {
      const int i = side == 0 ? pos_[static_cast<std::size_t>(a)]
                              : pos_[static_cast<std::size_t>(a)] - (len - 1);
      const int s1 = at(i), s2 = at(i + len - 1), p = at(i - 1), nx = at(i + len);
      const double g1 = dist(p, s1) + dist(s2, nx) - dist(p, nx);
      if (g1 <= eps_) continue;
      auto in_segment = [&](int v) {
        return ((pos_[static_cast<std::size_t>(v)] - i) % n_ + n_) % n_ < len;
      };
      for (int e : {s1, s2}) {
        for (int c : neighbours_[static_cast<std::size_t>(e)]) {
          if (dist(e, c) >= g1 - eps_) break;
          if (in_segment(c)) continue;
          for (int which = 0; which < 2; ++which) {
            const int x = which == 0 ? c : prev(c), y = which == 0 ? next(c) : c;
            if (in_segment(x) || in_segment(y)) continue;
            // e sits next to c: after x when c == x, before y when c == y.
            const bool reversed = (e == s1) == (which == 1);
            const double added = reversed ? dist(x, s2) + dist(s1, y) : dist(x, s1) + dist(s2, y);
            const double gain = g1 + dist(x, y) - added;
            if (gain <= eps_) continue;
            move_segment(i, len, x, reversed);
            length_ -= gain;
            for (int v : {p, nx, s1, s2, x, y}) activate(v);
            return true;
          }
        }
      }
    }
  }
  return false;
}

void LocalSearch::move_segment(int i, int len, int x, bool reversed) {
  int seg[3];
  for (int t = 0; t < len; ++t) seg[t] = at(i + (reversed ? len - 1 - t : t));
  const int px = pos_[static_cast<std::size_t>(x)];
  const int f = ((px - (i + len)) % n_ + n_) % n_ + 1;  // nodes nx .. x
  const int b = n_ - len - f;                            // nodes y .. p
  if (f <= b) {  // shift nx .. x back by len, then the segment
    for (int k = 0; k < f; ++k) put(i + k, at(i + len + k));
    for (int t = 0; t < len; ++t) put(i + f + t, seg[t]);
  } else {  // shift y .. p forward by len, then the segment before them
    for (int k = 0; k < b; ++k) put(i + len - 1 - k, at(i - 1 - k));
    for (int t = 0; t < len; ++t) put(i - b + t, seg[t]);
  }
}

// The double bridge on short segments: the tour X Y Z W becomes X Z Y W for two
// consecutive segments Y and Z of 1..L nodes at a random place; three edges change
// and no segment is reversed. Short segments keep the kick local, which Johnson and
// McGeoch found works better than uniformly random cut points on larger instances.
void LocalSearch::kick(std::uint64_t& rng) {
  const int lmax = std::max(1, std::min(50, (n_ - 2) / 2));
  for (int attempt = 0; attempt < 64; ++attempt) {
    const int s = static_cast<int>(next_random(rng) % static_cast<std::uint64_t>(n_));
    const int l1 = 1 + static_cast<int>(next_random(rng) % static_cast<std::uint64_t>(lmax));
    const int l2 = 1 + static_cast<int>(next_random(rng) % static_cast<std::uint64_t>(lmax));
    const int x = at(s - 1), y1 = at(s), y2 = at(s + l1 - 1), z1 = at(s + l1),
              z2 = at(s + l1 + l2 - 1), w = at(s + l1 + l2);
    if (locked(x, y1) || locked(y2, z1) || locked(z2, w)) continue;
    std::vector<int> buf;
    buf.reserve(static_cast<std::size_t>(l1 + l2));
    for (int k = 0; k < l2; ++k) buf.push_back(at(s + l1 + k));
    for (int k = 0; k < l1; ++k) buf.push_back(at(s + k));
    for (int k = 0; k < l1 + l2; ++k) put(s + k, buf[static_cast<std::size_t>(k)]);
    length_ += dist(x, z1) + dist(z2, y1) + dist(y2, w) - dist(x, y1) - dist(y2, z1) -
               dist(z2, w);
    for (int v : {x, y1, y2, z1, z2, w}) activate(v);
    return;
  }
}

}  // namespace vantage::planning::detail
