#pragma once
// Fusing the per-region probabilities of the image method and the WiFi method into one
// probability per region (seed section 4.2.4: "the combination of these two systems").
// Log-linear pooling: p(r) ∝ p_image(r)^a * p_wifi(r)^b, with each probability floored
// so one method's zero cannot veto the other. a = b = 1 is the product of independent
// experts (naive Bayes with a uniform prior); other weights temper an over-confident
// method. learn_fusion_weights picks them by cross-validation on the reference db.
//
// Thread-safety: free functions on values.
#include <vector>

#include "vantage/localization/region_classifier.hpp"

namespace vantage::localization {

struct FusionConfig {
  double image_weight = 1.0;  ///< exponent a of the image probabilities (>= 0)
  double wifi_weight = 1.0;   ///< exponent b of the WiFi probabilities (>= 0)
  double floor = 1e-4;        ///< probabilities below this count as this (> 0)
  void validate() const;      ///< BadInput naming the field
};

/// One probability per region from both methods' (same length, BadInput otherwise).
RegionScores fuse_regions(const std::vector<double>& image, const std::vector<double>& wifi,
                          const FusionConfig& config = {});

struct FusionFit {
  FusionConfig config;
  double accuracy = 0;        ///< of the fused choice on the cross-validation queries
  double log_likelihood = 0;  ///< mean log fused probability of the true region
};
/// Chooses image_weight and wifi_weight on a grid (0 to 2 in steps of 0.25, not both
/// 0) that maximise the fused accuracy of held-out queries whose true regions are
/// `truth`, ties broken by the mean log-likelihood, then by weights nearest 1, 1.
FusionFit learn_fusion_weights(const std::vector<std::vector<double>>& image,
                               const std::vector<std::vector<double>>& wifi, const std::vector<int>& truth,
                               double floor = 1e-4);

}  // namespace vantage::localization
