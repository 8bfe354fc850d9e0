#pragma once
// Topological localization by omnidirectional image histograms (seed section 4.2.4):
// the k reference images nearest to a query (rotation-invariant pyramid distance,
// image_histogram.hpp) vote for their regions, giving a probability per region.
//
// Search: references are visited in the order of their level-0 (rotation-invariant)
// distance, whose weighted sum is a lower bound of the full distance at any shift;
// the search stops once that bound passes the k-th best full distance found. The
// result equals the exhaustive search (brute_force = true), which tests check.
//
// Thread-safety: const methods may be called from any number of threads at once.
#include <cstddef>
#include <vector>

#include "vantage/localization/image_histogram.hpp"

namespace vantage::localization {

/// One probability per region (index into the region list), summing to 1.
struct RegionScores {
  std::vector<double> probability;
  int best = -1;            ///< most probable region; -1 when there are no regions
  double confidence = 0;    ///< probability of `best`
  double margin = 0;        ///< confidence minus the second-best probability
};
/// Fills best / confidence / margin from `probability` (ties go to the lower index).
void finish_scores(RegionScores& scores);

struct Neighbour {
  std::size_t index = 0;  ///< reference index
  double distance = 0;
  int shift = 0;          ///< base sectors the query was turned by (heading difference)
};

struct ImageClassifierConfig {
  HistogramConfig histogram;
  int k = 5;               ///< neighbours that vote
  double smoothing = 0.05; ///< pseudo-votes added to every region (no region gets 0)
  bool brute_force = false;  ///< compare with every reference at every shift (reference result)
  void validate() const;     ///< BadInput naming the field
};

class ImageRegionClassifier {
 public:
  /// `references[i]` is the descriptor of reference image i, in region `regions[i]`
  /// (0 <= region < region_count). BadInput when sizes disagree or a region is out of range.
  ImageRegionClassifier(ImageClassifierConfig config, std::vector<ImageDescriptor> references,
                        std::vector<int> regions, int region_count);

  /// The k nearest references, nearest first (ties by index); `exclude` (a reference
  /// index, or -1) is skipped, for leave-one-out.
  std::vector<Neighbour> nearest(const ImageDescriptor& query, int k, long exclude = -1) const;
  /// Per-region probability from the k nearest: each neighbour votes with weight
  /// d_1 / d_i (1 for the nearest), plus `smoothing` for every region.
  RegionScores classify(const ImageDescriptor& query, long exclude = -1) const;
  /// The same from neighbours already found.
  RegionScores scores_from(const std::vector<Neighbour>& neighbours) const;

  std::size_t size() const noexcept { return regions_.size(); }
  int region_count() const noexcept { return region_count_; }
  const ImageClassifierConfig& config() const noexcept { return config_; }
  /// Full distance evaluations done by the last nearest() calls on this thread.
  static std::size_t evaluations() noexcept;

 private:
  ImageClassifierConfig config_;
  std::vector<int> regions_;
  int region_count_ = 0;
  std::vector<float> pyramids_;  ///< each reference's pyramid at shift 0, one after another
};

}  // namespace vantage::localization
