#pragma once
// WiFi fingerprint evaluation on real data (issue 6, "Real data"; seed section 4.2.4):
// train a WifiMatcher on one UJIIndoorLoc file and score another, or hold out users or
// phones of one file. Jobs: "read train" and "read test" (io, in parallel), then
// "match" (cpu, parallel over queries) and, when asked, "baseline 1-NN" (cpu) on the
// same split.
#include <optional>
#include <string>

#include "vantage/engine/engine.hpp"
#include "vantage/localization/wifi_ujiindoorloc.hpp"

namespace vantage::jobs {

struct WifiEvalRequest {
  std::string train_path;  ///< UJIIndoorLoc CSV (gzipped or plain)
  std::string test_path;   ///< another file to score; empty: split train_path by `split`
  std::optional<localization::UjiSplitSpec> split;  ///< required when test_path is empty
  localization::WifiMatcherConfig config{};
  bool baseline = false;   ///< also score WifiMatcherConfig::baseline_1nn() on the same split
  /// Throws BadInput when neither or both of test_path and split are given.
  void validate() const;
};

struct WifiEvalResult {
  bool ok = false;  ///< true once every job succeeded
  localization::UjiScores method{};
  std::optional<localization::UjiScores> baseline{};
  std::size_t folds = 0;
  std::size_t train_rows = 0;  ///< training rows per fold (mean over folds)
  int regions = 0;             ///< (building, floor) classes in the training rows
  std::string split;           ///< e.g. "phone 13 held out of FILE", "separate file FILE"
  RunReport report{};
};

WifiEvalResult wifi_eval(Engine& engine, const WifiEvalRequest& request, const RunOptions& options = {});

}  // namespace vantage::jobs
