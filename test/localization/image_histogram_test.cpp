// Histogram math of the omnidirectional image descriptor (localization/image_histogram.hpp):
// illumination normalisation is invariant to what it claims, the pyramid's level 0 and
// the shift search make the distance rotation invariant, and level 0 bounds the full
// distance from below.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "vantage/engine/error.hpp"
#include "vantage/localization/image_histogram.hpp"

namespace vantage::localization {
namespace {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  ImageView view() const { return {width, height, rgb.data()}; }
};

// A panorama-like test image: vertical stripes of seeded colours ("facades") over a
// gradient ("ground"), with a seeded skyline.
Image synthetic(unsigned seed, int width = 128, int height = 32) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(30, 220), w(3, 17), sky(4, 20);
  Image img{width, height, std::vector<std::uint8_t>(static_cast<std::size_t>(width) * height * 3)};
  int x = 0;
  while (x < width) {
    const int r = u(rng), g = u(rng), b = u(rng), end = std::min(width, x + w(rng)), top = sky(rng);
    for (; x < end; ++x)
      for (int y = 0; y < height; ++y) {
        std::uint8_t* p = &img.rgb[(static_cast<std::size_t>(y) * width + x) * 3];
        if (y < top) {
          p[0] = 120, p[1] = 160, p[2] = 230;  // sky
        } else if (y > height * 3 / 4) {
          p[0] = static_cast<std::uint8_t>(60 + y), p[1] = static_cast<std::uint8_t>(90 + y), p[2] = 40;
        } else {
          p[0] = static_cast<std::uint8_t>(r), p[1] = static_cast<std::uint8_t>(g), p[2] = static_cast<std::uint8_t>(b);
        }
      }
  }
  return img;
}

Image scaled(const Image& in, double sr, double sg, double sb) {
  Image out = in;
  const double s[3] = {sr, sg, sb};
  for (std::size_t i = 0; i < out.rgb.size(); ++i)
    out.rgb[i] = static_cast<std::uint8_t>(std::clamp(std::lround(in.rgb[i] * s[i % 3]), 0L, 255L));
  return out;
}

Image turned(const Image& in, int columns) {
  Image out = in;
  for (int y = 0; y < in.height; ++y)
    for (int x = 0; x < in.width; ++x)
      for (int c = 0; c < 3; ++c)
        out.rgb[(static_cast<std::size_t>(y) * in.width + (x + columns) % in.width) * 3 + c] =
            in.rgb[(static_cast<std::size_t>(y) * in.width + x) * 3 + c];
  return out;
}

double distance(const Image& a, const Image& b, const HistogramConfig& c) {
  const ShiftedPyramids q = shifted_pyramids(describe_image(a.view(), c), c);
  const std::vector<float> r = pyramid(describe_image(b.view(), c), c);
  return image_distance(q, r.data(), c).distance;
}

HistogramConfig config(Illumination i, HistogramDistance d = HistogramDistance::chi_square) {
  HistogramConfig c;
  c.illumination = i;
  c.distance = d;
  return c;
}

TEST(ImageHistogram, ChromaticityIgnoresAGlobalBrightnessScale) {
  const Image a = synthetic(1), dim = scaled(a, 0.6, 0.6, 0.6), other = synthetic(2);
  const HistogramConfig c = config(Illumination::chromaticity);
  const double between = distance(a, other, c);
  EXPECT_LT(distance(a, dim, c), 0.05 * between);
  // Without normalisation the same change is as large as changing place.
  const HistogramConfig raw = config(Illumination::none);
  EXPECT_GT(distance(a, dim, raw), 0.5 * distance(a, other, raw));
}

TEST(ImageHistogram, GreyWorldIgnoresAPerChannelColourScale) {
  const Image a = synthetic(3), cast = scaled(a, 0.9, 0.75, 0.6), other = synthetic(4);
  const HistogramConfig c = config(Illumination::grey_world);
  EXPECT_LT(distance(a, cast, c), 0.05 * distance(a, other, c));
  const HistogramConfig chroma = config(Illumination::chromaticity);
  EXPECT_GT(distance(a, cast, chroma), 0.2 * distance(a, other, chroma));  // a colour cast moves chromaticity
}

TEST(ImageHistogram, EqualisationIgnoresAMonotonicToneCurve) {
  const Image a = synthetic(5), other = synthetic(6);
  Image gamma = a;
  for (auto& v : gamma.rgb) v = static_cast<std::uint8_t>(std::lround(255 * std::pow(v / 255.0, 0.6)));
  const HistogramConfig c = config(Illumination::equalise);
  EXPECT_LT(distance(a, gamma, c), 0.1 * distance(a, other, c));
}

TEST(ImageHistogram, TurningByWholeSectorsGivesDistanceZeroAndTheShift) {
  HistogramConfig c;  // 32 sectors on 128 columns: 4 columns per sector
  const Image a = synthetic(7);
  for (int sectors : {1, 3, 17, 31}) {
    const Image b = turned(a, 4 * sectors);
    const ShiftedPyramids q = shifted_pyramids(describe_image(b.view(), c), c);
    const std::vector<float> r = pyramid(describe_image(a.view(), c), c);
    const ShiftMatch m = image_distance(q, r.data(), c);
    EXPECT_NEAR(m.distance, 0.0, 1e-9) << sectors;
    EXPECT_EQ(m.shift, sectors) << sectors;
  }
}

TEST(ImageHistogram, AnyHeadingIsCloserThanAnotherPlace) {
  for (HistogramDistance d :
       {HistogramDistance::chi_square, HistogramDistance::hellinger, HistogramDistance::intersection}) {
    const HistogramConfig c = config(Illumination::chromaticity, d);
    const Image a = synthetic(8);
    double worst = 0, nearest_other = 1e300;
    for (int cols = 1; cols < 128; cols += 7) worst = std::max(worst, distance(turned(a, cols), a, c));
    for (unsigned s = 20; s < 30; ++s) nearest_other = std::min(nearest_other, distance(synthetic(s), a, c));
    EXPECT_LT(worst, 0.5 * nearest_other) << to_string(d);
  }
}

TEST(ImageHistogram, LevelZeroIsTheSameAtEveryShiftAndCellsSumToIt) {
  HistogramConfig c;
  c.illumination = Illumination::none;
  const ImageDescriptor d = describe_image(synthetic(9).view(), c);
  const std::size_t block = static_cast<std::size_t>(c.bands) * 3 * c.bins;
  const std::vector<float> p0 = pyramid(d, c, 0);
  for (int s = 1; s < c.sectors; ++s) {
    const std::vector<float> p = pyramid(d, c, s);
    for (std::size_t i = 0; i < block; ++i) ASSERT_NEAR(p[i], p0[i], 1e-6);
  }
  // Every band's histogram of every channel holds all of the band's pixels.
  for (int band = 0; band < c.bands; ++band)
    for (int ch = 0; ch < 3; ++ch) {
      double sum = 0;
      for (int b = 0; b < c.bins; ++b) sum += p0[(static_cast<std::size_t>(band) * 3 + ch) * c.bins + b];
      EXPECT_NEAR(sum, 1.0, 1e-5);
    }
  // Each level's cells add up to level 0.
  std::size_t offset = block;
  for (int level = 1; level < c.levels; ++level) {
    for (std::size_t i = 0; i < block; ++i) {
      double sum = 0;
      for (int k = 0; k < (1 << level); ++k) sum += p0[offset + k * block + i];
      ASSERT_NEAR(sum, p0[i], 1e-5);
    }
    offset += block << level;
  }
}

TEST(ImageHistogram, LevelZeroBoundsTheDistanceAtEveryShift) {
  for (HistogramDistance dist :
       {HistogramDistance::chi_square, HistogramDistance::hellinger, HistogramDistance::intersection}) {
    HistogramConfig c = config(Illumination::chromaticity, dist);
    c.level_weights = {1, 0.5, 2, 1};
    for (unsigned s = 0; s < 6; ++s) {
      const ShiftedPyramids q = shifted_pyramids(describe_image(synthetic(40 + s).view(), c), c);
      const std::vector<float> r = pyramid(describe_image(synthetic(50 + s).view(), c), c);
      for (int shift = 0; shift < c.sectors; ++shift)
        EXPECT_LE(pyramid_lower_bound(q.at(shift), r.data(), c), pyramid_distance(q.at(shift), r.data(), c) + 1e-9);
    }
  }
}

TEST(ImageHistogram, BadInputNamesTheProblem) {
  HistogramConfig c;
  c.sectors = 30;  // not a multiple of 2^(levels-1) = 8
  try {
    c.validate();
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("sectors"), std::string::npos) << e.what();
  }
  EXPECT_THROW(describe_image({0, 0, nullptr}, HistogramConfig{}), Error);
  const Image tiny = synthetic(1, 16, 8);  // fewer columns than sectors
  EXPECT_THROW(describe_image(tiny.view(), HistogramConfig{}), Error);
  EXPECT_EQ(illumination_from_string("grey-world"), Illumination::grey_world);
  EXPECT_THROW(illumination_from_string("sepia"), Error);
  EXPECT_THROW(histogram_distance_from_string("cosine"), Error);
}

}  // namespace
}  // namespace vantage::localization
