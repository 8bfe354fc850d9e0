// Held-out evaluation of the WiFi matcher on real UJIIndoorLoc data (issue 6, "Real
// data"): whole phones held out of the training file, the matcher against the
// literature's plain 1-NN baseline on the same split.
#include <gtest/gtest.h>

#include <chrono>
#include <set>

#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/localization/wifi_ujiindoorloc.hpp"
#include "wifi_uji_fixture.hpp"

namespace vantage::localization {
namespace {

UjiDataset toy_dataset() {
  test::TempDir dir;
  test::write_text(dir.file("toy.csv"), test::uji_text(test::uji_toy_rows()));
  return read_ujiindoorloc(dir.file("toy.csv"));
}

TEST(WifiUjiSplit, HoldoutLeaveOneOutAndSeededFractions) {
  const UjiDataset d = toy_dataset();
  UjiSplitSpec s;
  s.key = UjiSplitSpec::Key::phone;
  s.holdout = {2};
  auto folds = uji_split(d, s);
  ASSERT_EQ(folds.size(), 1u);
  for (std::size_t i : folds[0].test) EXPECT_EQ(d.phone[i], 2);
  for (std::size_t i : folds[0].train) EXPECT_NE(d.phone[i], 2);
  EXPECT_EQ(folds[0].test.size() + folds[0].train.size(), d.size());

  s = {};
  s.key = UjiSplitSpec::Key::user;
  s.leave_one_out = true;
  folds = uji_split(d, s);
  ASSERT_EQ(folds.size(), 2u);  // users 11 and 12
  std::multiset<std::size_t> tested;
  for (const auto& f : folds) tested.insert(f.test.begin(), f.test.end());
  EXPECT_EQ(tested.size(), d.size());
  EXPECT_EQ(std::set<std::size_t>(tested.begin(), tested.end()).size(), d.size());  // each row once

  s = {};
  s.test_fraction = 0.4;
  s.seed = 7;
  const auto a = uji_split(d, s), b = uji_split(d, s);
  EXPECT_EQ(a[0].test, b[0].test);
  EXPECT_EQ(a[0].test.size(), 12u);  // one whole phone of two

  s = {};
  s.holdout = {5};
  EXPECT_THROW(uji_split(d, s), Error);
  s.holdout = {1, 2};  // nothing left to train on
  EXPECT_THROW(uji_split(d, s), Error);
  s = {};
  EXPECT_THROW(uji_split(d, s), Error);  // neither holdout nor fraction
}

TEST(WifiUjiEval, ScoresTheToySetAndNamesUnseenRegions) {
  const UjiDataset d = toy_dataset();
  UjiSplitSpec s;
  s.holdout = {2};
  const auto folds = uji_split(d, s);
  WifiMatcherConfig c;
  c.k = 3;
  const UjiScores sc = evaluate_uji(d, d, folds, c);
  EXPECT_EQ(sc.test_rows, 12u);
  EXPECT_DOUBLE_EQ(sc.region_hit, 1.0);
  EXPECT_DOUBLE_EQ(sc.building_hit, 1.0);
  EXPECT_LT(sc.mean_error_m, 10.0);
  EXPECT_GT(sc.mean_confidence, 0.5);
  EXPECT_LE(sc.mean_confidence, 1.0);
  const UjiRegionMap regions = uji_regions(d);
  EXPECT_EQ(regions.size(), 4);
  EXPECT_EQ(regions.names()[3], "B1F1");
  EXPECT_EQ(regions.id(1, 0), 2);
  EXPECT_EQ(regions.id(7, 0), -1);
}

// The published training file, each phone held out in turn (trained on the other 15):
// the closest stand-in for the dataset's separate validation set, recorded months later
// with other phones. To keep the test at a few seconds every 4th row of each held-out
// phone is scored (4,989 of 19,937 queries); `vantage localize wifi-eval
// --leave-one-out phone --baseline` scores them all (bench/README.md: 91.4 % vs 86.0 %).
TEST(WifiUjiEval, HeldOutPhonesBeatThe1NnBaselineAndNinetyPercent) {
  std::string path;
  VANTAGE_REQUIRE_SHARED(path, "wifi/ujiindoorloc-training.csv.gz");
  const auto start = std::chrono::steady_clock::now();
  const UjiDataset d = read_ujiindoorloc(path);
  UjiSplitSpec s;
  s.key = UjiSplitSpec::Key::phone;
  s.leave_one_out = true;
  auto folds = uji_split(d, s);
  ASSERT_EQ(folds.size(), 16u);
  for (UjiFold& f : folds) {
    std::vector<std::size_t> thinned;
    for (std::size_t i = 0; i < f.test.size(); i += 4) thinned.push_back(f.test[i]);
    f.test = std::move(thinned);
  }
  const UjiScores base = evaluate_uji(d, d, folds, WifiMatcherConfig::baseline_1nn());
  const UjiScores ours = evaluate_uji(d, d, folds, WifiMatcherConfig{});
  std::printf("leave one phone out, every 4th row: %zu test rows; 1-NN baseline region %.4f (covered %.4f), "
              "building %.4f, error %.2f m; matcher region %.4f (covered %.4f), building %.4f, error %.2f m (%.1f s)\n",
              ours.test_rows, base.region_hit, base.covered_region_hit, base.building_hit, base.mean_error_m,
              ours.region_hit, ours.covered_region_hit, ours.building_hit, ours.mean_error_m,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  EXPECT_EQ(base.test_rows, ours.test_rows);
  EXPECT_GT(ours.test_rows, 4900u);
  EXPECT_GT(ours.region_hit, base.region_hit + 0.03);
  EXPECT_GT(ours.region_hit, 0.90);
  // At reference points other phones also recorded, the literature's setting.
  EXPECT_GT(ours.covered_region_hit, 0.94);
  EXPECT_GT(ours.covered_region_hit, base.covered_region_hit);
  EXPECT_GE(ours.building_hit, base.building_hit);
  EXPECT_LT(ours.mean_error_m, base.mean_error_m);
  EXPECT_LT(ours.log_loss, base.log_loss);
}

}  // namespace
}  // namespace vantage::localization
