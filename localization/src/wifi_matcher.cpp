// k-nearest-neighbour matching of WiFi fingerprints with a distance-weighted region
// vote (seed section 4.2.4; wifi_fingerprint.hpp explains the representations).
//
// Search: every representation maps "not heard" to 0, so with q the query and t a
// training row (both >= 0)
//   euclidean^2 = sum q^2 + sum t^2 - 2 sum_{both heard} q t
//   manhattan   = sum q + sum t - 2 sum_{both heard} min(q, t)
//   sorensen    = manhattan / (sum q + sum t)
// The per-row sums are precomputed; the cross term only involves APs the query hears,
// accumulated from an inverted index (AP -> rows hearing it, rows ascending). Rows that
// share no AP with the query are ranked by their own sum alone. A UJIIndoorLoc query
// hears about 16 of 520 APs and shares one with about a quarter of the rows, so it
// costs ~16 posting lists and those rows instead of rows x 520: 0.1 ms against 4.6 ms
// for a vectorised dense scan of 15,421 rows (bench/README.md, "WiFi fingerprints").
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "vantage/engine/error.hpp"
#include "vantage/localization/wifi_fingerprint.hpp"

namespace vantage::localization {

struct WifiMatcher::Scratch {
  std::vector<double> acc;              ///< per row: cross term; all 0 between queries
  std::vector<std::uint32_t> touched;   ///< rows sharing an AP with the query
  std::vector<float> query;             ///< transformed query, dense
  std::vector<std::pair<std::uint32_t, float>> heard;  ///< (AP, value) the query hears
};

namespace {

/// (distance, row) lexicographic order: ties go to the lower row, whatever order the
/// rows are offered in.
bool before(double d, std::uint32_t row, const WifiNeighbour& n) {
  return d < n.distance || (d == n.distance && row < n.row);
}

/// Keeps the k smallest (distance, row) pairs offered, sorted.
class TopK {
 public:
  explicit TopK(std::size_t k) : k_(k) { items_.reserve(k + 1); }
  bool full() const { return items_.size() == k_; }
  double worst() const { return items_.back().distance; }
  void offer(double d, std::uint32_t row) {
    if (full() && !before(d, row, items_.back())) return;
    auto it = std::upper_bound(items_.begin(), items_.end(), WifiNeighbour{row, d},
                               [](const WifiNeighbour& a, const WifiNeighbour& b) { return before(a.distance, a.row, b); });
    items_.insert(it, WifiNeighbour{row, d});
    if (items_.size() > k_) items_.pop_back();
  }
  std::vector<WifiNeighbour> take() { return std::move(items_); }

 private:
  std::size_t k_;
  std::vector<WifiNeighbour> items_;
};

}  // namespace

WifiMatcher::WifiMatcher(WifiMatcherConfig config) : config_(config) { config_.validate(); }

void WifiMatcher::transform(std::span<const float> rssi, std::vector<float>& out) const {
  const double floor = config_.missing_dbm;
  const double alpha = config_.exponential_alpha, beta = config_.powed_beta;
  const double exp_norm = std::exp(-floor / alpha);
  out.resize(rssi.size());
  for (std::size_t a = 0; a < rssi.size(); ++a) {
    const double v = rssi[a];
    // Not heard: kNotHeard, any positive value (no real RSSI is above 0 dBm) or at/below
    // the floor. Raw dBm is stored shifted by the floor: Euclidean and Manhattan
    // distances do not change under a common shift, and 0 stays "not heard".
    if (!(v <= 0) || v <= floor) {
      out[a] = 0;
      continue;
    }
    const double pos = v - floor;
    double t = pos;
    switch (config_.representation) {
      case WifiRepresentation::raw:
      case WifiRepresentation::positive: t = pos; break;
      case WifiRepresentation::exponential: t = std::exp(pos / alpha) / exp_norm; break;
      case WifiRepresentation::powed: t = std::pow(pos / -floor, beta); break;
    }
    out[a] = static_cast<float>(t);
  }
}

void WifiMatcher::train(const FingerprintSet& set, int regions, const std::vector<std::size_t>* rows) {
  set.validate();
  const std::size_t used = rows ? rows->size() : set.size();
  auto row_at = [&](std::size_t k) { return rows ? (*rows)[k] : k; };
  int max_region = -1;
  for (std::size_t k = 0; k < used; ++k) {
    if (row_at(k) >= set.size()) throw bad_input("training row " + std::to_string(row_at(k)) + " is not in the set");
    max_region = std::max(max_region, set.region[row_at(k)]);
  }
  if (regions <= 0) regions = max_region + 1;
  for (std::size_t k = 0; k < used; ++k)
    if (const int r = set.region[row_at(k)]; r < 0 || r >= regions)
      throw bad_input("training fingerprint " + std::to_string(row_at(k)) + " has region " + std::to_string(r) +
                      ", outside [0, " + std::to_string(regions) + ")");
  regions_ = regions;
  access_points_ = set.access_points;
  row_of_.clear();
  values_.clear();
  sum_.clear();
  sum_sq_.clear();
  region_.clear();
  x_.clear();
  y_.clear();
  const bool dense = config_.search == WifiSearch::brute_force;
  if (dense) values_.reserve(used * access_points_);
  std::vector<float> t;
  std::vector<std::uint32_t> count(access_points_ + 1, 0);
  // The heard entries of the rows kept, row by row, for the index pass below.
  std::vector<std::pair<std::uint32_t, float>> heard;
  std::vector<std::uint32_t> heard_start{0};
  for (std::size_t k = 0; k < used; ++k) {
    const std::size_t i = row_at(k);
    transform(set.row(i), t);
    double s = 0, s2 = 0;
    for (float v : t) {
      s += v;
      s2 += double(v) * v;
    }
    if (s == 0) continue;  // hears nothing: no signal to match
    row_of_.push_back(static_cast<std::uint32_t>(i));
    sum_.push_back(s);
    sum_sq_.push_back(s2);
    for (std::size_t a = 0; a < t.size(); ++a)
      if (t[a] != 0) {
        ++count[a + 1];
        heard.emplace_back(static_cast<std::uint32_t>(a), t[a]);
      }
    heard_start.push_back(static_cast<std::uint32_t>(heard.size()));
    if (dense) values_.insert(values_.end(), t.begin(), t.end());
  }
  if (row_of_.empty()) throw bad_input("no training fingerprint hears any access point");
  region_ = set.region;
  x_ = set.x;
  y_ = set.y;
  post_start_.assign(access_points_ + 1, 0);
  for (std::size_t a = 0; a < access_points_; ++a) post_start_[a + 1] = post_start_[a] + count[a + 1];
  post_row_.assign(post_start_.back(), 0);
  post_value_.assign(post_start_.back(), 0);
  std::vector<std::uint32_t> fill(post_start_.begin(), post_start_.end() - 1);
  for (std::uint32_t r = 0; r < row_of_.size(); ++r)
    for (std::uint32_t h = heard_start[r]; h < heard_start[r + 1]; ++h) {
      const auto [a, v] = heard[h];
      post_row_[fill[a]] = r;
      post_value_[fill[a]++] = v;
    }
  // Rows sharing no AP with a query have a distance that depends on their own sums
  // only: visiting them in ascending order of that sum lets the search stop early.
  untouched_order_.resize(row_of_.size());
  for (std::uint32_t r = 0; r < row_of_.size(); ++r) untouched_order_[r] = r;
  if (config_.distance != WifiDistance::sorensen) {  // Sorensen: all 1, row order
    const std::vector<double>& key = config_.distance == WifiDistance::euclidean ? sum_sq_ : sum_;
    std::sort(untouched_order_.begin(), untouched_order_.end(),
              [&key](std::uint32_t a, std::uint32_t b) { return key[a] < key[b] || (key[a] == key[b] && a < b); });
  }
}

std::vector<WifiNeighbour> WifiMatcher::search(std::span<const float> rssi, Scratch& s, int& heard) const {
  if (rssi.size() != access_points_)
    throw bad_input("query fingerprint has " + std::to_string(rssi.size()) + " values, the matcher was trained on " +
                    std::to_string(access_points_) + " access points");
  transform(rssi, s.query);
  s.heard.clear();
  double sq = 0, sq2 = 0;
  for (std::size_t a = 0; a < s.query.size(); ++a)
    if (float v = s.query[a]; v != 0) {
      s.heard.emplace_back(static_cast<std::uint32_t>(a), v);
      sq += v;
      sq2 += double(v) * v;
    }
  heard = static_cast<int>(s.heard.size());
  const std::size_t n = row_of_.size();
  TopK top(std::min<std::size_t>(static_cast<std::size_t>(config_.k), n));
  const WifiDistance dist = config_.distance;
  if (config_.search == WifiSearch::brute_force) {
    // The reference: every AP of every row, straight from the definitions.
    for (std::uint32_t r = 0; r < n; ++r) {
      const float* t = values_.data() + std::size_t(r) * access_points_;
      double num = 0, den = 0;
      for (std::size_t a = 0; a < access_points_; ++a) {
        const double diff = double(s.query[a]) - t[a];
        if (dist == WifiDistance::euclidean) {
          num += diff * diff;
        } else {
          num += std::abs(diff);
          den += double(s.query[a]) + t[a];
        }
      }
      double d = num;
      if (dist == WifiDistance::euclidean) d = std::sqrt(num);
      if (dist == WifiDistance::sorensen) d = den > 0 ? num / den : 0;
      top.offer(d, r);
    }
    return top.take();
  }
  // Cross terms of the rows that share an AP with the query (every term is > 0, so
  // acc == 0 means "not touched yet").
  if (s.acc.size() != n) s.acc.assign(n, 0.0);
  s.touched.clear();
  const bool dot = dist == WifiDistance::euclidean;
  for (const auto& [a, q] : s.heard)
    for (std::uint32_t p = post_start_[a]; p < post_start_[a + 1]; ++p) {
      const std::uint32_t r = post_row_[p];
      if (s.acc[r] == 0) s.touched.push_back(r);
      s.acc[r] += dot ? double(q) * post_value_[p] : std::min(double(q), double(post_value_[p]));
    }
  auto distance = [&](std::uint32_t r, double c) {
    switch (dist) {
      case WifiDistance::euclidean: return std::sqrt(std::max(0.0, sq2 + sum_sq_[r] - 2 * c));
      case WifiDistance::manhattan: return std::max(0.0, sq + sum_[r] - 2 * c);
      case WifiDistance::sorensen: {
        const double den = sq + sum_[r];
        return den > 0 ? std::max(0.0, den - 2 * c) / den : 0.0;
      }
    }
    return 0.0;
  };
  for (std::uint32_t r : s.touched) top.offer(distance(r, s.acc[r]), r);
  // The rest, in ascending order of their distance (a monotone function of their sum):
  // once one is farther than the k-th best, all later ones are too.
  for (std::uint32_t r : untouched_order_) {
    if (s.acc[r] != 0) continue;
    const double d = distance(r, 0.0);
    if (top.full() && d > top.worst()) break;
    top.offer(d, r);
  }
  for (std::uint32_t r : s.touched) s.acc[r] = 0;
  return top.take();
}

std::vector<WifiNeighbour> WifiMatcher::neighbours(std::span<const float> rssi) const {
  if (row_of_.empty()) return {};
  Scratch s;
  int heard = 0;
  auto out = search(rssi, s, heard);
  for (auto& nb : out) nb.row = row_of_[nb.row];
  return out;
}

WifiEstimate WifiMatcher::vote(std::vector<WifiNeighbour> neighbours, int heard) const {
  WifiEstimate e;
  e.heard = heard;
  if (regions_ <= 0) return e;
  e.region_probability.assign(regions_, 1.0 / regions_);
  if (heard == 0 || neighbours.empty()) return e;  // no evidence: flat, not ok
  for (const auto& nb : neighbours)
    if (nb.row >= region_.size() || region_[nb.row] < 0 || region_[nb.row] >= regions_)
      throw bad_input("neighbour row " + std::to_string(nb.row) + " is not a labelled training row");
  // Distance-weighted vote (weighted kNN; Torres-Sospedra et al. 2015 use 1/d). The
  // weights are normalised, so the vote does not depend on the distance's scale; the
  // smoothing share is spread evenly so that no region is ever exactly 0.
  std::vector<double> w(neighbours.size());
  double total = 0;
  for (std::size_t i = 0; i < neighbours.size(); ++i) {
    w[i] = config_.weight_power == 0 ? 1.0 : std::pow(neighbours[i].distance + 1e-6, -config_.weight_power);
    total += w[i];
  }
  const double s = config_.smoothing;
  for (double& p : e.region_probability) p = s / regions_;
  for (std::size_t i = 0; i < neighbours.size(); ++i)
    e.region_probability[region_[neighbours[i].row]] += (1 - s) * w[i] / total;
  e.region = static_cast<int>(std::max_element(e.region_probability.begin(), e.region_probability.end()) -
                              e.region_probability.begin());
  e.confidence = e.region_probability[e.region];
  // Position: weighted mean of the neighbours that voted for the winner (averaging across
  // regions would put the estimate between buildings).
  double wx = 0, wy = 0, ws = 0;
  for (std::size_t i = 0; i < neighbours.size(); ++i)
    if (region_[neighbours[i].row] == e.region) {
      wx += w[i] * x_[neighbours[i].row];
      wy += w[i] * y_[neighbours[i].row];
      ws += w[i];
    }
  e.x = wx / ws;
  e.y = wy / ws;
  e.neighbours = std::move(neighbours);
  e.ok = true;
  return e;
}

WifiEstimate WifiMatcher::match(std::span<const float> rssi) const {
  if (row_of_.empty()) return {};
  Scratch s;
  int heard = 0;
  auto nb = search(rssi, s, heard);
  for (auto& n : nb) n.row = row_of_[n.row];
  return vote(std::move(nb), heard);
}

std::vector<WifiEstimate> WifiMatcher::match_all(const FingerprintSet& queries, const std::function<bool()>& cancelled,
                                                 const std::vector<std::size_t>* rows) const {
  if (queries.access_points != access_points_)
    throw bad_input("query set has " + std::to_string(queries.access_points) +
                    " access points, the matcher was trained on " + std::to_string(access_points_));
  const std::size_t count = rows ? rows->size() : queries.size();
  if (rows)
    for (std::size_t i : *rows)
      if (i >= queries.size()) throw bad_input("query row " + std::to_string(i) + " is not in the set");
  std::vector<WifiEstimate> out(count);
  if (row_of_.empty()) return out;
  std::atomic<bool> stop{false};
  // Each query is computed alone and written to its own slot: the result does not
  // depend on how TBB splits the range.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 16),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      if (stop.load(std::memory_order_relaxed) || (cancelled && cancelled())) {
                        stop = true;
                        return;
                      }
                      Scratch s;
                      for (std::size_t i = range.begin(); i != range.end(); ++i) {
                        int heard = 0;
                        auto nb = search(queries.row(rows ? (*rows)[i] : i), s, heard);
                        for (auto& n : nb) n.row = row_of_[n.row];
                        out[i] = vote(std::move(nb), heard);
                      }
                    });
  if (stop) throw Error(ErrorKind::Cancelled, "WiFi fingerprint matching cancelled");
  return out;
}

}  // namespace vantage::localization
