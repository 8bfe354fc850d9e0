// Tests of the TSP solver (tsp.hpp): Held-Karp against brute force, the heuristic
// against Held-Karp, TSPLIB optima, determinism across thread counts, the reader.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "test_support.hpp"
#include "vantage/engine/engine.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/planning/tsp.hpp"

namespace vantage::planning {
namespace {

DistanceMatrix random_euclidean(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 100);
  std::vector<double> x(n), y(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = u(rng), y[i] = u(rng);
  DistanceMatrix d(n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) d.set(i, j, std::hypot(x[i] - x[j], y[i] - y[j]));
  return d;
}

double brute_force(const DistanceMatrix& d, bool closed) {
  std::vector<std::size_t> order(d.size());
  std::iota(order.begin(), order.end(), 0);
  double best = tour_length(d, order, closed);
  while (std::next_permutation(order.begin() + 1, order.end()))
    best = std::min(best, tour_length(d, order, closed));
  return best;
}

bool is_permutation_from_zero(const std::vector<std::size_t>& order, std::size_t n) {
  std::vector<std::size_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < n; ++i)
    if (sorted.size() != n || sorted[i] != i) return false;
  return !order.empty() && order.front() == 0;
}

TEST(TspExact, HeldKarpMatchesBruteForceUpToEightNodes) {
  for (std::size_t n = 1; n <= 8; ++n)
    for (std::uint64_t seed = 1; seed <= 3; ++seed)
      for (bool closed : {true, false}) {
        const DistanceMatrix d = random_euclidean(n, seed * 31 + n);
        const TspResult r = held_karp(d, closed);
        ASSERT_TRUE(r.success);
        EXPECT_TRUE(is_permutation_from_zero(r.order, n));
        EXPECT_NEAR(r.length, brute_force(d, closed), 1e-9) << "n " << n << " closed " << closed;
        EXPECT_NEAR(r.length, tour_length(d, r.order, closed), 1e-9);
      }
}

TEST(TspExact, HeldKarpRejectsMoreThanSixteenNodes) {
  EXPECT_THROW(held_karp(random_euclidean(17, 1), true), Error);
}

TEST(TspHeuristic, FindsTheOptimumOnRandomInstancesUpToTwelveNodes) {
  for (std::size_t n = 8; n <= 12; ++n)
    for (std::uint64_t seed = 1; seed <= 4; ++seed)
      for (bool closed : {true, false}) {
        const DistanceMatrix d = random_euclidean(n, seed * 97 + n);
        TspConfig config;
        config.closed = closed;
        config.seed = seed;
        config.exact_max_nodes = 0;  // force the heuristic
        const TspResult r = solve_tsp(d, config);
        ASSERT_TRUE(r.success);
        EXPECT_FALSE(r.exact);
        EXPECT_TRUE(is_permutation_from_zero(r.order, n));
        EXPECT_NEAR(r.length, held_karp(d, closed).length, 1e-9)
            << "n " << n << " seed " << seed << " closed " << closed;
      }
}

TEST(TspHeuristic, OpenTourStartsAtNodeZeroAndBeatsNearestNeighbour) {
  const DistanceMatrix d = random_euclidean(200, 5);
  TspConfig config;
  config.closed = false;
  const TspResult r = solve_tsp(d, config);
  ASSERT_TRUE(is_permutation_from_zero(r.order, 200));
  EXPECT_NEAR(r.length, tour_length(d, r.order, false), 1e-6);
  EXPECT_LT(r.length, r.construction_length);
  EXPECT_LE(r.length, r.local_search_length);
}

TEST(TspHeuristic, SameTourAtOneTwoAndFourThreads) {
  const DistanceMatrix d = random_euclidean(150, 11);
  std::vector<std::vector<std::size_t>> tours;
  for (int threads : {1, 2, 4}) {
    Engine engine(EngineConfig{.threads = threads});
    TspConfig config;
    config.restarts = 4;
    config.seed = 3;
    TspResult r;
    engine.execute([&] { r = solve_tsp(d, config); });
    tours.push_back(r.order);
  }
  EXPECT_EQ(tours[0], tours[1]);
  EXPECT_EQ(tours[0], tours[2]);
}

TEST(TspHeuristic, DifferentSeedsStillGiveValidTours) {
  const DistanceMatrix d = random_euclidean(60, 2);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    TspConfig config;
    config.seed = seed;
    const TspResult r = solve_tsp(d, config);
    EXPECT_TRUE(is_permutation_from_zero(r.order, 60));
  }
}

TEST(TspConfigTest, ValidateNamesTheField) {
  TspConfig c;
  c.restarts = 0;
  try {
    c.validate();
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("restarts"), std::string::npos);
  }
}

struct TsplibCase {
  const char* file;
  long optimum;
};
const TsplibCase kTsplib[] = {{"tsplib/eil51.tsp", 426}, {"tsplib/berlin52.tsp", 7542},
                              {"tsplib/kroA100.tsp", 21282}};

TEST(TspTsplib, WithinOnePercentUnderOneSecond) {
  for (const TsplibCase& c : kTsplib) {
    std::string path;
    VANTAGE_REQUIRE_SHARED(path, c.file);
    const TsplibInstance inst = read_tsplib(path);
    TspConfig config;
    config.time_limit_s = 1.0;
    config.kicks = 100000;  // the time limit is what stops it here
    const TspResult r = solve_tsp(inst.distances(), config);
    EXPECT_LE(r.length, 1.01 * c.optimum) << c.file;
    EXPECT_GE(r.length, c.optimum) << c.file;
    EXPECT_LT(r.time_s, 1.5) << c.file;
  }
}

// The "within 0.5 % on average given 5 s" with a deterministic budget instead
// of the clock, so the suite stays fast and the result does not depend on the machine's
// load: 8 restarts of 4,000 kicks per instance (about 0.4 s for all three on 2 cores;
// the default budget already reaches all three optima, bench/README.md "Tour").
TEST(TspTsplib, WithinHalfPercentOnAverageWithALargerBudget) {
  double gap_sum = 0;
  for (const TsplibCase& c : kTsplib) {
    std::string path;
    VANTAGE_REQUIRE_SHARED(path, c.file);
    TspConfig config;
    config.restarts = 8;
    config.kicks = 4000;
    const TspResult r = solve_tsp(read_tsplib(path).distances(), config);
    gap_sum += (r.length - c.optimum) / c.optimum;
  }
  EXPECT_LE(gap_sum / 3, 0.005);
}

TEST(TspTsplib, DistancesAreTsplibNint) {
  std::string path;
  VANTAGE_REQUIRE_SHARED(path, "tsplib/eil51.tsp");
  const TsplibInstance inst = read_tsplib(path);
  ASSERT_EQ(inst.x.size(), 51u);
  EXPECT_EQ(inst.name, "eil51");
  const DistanceMatrix d = inst.distances();
  EXPECT_EQ(d(0, 1), std::nearbyint(std::hypot(inst.x[0] - inst.x[1], inst.y[0] - inst.y[1])));
}

std::string reader_error(const std::string& text) {
  test::TempDir dir;
  const std::string path = dir.file("bad.tsp");
  test::write_text(path, text);
  try {
    read_tsplib(path);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("bad.tsp"), std::string::npos) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return {};
}

TEST(TspTsplib, ReaderErrorsNameFileLineAndFault) {
  const std::string head = "NAME : t\nTYPE : TSP\nDIMENSION : 3\nEDGE_WEIGHT_TYPE : EUC_2D\n";
  EXPECT_NE(reader_error(head + "NODE_COORD_SECTION\n1 0 0\n2 1 x\n3 2 2\nEOF\n").find(":7:"),
            std::string::npos);
  EXPECT_NE(reader_error("NAME : t\nTYPE : TSP\nDIMENSION : 3\nEDGE_WEIGHT_TYPE : GEO\n")
                .find("EDGE_WEIGHT_TYPE GEO is not supported"),
            std::string::npos);
  EXPECT_NE(reader_error(head + "NODE_COORD_SECTION\n1 0 0\n2 1 1\nEOF\n").find("node 3"),
            std::string::npos);
  EXPECT_NE(reader_error(head + "NODE_COORD_SECTION\n1 0 0\n7 1 1\n3 2 2\n").find("node 7"),
            std::string::npos);
  EXPECT_NE(reader_error("NAME : t\nDIMENSION : many\n").find("DIMENSION"), std::string::npos);
  EXPECT_NE(reader_error("TYPE : ATSP\n").find("ATSP"), std::string::npos);
}

// Issue 17: DIMENSION up to 100,000 made a dense 100,000^2 matrix (std::bad_alloc,
// exit 1), and ">> id" read the node number "1.5" as node 1 at x = 0.5.
TEST(TspTsplib, DimensionIsBoundedByTheDenseMatrixAndNodeNumbersAreWhole) {
  EXPECT_NE(reader_error("NAME : t\nTYPE : TSP\nDIMENSION : 100000\nEDGE_WEIGHT_TYPE : EUC_2D\n")
                .find("bad.tsp:3: DIMENSION must be an integer in [1, 10000] (the dense distance matrix's limit)"),
            std::string::npos);
  const std::string head = "NAME : t\nTYPE : TSP\nDIMENSION : 2\nEDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n";
  EXPECT_NE(reader_error(head + "1.5 2\n2 1 1\nEOF\n").find("bad.tsp:6: expected 'node x y'"), std::string::npos);
  EXPECT_NE(reader_error(head + "1.5 2 3\n2 1 1\nEOF\n").find("bad.tsp:6: node number '1.5' is not a whole number"),
            std::string::npos);
  EXPECT_NE(reader_error(head + "1e0 2 3\n2 1 1\nEOF\n").find("node number '1e0'"), std::string::npos);
  EXPECT_NE(reader_error(head + "99999999999999999999 2 3\n2 1 1\nEOF\n").find("not a whole number"),
            std::string::npos);
}

TEST(TspTsplib, DenseMatrixBeyondItsLimitIsBadInput) {
  try {
    DistanceMatrix d(DistanceMatrix::kMaxNodes + 1);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("10001 nodes are too many for a dense distance matrix (at most 10000"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(DistanceMatrix(3).size(), 3u);
}

}  // namespace
}  // namespace vantage::planning
