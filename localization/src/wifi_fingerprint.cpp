// Fingerprint sets, the AP table and the matcher's configuration (wifi_fingerprint.hpp).
#include <cmath>
#include <string>

#include "vantage/engine/error.hpp"
#include "vantage/localization/wifi_fingerprint.hpp"

namespace vantage::localization {

void FingerprintSet::add(std::span<const float> values, int region_id, double px, double py) {
  if (values.size() != access_points)
    throw bad_input("fingerprint has " + std::to_string(values.size()) + " values, the set has " +
                    std::to_string(access_points) + " access points");
  rssi.insert(rssi.end(), values.begin(), values.end());
  region.push_back(region_id);
  x.push_back(px);
  y.push_back(py);
}

void FingerprintSet::validate() const {
  const std::size_t n = region.size();
  if (x.size() != n || y.size() != n)
    throw bad_input("fingerprint set: x, y and region must have one entry per row");
  if (rssi.size() != n * access_points)
    throw bad_input("fingerprint set: rssi must have rows x access_points values");
  for (std::size_t i = 0; i < n; ++i) {
    if (region[i] < -1) throw bad_input("fingerprint set: row " + std::to_string(i) + " has region below -1");
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
      throw bad_input("fingerprint set: row " + std::to_string(i) + " has a non-finite position");
  }
  for (std::size_t i = 0; i < rssi.size(); ++i)
    if (std::isnan(rssi[i]))
      throw bad_input("fingerprint set: row " + std::to_string(i / access_points) + ", access point " +
                      std::to_string(i % access_points) + " is NaN");
}

int WifiApTable::column(const std::string& id, bool add) {
  if (auto it = columns_.find(id); it != columns_.end()) return it->second;
  if (!add) return -1;
  const int c = static_cast<int>(ids_.size());
  ids_.push_back(id);
  columns_.emplace(id, c);
  return c;
}

std::vector<float> WifiApTable::fingerprint(std::span<const std::pair<std::string, double>> observed) const {
  std::vector<float> out(ids_.size(), kNotHeard);
  for (const auto& [id, rssi] : observed) {
    auto it = columns_.find(id);
    // Keeps the strongest reading when an AP is listed twice (two channels, two scans).
    if (it != columns_.end() && (out[it->second] == kNotHeard || rssi > out[it->second]))
      out[it->second] = static_cast<float>(rssi);
  }
  return out;
}

const char* to_string(WifiRepresentation r) noexcept {
  switch (r) {
    case WifiRepresentation::raw: return "raw";
    case WifiRepresentation::positive: return "positive";
    case WifiRepresentation::exponential: return "exponential";
    case WifiRepresentation::powed: return "powed";
  }
  return "?";
}

const char* to_string(WifiDistance d) noexcept {
  switch (d) {
    case WifiDistance::euclidean: return "euclidean";
    case WifiDistance::manhattan: return "manhattan";
    case WifiDistance::sorensen: return "sorensen";
  }
  return "?";
}

WifiRepresentation parse_wifi_representation(const std::string& text) {
  for (auto r : {WifiRepresentation::raw, WifiRepresentation::positive, WifiRepresentation::exponential,
                 WifiRepresentation::powed})
    if (text == to_string(r)) return r;
  throw bad_input("representation must be raw, positive, exponential or powed, got '" + text + "'");
}

WifiDistance parse_wifi_distance(const std::string& text) {
  for (auto d : {WifiDistance::euclidean, WifiDistance::manhattan, WifiDistance::sorensen})
    if (text == to_string(d)) return d;
  throw bad_input("distance must be euclidean, manhattan or sorensen, got '" + text + "'");
}

void WifiMatcherConfig::validate() const {
  if (k < 1) throw bad_input("WifiMatcherConfig.k must be >= 1, got " + std::to_string(k));
  if (!(missing_dbm < 0) || !std::isfinite(missing_dbm))
    throw bad_input("WifiMatcherConfig.missing_dbm must be a negative dBm value");
  if (!(weight_power >= 0) || !std::isfinite(weight_power))
    throw bad_input("WifiMatcherConfig.weight_power must be >= 0");
  if (!(smoothing >= 0 && smoothing < 1)) throw bad_input("WifiMatcherConfig.smoothing must be in [0, 1)");
  if (!(exponential_alpha > 0) || !std::isfinite(exponential_alpha))
    throw bad_input("WifiMatcherConfig.exponential_alpha must be > 0");
  if (!(powed_beta > 0) || !std::isfinite(powed_beta)) throw bad_input("WifiMatcherConfig.powed_beta must be > 0");
  // Sorensen (Bray-Curtis) divides by the sum of both fingerprints: it needs values >= 0.
  if (representation == WifiRepresentation::raw && distance == WifiDistance::sorensen)
    throw bad_input("WifiMatcherConfig.distance sorensen needs a non-negative representation "
                    "(positive, exponential or powed), not raw");
}

WifiMatcherConfig WifiMatcherConfig::baseline_1nn() {
  WifiMatcherConfig c;
  c.k = 1;
  c.representation = WifiRepresentation::raw;
  c.distance = WifiDistance::euclidean;
  c.weight_power = 0;
  c.smoothing = 0.05;
  return c;
}

}  // namespace vantage::localization
