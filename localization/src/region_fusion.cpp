// Log-linear fusion of per-region probabilities (see region_fusion.hpp).
#include "vantage/localization/region_fusion.hpp"

#include <algorithm>
#include <cmath>

#include "vantage/engine/error.hpp"

namespace vantage::localization {

void FusionConfig::validate() const {
  if (!(image_weight >= 0) || !std::isfinite(image_weight)) throw bad_input("fusion image_weight must be finite and >= 0");
  if (!(wifi_weight >= 0) || !std::isfinite(wifi_weight)) throw bad_input("fusion wifi_weight must be finite and >= 0");
  if (image_weight == 0 && wifi_weight == 0) throw bad_input("fusion image_weight and wifi_weight cannot both be 0");
  if (!(floor > 0) || !(floor < 1)) throw bad_input("fusion floor must be in (0, 1)");
}

RegionScores fuse_regions(const std::vector<double>& image, const std::vector<double>& wifi, const FusionConfig& c) {
  c.validate();
  if (image.size() != wifi.size() || image.empty())
    throw bad_input("fusion needs the same, non-zero number of regions from both methods (image " +
                    std::to_string(image.size()) + ", wifi " + std::to_string(wifi.size()) + ")");
  RegionScores s;
  s.probability.resize(image.size());
  // In logs, shifted by the maximum, so that tiny products do not underflow.
  double top = -1e300;
  for (std::size_t r = 0; r < image.size(); ++r) {
    s.probability[r] = c.image_weight * std::log(std::max(image[r], c.floor)) +
                       c.wifi_weight * std::log(std::max(wifi[r], c.floor));
    top = std::max(top, s.probability[r]);
  }
  double total = 0;
  for (double& p : s.probability) total += (p = std::exp(p - top));
  for (double& p : s.probability) p /= total;
  finish_scores(s);
  return s;
}

FusionFit learn_fusion_weights(const std::vector<std::vector<double>>& image,
                               const std::vector<std::vector<double>>& wifi, const std::vector<int>& truth,
                               double floor) {
  if (image.size() != wifi.size() || image.size() != truth.size())
    throw bad_input("fusion cross-validation needs one image and one WiFi score per query");
  FusionFit best;
  best.accuracy = -1;
  double best_spread = 1e300;
  for (int ia = 0; ia <= 8; ++ia) {
    for (int ib = 0; ib <= 8; ++ib) {
      if (ia == 0 && ib == 0) continue;
      FusionConfig c{ia * 0.25, ib * 0.25, floor};
      std::size_t hits = 0;
      double ll = 0;
      for (std::size_t q = 0; q < truth.size(); ++q) {
        const RegionScores s = fuse_regions(image[q], wifi[q], c);
        hits += s.best == truth[q];
        ll += std::log(std::max(s.probability[static_cast<std::size_t>(truth[q])], 1e-300));
      }
      const double acc = truth.empty() ? 0 : static_cast<double>(hits) / truth.size();
      ll = truth.empty() ? 0 : ll / truth.size();
      const double spread = std::abs(c.image_weight - 1) + std::abs(c.wifi_weight - 1);
      const bool better = acc > best.accuracy + 1e-12 ||
                          (acc > best.accuracy - 1e-12 &&
                           (ll > best.log_likelihood + 1e-12 ||
                            (ll > best.log_likelihood - 1e-12 && spread < best_spread)));
      if (better) {
        best = {c, acc, ll};
        best_spread = spread;
      }
    }
  }
  return best;
}

}  // namespace vantage::localization
