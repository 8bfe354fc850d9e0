// The WiFi fingerprint matcher (seed section 4.2.4): the inverted-index search against
// a brute-force reference on random data, the weighted vote by hand, determinism at
// any thread count.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "vantage/engine/error.hpp"
#include "vantage/localization/wifi_fingerprint.hpp"

namespace vantage::localization {
namespace {

/// Sparse random fingerprints: each row hears `heard` of `aps` APs at -30..-104 dBm.
FingerprintSet random_set(std::size_t rows, std::size_t aps, int heard, int regions, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> rssi(-104, -30), pos(0, 100);
  FingerprintSet s;
  s.access_points = aps;
  std::vector<float> row(aps);
  for (std::size_t i = 0; i < rows; ++i) {
    std::fill(row.begin(), row.end(), kNotHeard);
    for (int h = 0; h < heard; ++h) row[rng() % aps] = static_cast<float>(rssi(rng));
    s.add(row, static_cast<int>(rng() % regions), pos(rng), pos(rng));
  }
  return s;
}

/// The definitions, written out once more without the matcher's code.
double reference_distance(std::span<const float> a, std::span<const float> b, const WifiMatcherConfig& c) {
  auto value = [&](float v) -> double {
    if (v > 0 || v <= c.missing_dbm) return 0;
    const double p = double(v) - double(c.missing_dbm);
    switch (c.representation) {
      case WifiRepresentation::raw:
      case WifiRepresentation::positive: return p;
      case WifiRepresentation::exponential: return std::exp(p / c.exponential_alpha) / std::exp(-c.missing_dbm / c.exponential_alpha);
      case WifiRepresentation::powed: return std::pow(p / -c.missing_dbm, c.powed_beta);
    }
    return 0;
  };
  double sq = 0, l1 = 0, sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double x = static_cast<float>(value(a[i])), y = static_cast<float>(value(b[i]));
    sq += (x - y) * (x - y);
    l1 += std::abs(x - y);
    sum += x + y;
  }
  if (c.distance == WifiDistance::euclidean) return std::sqrt(sq);
  if (c.distance == WifiDistance::manhattan) return l1;
  return sum > 0 ? l1 / sum : 0;
}

/// Index and brute force against the reference. Sparse settings make most rows share
/// no AP with a query, so the search's "untouched rows by their own sum" path decides
/// part of the k nearest.
void check_against_reference(int train_heard, int query_heard, std::size_t k, std::uint64_t seed) {
  const FingerprintSet train = random_set(700, 48, train_heard, 5, seed);
  const FingerprintSet queries = random_set(60, 48, query_heard, 5, seed + 1);
  for (auto rep : {WifiRepresentation::raw, WifiRepresentation::positive, WifiRepresentation::exponential,
                   WifiRepresentation::powed})
    for (auto dist : {WifiDistance::euclidean, WifiDistance::manhattan, WifiDistance::sorensen}) {
      if (rep == WifiRepresentation::raw && dist == WifiDistance::sorensen) continue;
      WifiMatcherConfig c;
      c.representation = rep;
      c.distance = dist;
      c.k = static_cast<int>(k);
      WifiMatcher index(c);
      c.search = WifiSearch::brute_force;
      WifiMatcher brute(c);
      index.train(train);
      brute.train(train);
      SCOPED_TRACE(std::string(to_string(rep)) + "/" + to_string(dist));
      for (std::size_t q = 0; q < queries.size(); ++q) {
        // Reference: every row by the definition, sorted by (distance, row).
        std::vector<std::pair<double, std::uint32_t>> all;
        for (std::uint32_t r = 0; r < train.size(); ++r)
          all.emplace_back(reference_distance(queries.row(q), train.row(r), c), r);
        std::sort(all.begin(), all.end());
        const WifiEstimate a = index.match(queries.row(q)), b = brute.match(queries.row(q));
        ASSERT_EQ(a.neighbours.size(), k);
        ASSERT_EQ(b.neighbours.size(), k);
        for (std::size_t i = 0; i < k; ++i) {
          EXPECT_EQ(a.neighbours[i].row, all[i].second);
          EXPECT_EQ(b.neighbours[i].row, all[i].second);
          EXPECT_NEAR(a.neighbours[i].distance, all[i].first, 1e-9 * (1 + all[i].first));
          EXPECT_NEAR(b.neighbours[i].distance, all[i].first, 1e-9 * (1 + all[i].first));
        }
        EXPECT_EQ(a.region, b.region);
        for (int r = 0; r < index.regions(); ++r)
          EXPECT_NEAR(a.region_probability[r], b.region_probability[r], 1e-9);
        EXPECT_NEAR(a.x, b.x, 1e-9);
        EXPECT_NEAR(a.y, b.y, 1e-9);
      }
    }
}

TEST(WifiMatcher, IndexSearchEqualsBruteForceOnRandomData) { check_against_reference(7, 6, 7, 1); }

TEST(WifiMatcher, IndexSearchEqualsBruteForceWhenFewRowsShareAnAp) {
  check_against_reference(2, 1, 40, 5);  // a query shares an AP with ~30 of 700 rows
}

TEST(WifiMatcher, TrainingOnRowsEqualsTrainingOnTheirCopy) {
  const FingerprintSet all = random_set(400, 32, 5, 4, 9);
  const FingerprintSet queries = random_set(30, 32, 5, 4, 10);
  std::vector<std::size_t> rows;
  FingerprintSet copy;
  copy.access_points = all.access_points;
  for (std::size_t i = 0; i < all.size(); i += 3) {
    rows.push_back(i);
    copy.add(all.row(i), all.region[i], all.x[i], all.y[i]);
  }
  WifiMatcher on_rows, on_copy;
  on_rows.train(all, 4, &rows);
  on_copy.train(copy, 4);
  std::vector<std::size_t> picked{29, 3, 17};
  const auto a = on_rows.match_all(queries, {}, &picked);
  ASSERT_EQ(a.size(), 3u);
  for (std::size_t q = 0; q < picked.size(); ++q) {
    const WifiEstimate b = on_copy.match(queries.row(picked[q]));
    ASSERT_EQ(a[q].neighbours.size(), b.neighbours.size());
    for (std::size_t i = 0; i < b.neighbours.size(); ++i) {
      EXPECT_EQ(a[q].neighbours[i].row, rows[b.neighbours[i].row]);  // rows of `all`
      EXPECT_EQ(a[q].neighbours[i].distance, b.neighbours[i].distance);
    }
    EXPECT_EQ(a[q].region_probability, b.region_probability);
    EXPECT_EQ(a[q].x, b.x);
  }
  std::vector<std::size_t> bad{400};
  EXPECT_THROW(on_rows.train(all, 4, &bad), Error);
  EXPECT_THROW(on_rows.match_all(queries, {}, &bad), Error);
}

TEST(WifiMatcher, SameResultsAtAnyThreadCount) {
  const FingerprintSet train = random_set(3000, 64, 9, 6, 3);
  const FingerprintSet queries = random_set(500, 64, 8, 6, 4);
  WifiMatcher m;
  m.train(train);
  std::vector<WifiEstimate> one, two;
  tbb::task_arena(1).execute([&] { one = m.match_all(queries); });
  tbb::task_arena(2).execute([&] { two = m.match_all(queries); });
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].region, two[i].region);
    EXPECT_EQ(one[i].region_probability, two[i].region_probability);
    EXPECT_EQ(one[i].x, two[i].x);
    ASSERT_EQ(one[i].neighbours.size(), two[i].neighbours.size());
    for (std::size_t k = 0; k < one[i].neighbours.size(); ++k) EXPECT_EQ(one[i].neighbours[k].row, two[i].neighbours[k].row);
    // match_all is match, query by query.
    const WifiEstimate single = m.match(queries.row(i));
    EXPECT_EQ(single.region_probability, one[i].region_probability);
  }
}

/// A trained matcher over 4 rows: regions 0, 1, 1, 2 at x = 0, 10, 20, 30.
WifiMatcher hand_matcher(double power, double smoothing) {
  WifiMatcherConfig c;
  c.k = 3;
  c.weight_power = power;
  c.smoothing = smoothing;
  WifiMatcher m(c);
  FingerprintSet s;
  s.access_points = 2;
  for (int i = 0; i < 4; ++i) s.add(std::vector<float>{-50.0f - i, -60.0f}, i == 0 ? 0 : (i == 3 ? 2 : 1), 10.0 * i, 1);
  m.train(s);
  return m;
}

TEST(WifiMatcher, InverseDistanceVoteByHand) {
  const WifiMatcher m = hand_matcher(1.0, 0.1);
  ASSERT_EQ(m.regions(), 3);
  // Neighbours at distances 1, 2, 4: weights 1, 1/2, 1/4 (total 1.75).
  const WifiEstimate e = m.vote({{0, 1.0}, {1, 2.0}, {2, 4.0}}, 2);
  ASSERT_TRUE(e.ok);
  const double third = 0.1 / 3;
  EXPECT_NEAR(e.region_probability[0], 0.9 * 1.0 / 1.75 + third, 1e-5);
  EXPECT_NEAR(e.region_probability[1], 0.9 * 0.75 / 1.75 + third, 1e-5);
  EXPECT_NEAR(e.region_probability[2], third, 1e-12);
  EXPECT_NEAR(std::accumulate(e.region_probability.begin(), e.region_probability.end(), 0.0), 1.0, 1e-12);
  EXPECT_EQ(e.region, 0);
  EXPECT_NEAR(e.confidence, e.region_probability[0], 1e-15);
  EXPECT_NEAR(e.x, 0.0, 1e-12);  // only the winning region's neighbour
}

TEST(WifiMatcher, MajorityVoteAndPositionByHand) {
  const WifiMatcher m = hand_matcher(0.0, 0.0);
  const WifiEstimate e = m.vote({{0, 1.0}, {1, 2.0}, {2, 4.0}}, 2);
  EXPECT_EQ(e.region, 1);  // two votes of three
  EXPECT_NEAR(e.region_probability[1], 2.0 / 3, 1e-12);
  EXPECT_NEAR(e.region_probability[2], 0.0, 1e-15);
  EXPECT_NEAR(e.x, 15.0, 1e-12);  // mean of rows 1 and 2 (x = 10, 20)
  // Inverse-square weights 1/d^2 at distances 1 and 1: a tie goes to the lower region id.
  const WifiMatcher sq = hand_matcher(2.0, 0.0);
  const WifiEstimate t = sq.vote({{3, 1.0}, {1, 1.0}}, 1);
  EXPECT_EQ(t.region, 1);
  EXPECT_NEAR(t.region_probability[1], 0.5, 1e-12);
  EXPECT_NEAR(t.region_probability[2], 0.5, 1e-12);
  EXPECT_THROW(sq.vote({{9, 1.0}}, 1), Error);
}

TEST(WifiMatcher, ExactMatchWinsAndSilentQueriesAreNotOk) {
  const WifiMatcher m = hand_matcher(1.0, 0.05);
  const WifiEstimate e = m.match(std::vector<float>{-52.0f, -60.0f});  // row 2 exactly
  ASSERT_TRUE(e.ok);
  EXPECT_EQ(e.neighbours.front().row, 2u);
  EXPECT_NEAR(e.neighbours.front().distance, 0.0, 1e-7);
  EXPECT_EQ(e.region, 1);
  EXPECT_GT(e.confidence, 0.9);
  const WifiEstimate silent = m.match(std::vector<float>{kNotHeard, -110.0f});  // -110 is below the floor
  EXPECT_FALSE(silent.ok);
  EXPECT_EQ(silent.heard, 0);
  EXPECT_EQ(silent.region, -1);
  for (double p : silent.region_probability) EXPECT_NEAR(p, 1.0 / 3, 1e-15);
  EXPECT_THROW(m.match(std::vector<float>{-50.0f}), Error);  // wrong width
}

TEST(WifiMatcher, TrainingDropsSilentRowsAndChecksLabels) {
  FingerprintSet s;
  s.access_points = 2;
  s.add(std::vector<float>{kNotHeard, kNotHeard}, 0);
  s.add(std::vector<float>{-70.0f, kNotHeard}, 1, 5, 6);
  WifiMatcher m;
  m.train(s);
  EXPECT_EQ(m.rows(), 1u);
  EXPECT_EQ(m.regions(), 2);
  const WifiEstimate e = m.match(std::vector<float>{-71.0f, kNotHeard});
  EXPECT_EQ(e.neighbours.size(), 1u);  // k = 9 > rows: all rows
  EXPECT_EQ(e.neighbours.front().row, 1u);
  EXPECT_DOUBLE_EQ(e.x, 5);
  s.region[1] = -1;
  EXPECT_THROW(m.train(s), Error);
  FingerprintSet silent;
  silent.access_points = 1;
  silent.add(std::vector<float>{kNotHeard}, 0);
  EXPECT_THROW(m.train(silent), Error);
}

TEST(WifiMatcher, ConfigValidateNamesTheField) {
  auto message = [](WifiMatcherConfig c) {
    try {
      c.validate();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  WifiMatcherConfig c;
  c.k = 0;
  EXPECT_NE(message(c).find("k must be >= 1"), std::string::npos);
  c = {};
  c.smoothing = 1;
  EXPECT_NE(message(c).find("smoothing"), std::string::npos);
  c = {};
  c.missing_dbm = 3;
  EXPECT_NE(message(c).find("missing_dbm"), std::string::npos);
  c = {};
  c.representation = WifiRepresentation::raw;
  EXPECT_NE(message(c).find("sorensen"), std::string::npos);
  EXPECT_NO_THROW(WifiMatcherConfig::baseline_1nn().validate());
  EXPECT_EQ(parse_wifi_distance("manhattan"), WifiDistance::manhattan);
  EXPECT_THROW(parse_wifi_representation("log"), Error);
}

TEST(WifiApTable, BuildsFingerprintsFromObservations) {
  WifiApTable t;
  EXPECT_EQ(t.column("aa:01"), 0);
  EXPECT_EQ(t.column("aa:02"), 1);
  EXPECT_EQ(t.column("aa:01"), 0);
  EXPECT_EQ(t.column("zz", false), -1);
  const std::vector<std::pair<std::string, double>> seen{{"aa:02", -61}, {"zz", -40}, {"aa:02", -58}};
  const auto f = t.fingerprint(seen);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0], kNotHeard);
  EXPECT_EQ(f[1], -58.0f);  // the strongest of two readings
}

}  // namespace
}  // namespace vantage::localization
