#pragma once
// Omnidirectional image histograms for topological localization (seed section 4.2.4,
// Fig. 11; Blaer and Allen, "Topological mobile robot localization using fast vision
// techniques", ICRA 2002). A panorama (columns = 360 deg of azimuth) is reduced to
// per-channel R, G, B histograms of illumination-normalised values, kept per angular
// sector and elevation band. The seed's multi-resolution improvement becomes a
// pyramid: level l splits the azimuth into 2^l sectors (1, 2, 4, ...), and the
// levels' histograms are compared together.
//
// Rotation: the robot's heading shifts the panorama's columns circularly. The whole
// image (level 0) is rotation invariant; finer levels are compared at every circular
// shift of the base sectors and the best shift is kept (image_distance).
//
// Every cell histogram holds fractions of the whole band's pixels, so the cells of a
// level sum to the level-0 histogram. The three distances are jointly convex and
// positively 1-homogeneous per bin, hence subadditive: a level's distance is never
// below level 0's. That gives the exact lower bound the classifier prunes with
// (region_classifier.hpp).
//
// Thread-safety: free functions on values; safe from any number of threads.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace vantage::localization {

/// A non-owning view of an 8-bit RGB image: rows top to bottom, pixels interleaved
/// r, g, b (width * height * 3 bytes). For a panorama, column 0 is one azimuth and the
/// columns go round 360 degrees.
struct ImageView {
  int width = 0, height = 0;
  const std::uint8_t* rgb = nullptr;
};

/// How each pixel is normalised for the lighting before it is binned.
enum class Illumination {
  none,          ///< raw 0-255 values
  grey_world,    ///< each channel divided by its image mean (removes a global colour/brightness scale)
  chromaticity,  ///< c / (r + g + b): removes the per-pixel intensity (shadows, sun height)
  equalise,      ///< per-channel histogram equalisation (the value's rank in the image)
  /// Chromaticity, with sky pixels (bluer than red: b > r) counted in one bin of
  /// their own (bin 0, below any surface's chromaticity) instead of by colour: a clear
  /// sky's blue and an overcast sky's grey then match, and the sky keeps only its
  /// shape (the skyline), which is what identifies the place.
  chromaticity_sky,
};
const char* to_string(Illumination illumination) noexcept;
/// "none", "grey-world", "chromaticity", "equalise" or "chromaticity-sky"; BadInput
/// naming them otherwise.
Illumination illumination_from_string(const std::string& text);

/// Bin-wise histogram distance (each is 0 for equal histograms).
enum class HistogramDistance {
  chi_square,    ///< sum (a - b)^2 / (a + b)
  hellinger,     ///< sum (sqrt a - sqrt b)^2 (Bhattacharyya's coefficient as a distance)
  intersection,  ///< sum |a - b| / 2 (= mass - sum min(a, b) for equal masses)
};
const char* to_string(HistogramDistance distance) noexcept;
/// "chi-square", "hellinger" or "intersection"; BadInput naming them otherwise.
HistogramDistance histogram_distance_from_string(const std::string& text);

struct HistogramConfig {
  int sectors = 32;  ///< base azimuth sectors: the finest level and the rotation search step (360/sectors deg)
  int levels = 4;    ///< pyramid levels with 1, 2, 4, ..., 2^(levels-1) sectors
  int bands = 8;     ///< elevation bands (equal row splits of the panorama)
  int bins = 8;      ///< bins per channel
  Illumination illumination = Illumination::chromaticity_sky;
  HistogramDistance distance = HistogramDistance::chi_square;
  /// Weight of each level's distance (size `levels`); empty = 1 for every level.
  std::vector<double> level_weights;
  /// Chromaticity only: pixels with r + g + b below this are too dark for a reliable
  /// colour and are not counted.
  int dark_threshold = 12;

  /// BadInput naming the field: sectors must be a multiple of 2^(levels-1), etc.
  void validate() const;
  double level_weight(int level) const;
  /// Floats in one pyramid: (2^levels - 1) cells * bands * 3 * bins.
  std::size_t pyramid_size() const;
  /// Floats in a descriptor: sectors * bands * 3 * bins.
  std::size_t descriptor_size() const;
};

/// The base histograms of one image: [sector][band][channel][bin], each value the
/// fraction of the band's pixels that fall in that sector and bin.
struct ImageDescriptor {
  std::vector<float> values;
};

/// Normalises and bins `image` (BadInput when it is empty or has a wrong pixel count).
ImageDescriptor describe_image(const ImageView& image, const HistogramConfig& config);

/// The pyramid of `d` with the base sectors turned by `shift` (sector s of the result
/// starts at base sector s + shift, modulo sectors): [level][cell][band][channel][bin].
std::vector<float> pyramid(const ImageDescriptor& d, const HistogramConfig& config, int shift = 0);

/// Sum of the bin-wise distance over n values.
double histogram_distance(const float* a, const float* b, std::size_t n, HistogramDistance distance);

/// Weighted sum over levels of two pyramids' distances.
double pyramid_distance(const float* a, const float* b, const HistogramConfig& config);
/// The part of pyramid_distance from level 0 alone, times the sum of the level
/// weights: a lower bound of pyramid_distance at any shift (subadditivity).
double pyramid_lower_bound(const float* a, const float* b, const HistogramConfig& config);

/// A query's pyramids at every shift, computed once and compared with many references.
struct ShiftedPyramids {
  std::vector<float> values;  ///< sectors pyramids, one after another
  std::size_t stride = 0;
  const float* at(int shift) const { return values.data() + static_cast<std::size_t>(shift) * stride; }
};
ShiftedPyramids shifted_pyramids(const ImageDescriptor& d, const HistogramConfig& config);

struct ShiftMatch {
  double distance = 0;
  int shift = 0;  ///< base sectors the query was turned by to match
};
/// Rotation-invariant distance: the minimum over shifts of pyramid_distance(query
/// turned by the shift, reference at shift 0). With `bound`, a shift is abandoned as
/// soon as its partial sum (terms are >= 0) exceeds min(bound, best so far): the
/// result is exact when it is <= bound, and some value > bound otherwise.
ShiftMatch image_distance(const ShiftedPyramids& query, const float* reference_pyramid,
                          const HistogramConfig& config,
                          double bound = std::numeric_limits<double>::infinity());

}  // namespace vantage::localization
