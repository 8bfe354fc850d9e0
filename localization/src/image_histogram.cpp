// Multi-resolution, illumination-normalised RGB histograms of omnidirectional images
// (seed section 4.2.4; Blaer and Allen, ICRA 2002). See image_histogram.hpp.
#include "vantage/localization/image_histogram.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "vantage/engine/error.hpp"

namespace vantage::localization {

const char* to_string(Illumination i) noexcept {
  switch (i) {
    case Illumination::none: return "none";
    case Illumination::grey_world: return "grey-world";
    case Illumination::chromaticity: return "chromaticity";
    case Illumination::equalise: return "equalise";
    case Illumination::chromaticity_sky: return "chromaticity-sky";
  }
  return "?";
}

Illumination illumination_from_string(const std::string& text) {
  for (Illumination i : {Illumination::none, Illumination::grey_world, Illumination::chromaticity,
                         Illumination::equalise, Illumination::chromaticity_sky}) {
    if (text == to_string(i)) return i;
  }
  throw bad_input("unknown illumination normalisation '" + text +
                  "' (expected none, grey-world, chromaticity, equalise or chromaticity-sky)");
}

const char* to_string(HistogramDistance d) noexcept {
  switch (d) {
    case HistogramDistance::chi_square: return "chi-square";
    case HistogramDistance::hellinger: return "hellinger";
    case HistogramDistance::intersection: return "intersection";
  }
  return "?";
}

HistogramDistance histogram_distance_from_string(const std::string& text) {
  for (HistogramDistance d :
       {HistogramDistance::chi_square, HistogramDistance::hellinger, HistogramDistance::intersection}) {
    if (text == to_string(d)) return d;
  }
  throw bad_input("unknown histogram distance '" + text + "' (expected chi-square, hellinger or intersection)");
}

void HistogramConfig::validate() const {
  if (levels < 1 || levels > 8) throw bad_input("histogram levels must be in [1, 8], got " + std::to_string(levels));
  const int finest = 1 << (levels - 1);
  if (sectors < 1 || sectors > 1024 || sectors % finest != 0)
    throw bad_input("histogram sectors must be a multiple of 2^(levels-1) = " + std::to_string(finest) +
                    " in [1, 1024], got " + std::to_string(sectors));
  if (bands < 1 || bands > 64) throw bad_input("histogram bands must be in [1, 64], got " + std::to_string(bands));
  if (bins < 2 || bins > 256) throw bad_input("histogram bins must be in [2, 256], got " + std::to_string(bins));
  if (!level_weights.empty() && static_cast<int>(level_weights.size()) != levels)
    throw bad_input("histogram level_weights must have one weight per level (" + std::to_string(levels) + ")");
  for (double w : level_weights)
    if (!(w >= 0) || !std::isfinite(w)) throw bad_input("histogram level_weights must be finite and >= 0");
  if (dark_threshold < 0 || dark_threshold > 765)
    throw bad_input("histogram dark_threshold must be in [0, 765], got " + std::to_string(dark_threshold));
}

double HistogramConfig::level_weight(int level) const {
  return level_weights.empty() ? 1.0 : level_weights[static_cast<std::size_t>(level)];
}

std::size_t HistogramConfig::pyramid_size() const {
  return static_cast<std::size_t>((1 << levels) - 1) * bands * 3 * bins;
}

std::size_t HistogramConfig::descriptor_size() const {
  return static_cast<std::size_t>(sectors) * bands * 3 * bins;
}

namespace {

// Each channel value mapped to [0, 1) of the bin range; < 0 means "not counted".
struct Normaliser {
  Illumination mode;
  int dark = 0;
  std::array<double, 3> scale{1, 1, 1};               // grey-world: 1 / (2.5 mean)
  std::array<std::array<float, 256>, 3> rank{};       // equalise: CDF per channel

  Normaliser(const ImageView& img, const HistogramConfig& c) : mode(c.illumination), dark(c.dark_threshold) {
    const std::size_t n = static_cast<std::size_t>(img.width) * img.height;
    if (mode == Illumination::grey_world) {
      std::array<double, 3> sum{0, 0, 0};
      for (std::size_t i = 0; i < n; ++i)
        for (int ch = 0; ch < 3; ++ch) sum[ch] += img.rgb[i * 3 + ch];
      // Values up to 2.5 times the channel's mean fill the bin range.
      for (int ch = 0; ch < 3; ++ch) scale[ch] = sum[ch] > 0 ? n / (2.5 * sum[ch]) : 0;
    } else if (mode == Illumination::equalise) {
      for (int ch = 0; ch < 3; ++ch) {
        std::array<std::size_t, 256> count{};
        for (std::size_t i = 0; i < n; ++i) ++count[img.rgb[i * 3 + ch]];
        std::size_t below = 0;
        for (int v = 0; v < 256; ++v) {
          // The mid-rank of the value, so ties land in the middle of their range.
          rank[ch][v] = static_cast<float>((below + 0.5 * count[v]) / n);
          below += count[v];
        }
      }
    }
  }

  // Returns false when the pixel is not counted.
  bool operator()(const std::uint8_t* px, float out[3]) const {
    switch (mode) {
      case Illumination::none:
        for (int ch = 0; ch < 3; ++ch) out[ch] = px[ch] / 256.0f;
        return true;
      case Illumination::grey_world:
        for (int ch = 0; ch < 3; ++ch) out[ch] = static_cast<float>(px[ch] * scale[ch]);
        return true;
      case Illumination::chromaticity_sky:
        if (px[2] > px[0]) {
          out[0] = out[1] = out[2] = 0.0f;
          return true;
        }
        [[fallthrough]];
      case Illumination::chromaticity: {
        const int s = px[0] + px[1] + px[2];
        if (s < dark || s == 0) return false;
        // Chromaticities of natural colours lie below 0.75; that range fills the bins.
        for (int ch = 0; ch < 3; ++ch) out[ch] = static_cast<float>(px[ch]) / (0.75f * static_cast<float>(s));
        return true;
      }
      case Illumination::equalise:
        for (int ch = 0; ch < 3; ++ch) out[ch] = rank[ch][px[ch]];
        return true;
    }
    return false;
  }
};

}  // namespace

ImageDescriptor describe_image(const ImageView& img, const HistogramConfig& c) {
  c.validate();
  if (img.width <= 0 || img.height <= 0 || img.rgb == nullptr)
    throw bad_input("image has no pixels (" + std::to_string(img.width) + " x " + std::to_string(img.height) + ")");
  if (img.height < c.bands || img.width < c.sectors)
    throw bad_input("image of " + std::to_string(img.width) + " x " + std::to_string(img.height) +
                    " pixels is smaller than the histogram's " + std::to_string(c.sectors) + " sectors x " +
                    std::to_string(c.bands) + " bands");
  const Normaliser norm(img, c);
  ImageDescriptor d;
  d.values.assign(c.descriptor_size(), 0.0f);
  const std::size_t block = static_cast<std::size_t>(c.bands) * 3 * c.bins;
  std::vector<int> sector_of(static_cast<std::size_t>(img.width));
  for (int x = 0; x < img.width; ++x) sector_of[x] = static_cast<int>(static_cast<long long>(x) * c.sectors / img.width);
  for (int y = 0; y < img.height; ++y) {
    const int band = static_cast<int>(static_cast<long long>(y) * c.bands / img.height);
    const int band_first = (band * img.height + c.bands - 1) / c.bands;
    const int band_end = ((band + 1) * img.height + c.bands - 1) / c.bands;
    // Each pixel adds 1 / (pixels of its band), so a band's histogram sums to <= 1.
    const float unit = 1.0f / (static_cast<float>(band_end - band_first) * static_cast<float>(img.width));
    const std::uint8_t* row = img.rgb + static_cast<std::size_t>(y) * img.width * 3;
    for (int x = 0; x < img.width; ++x) {
      float v[3];
      if (!norm(row + static_cast<std::size_t>(x) * 3, v)) continue;
      float* cell = d.values.data() + sector_of[x] * block + static_cast<std::size_t>(band) * 3 * c.bins;
      for (int ch = 0; ch < 3; ++ch) {
        // Linear (soft) binning between bin centres: a value near a bin edge moves
        // mass smoothly, so slight lighting changes do not flip whole bins.
        const float pos = std::clamp(v[ch], 0.0f, 1.0f) * c.bins - 0.5f;
        const int lo = static_cast<int>(std::floor(pos));
        const float t = pos - static_cast<float>(lo);
        float* h = cell + static_cast<std::size_t>(ch) * c.bins;
        h[std::clamp(lo, 0, c.bins - 1)] += unit * (1 - t);
        h[std::clamp(lo + 1, 0, c.bins - 1)] += unit * t;
      }
    }
  }
  return d;
}

std::vector<float> pyramid(const ImageDescriptor& d, const HistogramConfig& c, int shift) {
  if (d.values.size() != c.descriptor_size())
    throw bad_input("image descriptor has " + std::to_string(d.values.size()) + " values, the histogram config " +
                    std::to_string(c.descriptor_size()));
  const std::size_t block = static_cast<std::size_t>(c.bands) * 3 * c.bins;
  std::vector<float> out(c.pyramid_size(), 0.0f);
  shift = ((shift % c.sectors) + c.sectors) % c.sectors;
  float* dst = out.data();
  for (int level = 0; level < c.levels; ++level) {
    const int cells = 1 << level, width = c.sectors / cells;
    for (int k = 0; k < cells; ++k, dst += block) {
      // Level 0 (all sectors) is summed from sector 0 whatever the shift, so that it is
      // the same to the bit at every shift.
      const int start = level == 0 ? 0 : shift + k * width;
      for (int j = 0; j < width; ++j) {
        const float* src = d.values.data() + static_cast<std::size_t>((start + j) % c.sectors) * block;
        for (std::size_t i = 0; i < block; ++i) dst[i] += src[i];
      }
    }
  }
  return out;
}

double histogram_distance(const float* a, const float* b, std::size_t n, HistogramDistance distance) {
  float sum = 0;
  switch (distance) {
    case HistogramDistance::chi_square:
      for (std::size_t i = 0; i < n; ++i) {
        const float d = a[i] - b[i], s = a[i] + b[i];
        sum += s > 0 ? d * d / s : 0.0f;
      }
      break;
    case HistogramDistance::hellinger:
      for (std::size_t i = 0; i < n; ++i) {
        const float d = std::sqrt(a[i]) - std::sqrt(b[i]);
        sum += d * d;
      }
      break;
    case HistogramDistance::intersection:
      for (std::size_t i = 0; i < n; ++i) sum += std::fabs(a[i] - b[i]);
      sum *= 0.5f;
      break;
  }
  return sum;
}

double pyramid_distance(const float* a, const float* b, const HistogramConfig& c) {
  const std::size_t block = static_cast<std::size_t>(c.bands) * 3 * c.bins;
  // Cell by cell, in the same order as image_distance, so both give the same bits.
  double total = 0;
  std::size_t offset = 0;
  for (int level = 0; level < c.levels; ++level) {
    const double w = c.level_weight(level);
    for (int k = 0; k < (1 << level); ++k, offset += block)
      if (w > 0) total += w * histogram_distance(a + offset, b + offset, block, c.distance);
  }
  return total;
}

double pyramid_lower_bound(const float* a, const float* b, const HistogramConfig& c) {
  double weights = 0;
  for (int level = 0; level < c.levels; ++level) weights += c.level_weight(level);
  const std::size_t block = static_cast<std::size_t>(c.bands) * 3 * c.bins;
  return weights * histogram_distance(a, b, block, c.distance);
}

ShiftedPyramids shifted_pyramids(const ImageDescriptor& d, const HistogramConfig& c) {
  ShiftedPyramids s;
  s.stride = c.pyramid_size();
  s.values.reserve(s.stride * c.sectors);
  for (int shift = 0; shift < c.sectors; ++shift) {
    const std::vector<float> p = pyramid(d, c, shift);
    s.values.insert(s.values.end(), p.begin(), p.end());
  }
  return s;
}

ShiftMatch image_distance(const ShiftedPyramids& q, const float* ref, const HistogramConfig& c, double bound) {
  const std::size_t block = static_cast<std::size_t>(c.bands) * 3 * c.bins;
  // Level 0 is the same at every shift: computed once; only levels >= 1 are searched.
  const double w0 = c.level_weight(0);
  const double level0 = w0 > 0 ? w0 * histogram_distance(q.at(0), ref, block, c.distance) : 0.0;
  ShiftMatch best{std::numeric_limits<double>::infinity(), 0};
  if (level0 > bound) return {level0, 0};
  for (int shift = 0; shift < c.sectors; ++shift) {
    const double limit = std::min(bound, best.distance);
    const float* a = q.at(shift);
    double sum = level0;
    std::size_t offset = block;
    for (int level = 1; level < c.levels && sum <= limit; ++level) {
      const double w = c.level_weight(level);
      // Cell by cell, so that a hopeless shift stops early.
      for (int k = 0; k < (1 << level) && sum <= limit; ++k, offset += block)
        if (w > 0) sum += w * histogram_distance(a + offset, ref + offset, block, c.distance);
    }
    if (sum < best.distance) best = {sum, shift};
  }
  return best;
}

}  // namespace vantage::localization
