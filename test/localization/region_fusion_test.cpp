// Fusion of the image and WiFi per-region probabilities (region_fusion.hpp), by hand.
#include <gtest/gtest.h>

#include <random>

#include "vantage/engine/error.hpp"
#include "vantage/localization/region_fusion.hpp"

namespace vantage::localization {
namespace {

TEST(RegionFusion, ProductOfExpertsByHand) {
  // 0.5 * 0.1 = 0.05, 0.4 * 0.6 = 0.24, 0.1 * 0.3 = 0.03; total 0.32.
  const RegionScores s = fuse_regions({0.5, 0.4, 0.1}, {0.1, 0.6, 0.3});
  EXPECT_NEAR(s.probability[0], 0.05 / 0.32, 1e-12);
  EXPECT_NEAR(s.probability[1], 0.24 / 0.32, 1e-12);
  EXPECT_NEAR(s.probability[2], 0.03 / 0.32, 1e-12);
  EXPECT_EQ(s.best, 1);  // neither method alone is as sure of region 1
  EXPECT_NEAR(s.confidence, 0.75, 1e-12);
  EXPECT_NEAR(s.margin, 0.75 - 0.05 / 0.32, 1e-12);
}

TEST(RegionFusion, AgreementSharpensAndTiesGoToTheLowerIndex) {
  const RegionScores agree = fuse_regions({0.6, 0.2, 0.2}, {0.6, 0.2, 0.2});
  EXPECT_NEAR(agree.probability[0], 0.36 / 0.44, 1e-12);
  EXPECT_GT(agree.confidence, 0.6);
  const RegionScores tie = fuse_regions({0.7, 0.2, 0.1}, {0.2, 0.7, 0.1});
  EXPECT_NEAR(tie.probability[0], tie.probability[1], 1e-12);
  EXPECT_EQ(tie.best, 0);
  EXPECT_NEAR(tie.margin, 0.0, 1e-12);
}

TEST(RegionFusion, WeightsTemperAndZeroWeightIgnoresAMethod) {
  const std::vector<double> image{0.5, 0.3, 0.2}, wifi{0.1, 0.1, 0.8};
  const RegionScores only_image = fuse_regions(image, wifi, {1.0, 0.0, 1e-4});
  for (std::size_t r = 0; r < 3; ++r) EXPECT_NEAR(only_image.probability[r], image[r], 1e-12);
  // Square root of the WiFi vote: 0.5 * sqrt(0.1), 0.3 * sqrt(0.1), 0.2 * sqrt(0.8).
  const RegionScores tempered = fuse_regions(image, wifi, {1.0, 0.5, 1e-4});
  const double a = 0.5 * std::sqrt(0.1), b = 0.3 * std::sqrt(0.1), c = 0.2 * std::sqrt(0.8);
  EXPECT_NEAR(tempered.probability[0], a / (a + b + c), 1e-12);
  EXPECT_NEAR(tempered.probability[2], c / (a + b + c), 1e-12);
}

TEST(RegionFusion, TheFloorKeepsAZeroFromVetoing) {
  const RegionScores s = fuse_regions({1.0, 0.0}, {0.0, 1.0}, {1.0, 1.0, 1e-3});
  EXPECT_NEAR(s.probability[0], 0.5, 1e-12);
  EXPECT_NEAR(s.probability[1], 0.5, 1e-12);
  // Tiny probabilities do not underflow to NaN.
  const RegionScores tiny = fuse_regions({1e-300, 1e-300}, {1e-300, 2e-300}, {1.0, 1.0, 1e-310});
  EXPECT_NEAR(tiny.probability[0] + tiny.probability[1], 1.0, 1e-12);
  EXPECT_GT(tiny.probability[1], tiny.probability[0]);
}

TEST(RegionFusion, CrossValidationTrustsTheReliableMethod) {
  // WiFi always ranks the truth first but unsure; the image is confidently wrong
  // half of the time: the learned weights must favour WiFi and fuse to 100 %.
  std::mt19937 rng(3);
  std::vector<std::vector<double>> image, wifi;
  std::vector<int> truth;
  for (int q = 0; q < 200; ++q) {
    const int t = q % 4;
    std::vector<double> w(4, 0.2), i(4, 0.02);
    w[t] = 0.4;
    i[rng() % 2 ? t : (t + 1) % 4] = 0.94;
    image.push_back(i);
    wifi.push_back(w);
    truth.push_back(t);
  }
  const FusionFit fit = learn_fusion_weights(image, wifi, truth);
  EXPECT_DOUBLE_EQ(fit.accuracy, 1.0);
  EXPECT_GT(fit.config.wifi_weight, fit.config.image_weight);
  EXPECT_THROW(learn_fusion_weights(image, wifi, {1, 2}), Error);
}

TEST(RegionFusion, BadInput) {
  EXPECT_THROW(fuse_regions({0.5, 0.5}, {1.0}), Error);
  EXPECT_THROW(fuse_regions({}, {}), Error);
  EXPECT_THROW(fuse_regions({1.0}, {1.0}, {0.0, 0.0, 1e-4}), Error);
  EXPECT_THROW(fuse_regions({1.0}, {1.0}, {1.0, -1.0, 1e-4}), Error);
  EXPECT_THROW(fuse_regions({1.0}, {1.0}, {1.0, 1.0, 0.0}), Error);
}

}  // namespace
}  // namespace vantage::localization
