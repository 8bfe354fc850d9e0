#pragma once
// What register and batch share on the command line: the batch registration's flags, and
// how align, register and batch say that they scaled the registration to the data
// (registration/data_scale.hpp).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <string>

#include "vantage/registration/batch.hpp"
#include "vantage/registration/data_scale.hpp"

namespace vantage::cli {

/// The options whose use keeps a value from being scaled to the data.
struct SetByUser {
  CLI::Option* pair_distance = nullptr;
  CLI::Option* prior_sigma = nullptr;
};

/// --max-pair-distance, --neighbors, --submap-neighbors, --min-overlap, --loss (into
/// `loss`, parse it with registration::parse_robust_kernel), --loss-scale, --prior-sigma.
SetByUser add_batch_registration_options(CLI::App* cmd, registration::BatchConfig& config, std::string& loss);

nlohmann::json scale_json(const registration::DataScale& s);

/// A line on stderr; nothing at street scale (factor 1).
void say_scale(const registration::DataScale& s, const char* what);

}  // namespace vantage::cli
