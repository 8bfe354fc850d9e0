#pragma once
// Candidates for the set-cover tests: one from its pieces, and random ones.
#include <random>
#include <vector>

#include "vantage/planning/set_cover.hpp"

namespace vantage::test {

inline planning::Candidate cand(std::vector<planning::EdgePiece> pieces) {
  planning::Candidate c;
  planning::normalize_pieces(pieces);
  c.pieces = std::move(pieces);
  c.visible_length = planning::total_length(c.pieces);
  return c;
}

/// `count` candidates of `pieces` random pieces each, on edges 0..edges-1 within [0, length].
inline std::vector<planning::Candidate> random_candidates(std::mt19937_64& rng, int count, int pieces, std::uint32_t edges,
                                                          double length) {
  std::uniform_real_distribution<double> u(0, length);
  std::uniform_int_distribution<std::uint32_t> edge(0, edges - 1);
  std::vector<planning::Candidate> out;
  for (int i = 0; i < count; ++i) {
    std::vector<planning::EdgePiece> ps;
    for (int k = 0; k < pieces; ++k) {
      const double a = u(rng), b = u(rng);
      ps.push_back({edge(rng), std::min(a, b), std::max(a, b)});
    }
    out.push_back(cand(ps));
  }
  return out;
}

}  // namespace vantage::test
