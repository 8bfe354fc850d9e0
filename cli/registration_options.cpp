#include "registration_options.hpp"

#include <cstdio>
#include <iostream>

namespace vantage::cli {

SetByUser add_batch_registration_options(CLI::App* cmd, registration::BatchConfig& c, std::string& loss) {
  SetByUser set;
  set.pair_distance = cmd->add_option("--max-pair-distance", c.max_pair_distance,
                                      "Largest distance between two scanners for their scans to be paired "
                                      "(metres; scaled down with the rest for scans less than 20 m across)")
                          ->check(CLI::PositiveNumber)
                          ->capture_default_str();
  cmd->add_option("--neighbors", c.max_neighbors, "Partners tried per scan, nearest first (count)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--submap-neighbors", c.submap_neighbors,
                  "A scan no pair registered, or on an island, is tried once more against the union of this many "
                  "nearest registered scans (count; 0: no second try)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--min-overlap", c.icp.min_inlier_fraction,
                  "Matched fraction of a pair's source points below which it is too little overlap (0-1)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--loss", loss, "Robust loss on pose-graph edges: cauchy (after a huber start), huber or none")
      ->capture_default_str();
  cmd->add_option("--loss-scale", c.graph.loss_scale, "Where the robust loss bends (standard deviations)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  set.prior_sigma = cmd->add_option("--prior-sigma", c.graph.default_translation_sigma,
                                    "Position sigma of initial poses stored without a covariance (metres; "
                                    "scaled down like the pair distance)")
                        ->check(CLI::PositiveNumber)
                        ->capture_default_str();
  return set;
}

nlohmann::json scale_json(const registration::DataScale& s) {
  return {{"extent", s.extent}, {"spacing", s.spacing}, {"factor", s.factor}};
}

void say_scale(const registration::DataScale& s, const char* what) {
  if (s.factor >= 1) return;
  char line[256];
  std::snprintf(line, sizeof line,
                "vantage: the %s are %.3g m across with points %.3g m apart: every registration distance "
                "scaled by %.3g\n",
                what, s.extent, s.spacing, s.factor);
  std::cerr << line;
}

}  // namespace vantage::cli
