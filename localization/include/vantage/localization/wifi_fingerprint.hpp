#pragma once
// WiFi fingerprints and their nearest-neighbour matcher (seed section 4.2.4, the WiFi
// half of topological localization; issue 6).
//
// A fingerprint is the RSSI of every known access point (AP), in dBm, one column per AP;
// an AP that was not heard is kNotHeard (+100, the UJIIndoorLoc convention), and any
// value at or below WifiMatcherConfig::missing_dbm (default -105 dBm) counts as not
// heard too. The matcher is trained on labelled fingerprints (region id, x, y) and answers
// a query with its k nearest training fingerprints in signal space, a distance-weighted
// vote that gives a probability per region (summing to 1, smoothed so that no region is
// ever exactly 0 and the scores can be multiplied with another method's), and a position
// (weighted mean of the neighbours in the winning region).
//
// Signal representations and distances follow Torres-Sospedra et al., "Comprehensive
// analysis of distance and similarity measures for Wi-Fi fingerprinting indoor
// positioning systems", Expert Systems with Applications 42 (2015): with
// pos = rssi - missing_dbm (0 for not heard)
//   positive     pos
//   exponential  exp(pos / alpha) / exp(-missing_dbm / alpha), alpha = 24
//   powed        (pos / -missing_dbm)^beta (the paper's beta = e; default 2 here)
// and not heard is 0 in every representation, so a fingerprint is sparse and the search
// runs over an inverted index (AP -> rows that hear it): only the APs the query hears
// contribute anything row-specific. The defaults (powed beta = 2 + Sorensen, k = 11,
// inverse-square distance weights, smoothing 0.05) were chosen by measurement on
// UJIIndoorLoc with each phone (and each user) held out in turn (bench/README.md, "WiFi
// fingerprints"): Sorensen beat Euclidean and Manhattan in every representation.
//
// Thread-safety: a trained WifiMatcher is immutable; match() and neighbours() may be
// called from any number of threads. match_all() runs a tbb::parallel_for in the
// caller's arena (the engine's cpu arena inside a job). Results do not depend on the
// thread count: each query is computed alone, sequentially, and ties are broken by row.
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace vantage::localization {

/// RSSI of an access point that was not heard (UJIIndoorLoc writes +100).
inline constexpr float kNotHeard = 100.0f;

/// Labelled (or query) fingerprints, one row per observation.
struct FingerprintSet {
  std::size_t access_points = 0;  ///< columns per row
  std::vector<float> rssi{};      ///< rows x access_points, row-major, dBm or kNotHeard
  std::vector<int> region{};      ///< per row: region id in [0, regions), -1 = unknown
  std::vector<double> x{}, y{};   ///< per row: position in metres (site or file frame)

  std::size_t size() const noexcept { return region.size(); }
  std::span<const float> row(std::size_t i) const {
    return {rssi.data() + i * access_points, access_points};
  }
  /// Appends one row; `values` must have access_points entries.
  void add(std::span<const float> values, int region_id, double px = 0, double py = 0);
  /// Throws BadInput naming the first inconsistency (sizes, NaN, a region below -1).
  void validate() const;
};

/// Maps access-point ids (BSSIDs, simulator ids) to columns, so that observations
/// "ap, rssi" become fingerprints. Not thread-safe while ids are being added.
class WifiApTable {
 public:
  /// The column of `id`, adding a new one when `add` is true; -1 when unknown.
  int column(const std::string& id, bool add = true);
  std::size_t size() const noexcept { return ids_.size(); }
  const std::vector<std::string>& ids() const noexcept { return ids_; }
  /// A fingerprint of size() columns: the observed APs' RSSI, kNotHeard elsewhere.
  /// Unknown ids are ignored (they cannot match a trained row).
  std::vector<float> fingerprint(std::span<const std::pair<std::string, double>> observed) const;

 private:
  std::vector<std::string> ids_;
  std::unordered_map<std::string, int> columns_;
};

enum class WifiRepresentation { raw, positive, exponential, powed };
enum class WifiDistance { euclidean, manhattan, sorensen };
/// index: inverted index over heard APs (default). brute_force: every row, every AP
/// (the reference the index is tested and benchmarked against; same results).
enum class WifiSearch { index, brute_force };

const char* to_string(WifiRepresentation r) noexcept;
const char* to_string(WifiDistance d) noexcept;
/// Parses "raw", "positive", ... / "euclidean", ...; throws BadInput naming `what`.
WifiRepresentation parse_wifi_representation(const std::string& text);
WifiDistance parse_wifi_distance(const std::string& text);

struct WifiMatcherConfig {
  int k = 11;                  ///< neighbours that vote (>= 1)
  float missing_dbm = -105.0f; ///< RSSI given to APs not heard, dBm (< 0)
  WifiRepresentation representation = WifiRepresentation::powed;
  WifiDistance distance = WifiDistance::sorensen;
  /// Vote weight of a neighbour at distance d: 1 / (d + 1e-6)^weight_power
  /// (0 = plain majority vote).
  double weight_power = 2.0;
  /// Share of probability spread evenly over all regions, in [0, 1): keeps every region
  /// above 0 so that fused scores are never vetoed by one method, and makes the top
  /// probability track the hit rate (bench/README.md measures the calibration).
  double smoothing = 0.05;
  double exponential_alpha = 24.0;  ///< alpha of the exponential representation (> 0)
  /// beta of the powed representation (> 0). Torres-Sospedra et al. use e; 2 did
  /// slightly better on UJIIndoorLoc with phones or users held out (bench/README.md).
  double powed_beta = 2.0;
  WifiSearch search = WifiSearch::index;
  /// Throws BadInput naming the field that is out of range.
  void validate() const;

  /// The literature's plain baseline: 1-NN, Euclidean on raw dBm (not heard = -105).
  static WifiMatcherConfig baseline_1nn();
};

struct WifiNeighbour {
  std::uint32_t row = 0;  ///< row of the training set
  double distance = 0;    ///< in the configured representation and distance
};

struct WifiEstimate {
  bool ok = false;          ///< false: untrained matcher, or a query that heard no AP
  int heard = 0;            ///< APs the query heard (0: no evidence; the vote is flat)
  std::vector<WifiNeighbour> neighbours{};  ///< ascending distance, ties by row
  std::vector<double> region_probability{};  ///< per region id, sums to 1
  int region = -1;          ///< argmax of region_probability (lowest id on ties)
  double confidence = 0;    ///< region_probability[region]
  double x = 0, y = 0;      ///< weighted mean of the winning region's neighbours, metres
};

class WifiMatcher {
 public:
  explicit WifiMatcher(WifiMatcherConfig config = {});

  /// Trains on the rows `rows` of `set` (all rows when null; the set is copied, not
  /// referenced). Every training row needs a region in [0, regions); regions = 0 means
  /// max region + 1. Rows that hear no AP are left out (they carry no signal). Neighbour
  /// rows are rows of `set`. Throws BadInput for an invalid set or row.
  void train(const FingerprintSet& set, int regions = 0, const std::vector<std::size_t>* rows = nullptr);

  const WifiMatcherConfig& config() const noexcept { return config_; }
  int regions() const noexcept { return regions_; }
  std::size_t access_points() const noexcept { return access_points_; }
  /// Training rows in use (rows that heard at least one AP).
  std::size_t rows() const noexcept { return row_of_.size(); }

  /// The k nearest training rows of `rssi` (access_points() values), ascending distance.
  std::vector<WifiNeighbour> neighbours(std::span<const float> rssi) const;
  /// Neighbours, region vote and position of one query.
  WifiEstimate match(std::span<const float> rssi) const;
  /// Every row of `queries` (or the rows `rows`, in that order), in parallel;
  /// `cancelled` is polled between blocks (throws a Cancelled Error when it says so).
  std::vector<WifiEstimate> match_all(const FingerprintSet& queries, const std::function<bool()>& cancelled = {},
                                      const std::vector<std::size_t>* rows = nullptr) const;

  /// The vote of `neighbours` (rows of the training set, ascending distance; labels and
  /// positions from that set): probabilities, region and position. Public so that it
  /// can be checked by hand; throws BadInput for a row without a region.
  WifiEstimate vote(std::vector<WifiNeighbour> neighbours, int heard) const;

 private:
  struct Scratch;
  void transform(std::span<const float> rssi, std::vector<float>& out) const;
  std::vector<WifiNeighbour> search(std::span<const float> rssi, Scratch& s, int& heard) const;

  WifiMatcherConfig config_;
  int regions_ = 0;
  std::size_t access_points_ = 0;
  std::vector<std::uint32_t> row_of_;  ///< matcher row -> row of the set given to train()
  std::vector<float> values_;          ///< brute force only: rows x APs, transformed (0 = not heard)
  std::vector<double> sum_, sum_sq_;   ///< per matcher row: sum and sum of squares of its values
  std::vector<std::uint32_t> untouched_order_;  ///< matcher rows by ascending sum (see search)
  std::vector<int> region_;            ///< per row of the training set (all its rows)
  std::vector<double> x_, y_;          ///< per row of the training set
  std::vector<std::uint32_t> post_start_;  ///< per AP: first posting (size APs + 1)
  std::vector<std::uint32_t> post_row_;    ///< matcher rows that hear the AP
  std::vector<float> post_value_;          ///< their transformed value
};

}  // namespace vantage::localization
