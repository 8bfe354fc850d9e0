// The image region classifier against a brute-force nearest-neighbour reference written
// here (every reference, every shift), and its per-region probabilities.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "vantage/engine/error.hpp"
#include "vantage/localization/region_classifier.hpp"

namespace vantage::localization {
namespace {

// Images of "regions": each region has a palette; images draw stripes from it, so
// images of one region are alike but never equal.
std::vector<std::uint8_t> region_image(int region, unsigned seed, int width, int height) {
  std::mt19937 rng(seed * 7919u + static_cast<unsigned>(region));
  std::mt19937 palette_rng(static_cast<unsigned>(region) + 1000u);
  std::uniform_int_distribution<int> u(20, 235), w(2, 12), pick(0, 3), jitter(-12, 12);
  int palette[4][3];
  for (auto& p : palette)
    for (int& c : p) c = u(palette_rng);
  std::vector<std::uint8_t> img(static_cast<std::size_t>(width) * height * 3);
  for (int x = 0; x < width;) {
    const int* p = palette[pick(rng)];
    const int end = std::min(width, x + w(rng));
    const int dr = jitter(rng), dg = jitter(rng), db = jitter(rng);
    for (; x < end; ++x)
      for (int y = 0; y < height; ++y) {
        std::uint8_t* px = &img[(static_cast<std::size_t>(y) * width + x) * 3];
        px[0] = static_cast<std::uint8_t>(std::clamp(p[0] + dr, 0, 255));
        px[1] = static_cast<std::uint8_t>(std::clamp(p[1] + dg + y, 0, 255));
        px[2] = static_cast<std::uint8_t>(std::clamp(p[2] + db, 0, 255));
      }
  }
  return img;
}

struct Fixture {
  ImageClassifierConfig config;
  std::vector<ImageDescriptor> refs, queries;
  std::vector<int> labels, query_labels;
  static constexpr int kRegions = 6;
  Fixture() {
    config.histogram.illumination = Illumination::grey_world;
    for (int r = 0; r < kRegions; ++r)
      for (unsigned s = 0; s < 25; ++s) {
        const auto img = region_image(r, s, 96, 24);
        refs.push_back(describe_image({96, 24, img.data()}, config.histogram));
        labels.push_back(r);
        if (s < 4) {
          const auto q = region_image(r, 500 + s, 96, 24);
          queries.push_back(describe_image({96, 24, q.data()}, config.histogram));
          query_labels.push_back(r);
        }
      }
  }
};

// The reference answer, independent of the classifier's search: every reference at
// every shift, from pyramids computed here.
std::vector<Neighbour> brute_force(const Fixture& f, const ImageDescriptor& q, int k, long exclude) {
  const HistogramConfig& c = f.config.histogram;
  std::vector<std::vector<float>> turned;
  for (int s = 0; s < c.sectors; ++s) turned.push_back(pyramid(q, c, s));
  std::vector<Neighbour> all;
  for (std::size_t i = 0; i < f.refs.size(); ++i) {
    if (static_cast<long>(i) == exclude) continue;
    const std::vector<float> r = pyramid(f.refs[i], c, 0);
    Neighbour best{i, 1e300, 0};
    for (int s = 0; s < c.sectors; ++s) {
      const double d = pyramid_distance(turned[s].data(), r.data(), c);
      if (d < best.distance) best = {i, d, s};
    }
    all.push_back(best);
  }
  std::sort(all.begin(), all.end(), [](const Neighbour& a, const Neighbour& b) {
    return a.distance != b.distance ? a.distance < b.distance : a.index < b.index;
  });
  all.resize(std::min<std::size_t>(all.size(), static_cast<std::size_t>(k)));
  return all;
}

TEST(RegionClassifier, PrunedSearchEqualsBruteForce) {
  const Fixture f;
  const ImageRegionClassifier pruned(f.config, f.refs, f.labels, Fixture::kRegions);
  ImageClassifierConfig bc = f.config;
  bc.brute_force = true;
  const ImageRegionClassifier brute(bc, f.refs, f.labels, Fixture::kRegions);
  for (std::size_t qi = 0; qi < f.queries.size(); ++qi) {
    const auto ranked = brute_force(f, f.queries[qi], 12, -1);
    for (int k : {1, 5, 12}) {
      const std::vector<Neighbour> expect(ranked.begin(), ranked.begin() + k);
      for (const auto* cl : {&pruned, &brute}) {
        const auto got = cl->nearest(f.queries[qi], k);
        ASSERT_EQ(got.size(), expect.size());
        for (std::size_t j = 0; j < got.size(); ++j) {
          EXPECT_EQ(got[j].index, expect[j].index) << "k " << k << " query " << qi << " rank " << j;
          EXPECT_EQ(got[j].distance, expect[j].distance);  // the same sums, to the bit
          EXPECT_EQ(got[j].shift, expect[j].shift);
        }
      }
    }
  }
}

TEST(RegionClassifier, PruningSkipsMostReferences) {
  const Fixture f;
  const ImageRegionClassifier pruned(f.config, f.refs, f.labels, Fixture::kRegions);
  const std::size_t before = ImageRegionClassifier::evaluations();
  for (const auto& q : f.queries) pruned.nearest(q, 5);
  const std::size_t used = ImageRegionClassifier::evaluations() - before;
  EXPECT_LT(used, f.queries.size() * f.refs.size() / 2);
}

TEST(RegionClassifier, LeaveOneOutExcludesTheReference) {
  const Fixture f;
  const ImageRegionClassifier cl(f.config, f.refs, f.labels, Fixture::kRegions);
  EXPECT_EQ(cl.nearest(f.refs[17], 1).front().index, 17u);
  EXPECT_NEAR(cl.nearest(f.refs[17], 1).front().distance, 0.0, 1e-12);
  const auto loo = cl.nearest(f.refs[17], 3, 17);
  const auto expect = brute_force(f, f.refs[17], 3, 17);
  ASSERT_EQ(loo.size(), 3u);
  for (std::size_t j = 0; j < 3; ++j) EXPECT_EQ(loo[j].index, expect[j].index);
}

TEST(RegionClassifier, ProbabilitiesSumToOneAndPickTheRightRegion) {
  const Fixture f;
  const ImageRegionClassifier cl(f.config, f.refs, f.labels, Fixture::kRegions);
  std::size_t hits = 0;
  for (std::size_t qi = 0; qi < f.queries.size(); ++qi) {
    const RegionScores s = cl.classify(f.queries[qi]);
    double sum = 0;
    for (double p : s.probability) {
      EXPECT_GT(p, 0.0);  // smoothing: no region is vetoed
      sum += p;
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
    EXPECT_EQ(s.confidence, *std::max_element(s.probability.begin(), s.probability.end()));
    hits += s.best == f.query_labels[qi];
  }
  EXPECT_GE(hits, f.queries.size() * 9 / 10);
}

TEST(RegionClassifier, VoteWeightsByHand) {
  const Fixture f;
  ImageClassifierConfig c = f.config;
  c.smoothing = 0.5;
  const ImageRegionClassifier cl(c, f.refs, f.labels, Fixture::kRegions);
  // Neighbours 0 and 1 (region 0) at 1 and 2, neighbour 30 (region 1) at 4:
  // votes 1 + 0.5 = 1.5 and 0.25, plus 0.5 everywhere: total 1.75 + 3.
  const RegionScores s = cl.scores_from({{0, 1.0, 0}, {1, 2.0, 0}, {30, 4.0, 0}});
  EXPECT_NEAR(s.probability[0], 2.0 / 4.75, 1e-12);
  EXPECT_NEAR(s.probability[1], 0.75 / 4.75, 1e-12);
  EXPECT_NEAR(s.probability[2], 0.5 / 4.75, 1e-12);
  EXPECT_EQ(s.best, 0);
  EXPECT_NEAR(s.margin, 1.25 / 4.75, 1e-12);
}

TEST(RegionClassifier, BadReferencesAreRejected) {
  const Fixture f;
  std::vector<int> labels = f.labels;
  labels[3] = Fixture::kRegions;  // out of range
  EXPECT_THROW(ImageRegionClassifier(f.config, f.refs, labels, Fixture::kRegions), Error);
  labels.pop_back();
  EXPECT_THROW(ImageRegionClassifier(f.config, f.refs, labels, Fixture::kRegions), Error);
  ImageClassifierConfig bad = f.config;
  bad.k = 0;
  EXPECT_THROW(bad.validate(), Error);
}

}  // namespace
}  // namespace vantage::localization
