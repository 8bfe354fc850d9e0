#pragma once
// The UJIIndoorLoc WiFi fingerprint format (Torres-Sospedra et al., "UJIIndoorLoc: A new
// multi-building and multi-floor database for WLAN fingerprint-based indoor
// localization problems", IPIN 2014) and the evaluation of a WifiMatcher on it (issue 6,
// "Real data").
//
// Format: CSV with one header line, the columns WAP001..WAPnnn (RSSI in dBm, 100 = not
// detected; the published files have 520) followed by LONGITUDE, LATITUDE (metres,
// projected), FLOOR, BUILDINGID, SPACEID, RELATIVEPOSITION, USERID, PHONEID, TIMESTAMP.
// The file may be gzip-compressed or plain (zlib reads both). A region is the pair
// (BUILDINGID, FLOOR): the published training file has 13 of them.
//
// Thread-safety: plain functions on values; evaluate_uji runs a tbb::parallel_for in the
// caller's arena.
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "vantage/localization/wifi_fingerprint.hpp"

namespace vantage::localization {

/// One UJIIndoorLoc file. fingerprints.x/y are LONGITUDE/LATITUDE; fingerprints.region
/// is -1 until uji_fingerprints() assigns ids from a UjiRegionMap.
struct UjiDataset {
  std::string path;
  std::vector<std::string> access_points{};  ///< WAP column names
  FingerprintSet fingerprints{};
  std::vector<int> building{}, floor{}, space{}, relative_position{}, user{}, phone{};
  std::vector<std::int64_t> timestamp{};
  std::size_t size() const noexcept { return building.size(); }
};

/// Reads a UJIIndoorLoc CSV (gzipped or plain). Throws BadInput naming the file, and the
/// line (and column) for a missing header column, a wrong column count, a value that is
/// not a number, or an RSSI that is neither <= 0 dBm nor 100.
UjiDataset read_ujiindoorloc(const std::string& path);

/// Region ids for (building, floor) pairs: the distinct pairs of a reference set, sorted.
struct UjiRegionMap {
  std::vector<std::pair<int, int>> keys{};  ///< id -> (building, floor)
  /// The id of (building, floor), -1 when the reference set has no such pair.
  int id(int building, int floor) const;
  int size() const noexcept { return static_cast<int>(keys.size()); }
  /// "B1F2" style names, by id.
  std::vector<std::string> names() const;
};
UjiRegionMap uji_regions(const UjiDataset& reference, const std::vector<std::size_t>* rows = nullptr);

/// The fingerprints of `rows` of `data` (all rows when null), regions from `regions`.
FingerprintSet uji_fingerprints(const UjiDataset& data, const UjiRegionMap& regions,
                                const std::vector<std::size_t>* rows = nullptr);

/// How to hold out part of one file: rows whose USERID (or PHONEID) is in `holdout`; or
/// whole groups drawn at random (seeded) until test_fraction of the rows is reached; or
/// every group in turn (leave one group out: every row is tested once, trained on the
/// other groups).
struct UjiSplitSpec {
  enum class Key { user, phone };
  Key key = Key::phone;
  std::vector<int> holdout{};  ///< group ids to test on (when not empty)
  double test_fraction = 0;    ///< (0, 1): random groups, when holdout is empty
  std::uint64_t seed = 1;
  bool leave_one_out = false;  ///< every group in turn (ignores holdout/test_fraction)
  /// Throws BadInput naming the bad field.
  void validate() const;
};
const char* to_string(UjiSplitSpec::Key k) noexcept;

struct UjiFold {
  std::vector<std::size_t> train{}, test{};
  std::vector<int> test_groups{};  ///< user or phone ids held out
};
/// The folds of `spec` over `data` (one fold unless leave_one_out). Throws BadInput for a
/// holdout group the file does not have, or a split that leaves train or test empty.
std::vector<UjiFold> uji_split(const UjiDataset& data, const UjiSplitSpec& spec);

/// Scores of a matcher over a test set (issue 6: region = building and floor right;
/// error = 2-D distance of the estimated position in the file's metres).
struct UjiScores {
  std::size_t test_rows = 0;
  double building_hit = 0, floor_hit = 0, region_hit = 0;  ///< shares of test_rows
  double mean_error_m = 0, median_error_m = 0, p75_error_m = 0;  ///< over all test rows
  double mean_confidence = 0;  ///< mean top-region probability (calibration)
  double log_loss = 0;         ///< mean -ln p(true region) (calibration, lower is better)
  std::size_t no_signal = 0;   ///< test rows that heard no AP (counted as misses)
  /// Test rows at a reference point (BUILDINGID, FLOOR, SPACEID, RELATIVEPOSITION) that the
  /// training rows also recorded, and the region hit over those: a held-out phone that
  /// was the only one at a spot cannot be matched to that spot (bench/README.md).
  std::size_t covered_rows = 0;
  double covered_region_hit = 0;
  double seconds = 0;          ///< wall time of training + matching
};

/// Trains `config` on each fold's train rows and scores its test rows; the scores are
/// pooled over folds. Region ids come from all rows of `train` (uji_regions); a test
/// row whose (building, floor) is not among them is a miss. Rows that hear no AP are
/// misses and are left out of the error statistics. Parallel over queries; `cancelled`
/// is polled.
UjiScores evaluate_uji(const UjiDataset& train, const UjiDataset& test,
                       const std::vector<UjiFold>& folds, const WifiMatcherConfig& config,
                       const std::function<bool()>& cancelled = {});
/// Separate files: train on every row of `train`, test on every row of `test`.
UjiScores evaluate_uji(const UjiDataset& train, const UjiDataset& test,
                       const WifiMatcherConfig& config,
                       const std::function<bool()>& cancelled = {});

}  // namespace vantage::localization
