// k-nearest-neighbour region classification of omnidirectional images with an exact
// lower-bound pruned search (see region_classifier.hpp; seed section 4.2.4).
#include "vantage/localization/region_classifier.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "vantage/engine/error.hpp"

namespace vantage::localization {

namespace {
thread_local std::size_t g_evaluations = 0;

bool closer(const Neighbour& a, const Neighbour& b) {
  return a.distance != b.distance ? a.distance < b.distance : a.index < b.index;
}
}  // namespace

void finish_scores(RegionScores& s) {
  s.best = -1;
  s.confidence = s.margin = 0;
  double second = 0;
  for (std::size_t r = 0; r < s.probability.size(); ++r) {
    const double p = s.probability[r];
    if (s.best < 0 || p > s.confidence) {
      if (s.best >= 0) second = s.confidence;
      s.best = static_cast<int>(r);
      s.confidence = p;
    } else if (p > second) {
      second = p;
    }
  }
  s.margin = s.confidence - second;
}

void ImageClassifierConfig::validate() const {
  histogram.validate();
  if (k < 1) throw bad_input("image classifier k must be >= 1, got " + std::to_string(k));
  if (!(smoothing > 0) || !std::isfinite(smoothing))
    throw bad_input("image classifier smoothing must be > 0 (no region may get probability 0)");
}

ImageRegionClassifier::ImageRegionClassifier(ImageClassifierConfig config, std::vector<ImageDescriptor> refs,
                                             std::vector<int> regions, int region_count)
    : config_(std::move(config)), regions_(std::move(regions)), region_count_(region_count) {
  config_.validate();
  if (refs.size() != regions_.size())
    throw bad_input("image classifier: " + std::to_string(refs.size()) + " references but " +
                    std::to_string(regions_.size()) + " region labels");
  if (region_count_ < 1) throw bad_input("image classifier needs at least one region");
  const std::size_t n = config_.histogram.pyramid_size();
  pyramids_.reserve(n * refs.size());
  for (std::size_t i = 0; i < refs.size(); ++i) {
    if (regions_[i] < 0 || regions_[i] >= region_count_)
      throw bad_input("image classifier: reference " + std::to_string(i) + " has region " +
                      std::to_string(regions_[i]) + " outside [0, " + std::to_string(region_count_) + ")");
    const std::vector<float> p = pyramid(refs[i], config_.histogram, 0);
    pyramids_.insert(pyramids_.end(), p.begin(), p.end());
  }
}

std::size_t ImageRegionClassifier::evaluations() noexcept { return g_evaluations; }

std::vector<Neighbour> ImageRegionClassifier::nearest(const ImageDescriptor& query, int k, long exclude) const {
  const HistogramConfig& c = config_.histogram;
  const ShiftedPyramids q = shifted_pyramids(query, c);
  const std::size_t n = regions_.size(), stride = c.pyramid_size();
  const auto ref = [&](std::size_t i) { return pyramids_.data() + i * stride; };
  const std::size_t want = static_cast<std::size_t>(std::max(k, 1));
  std::vector<Neighbour> best;  // sorted, at most `want`
  best.reserve(want + 1);
  const auto offer = [&](std::size_t i) {
    // Only a distance below the current k-th best matters: abandon beyond it.
    const double bound = best.size() == want && !config_.brute_force ? best.back().distance
                                                                      : std::numeric_limits<double>::infinity();
    const ShiftMatch m = image_distance(q, ref(i), c, bound);
    ++g_evaluations;
    const Neighbour cand{i, m.distance, m.shift};
    if (best.size() == want && !closer(cand, best.back())) return;
    best.insert(std::upper_bound(best.begin(), best.end(), cand, closer), cand);
    if (best.size() > want) best.pop_back();
  };
  if (config_.brute_force) {
    for (std::size_t i = 0; i < n; ++i)
      if (static_cast<long>(i) != exclude) offer(i);
    return best;
  }
  // Lower bounds from level 0, visited in increasing order.
  std::vector<std::pair<double, std::size_t>> bound;
  bound.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (static_cast<long>(i) != exclude) bound.emplace_back(pyramid_lower_bound(q.at(0), ref(i), c), i);
  std::sort(bound.begin(), bound.end());
  for (const auto& [lb, i] : bound) {
    // A small relative slack keeps float rounding of the bound from pruning a tie.
    if (best.size() == want && lb * (1 - 1e-5) > best.back().distance) break;
    offer(i);
  }
  return best;
}

RegionScores ImageRegionClassifier::scores_from(const std::vector<Neighbour>& nb) const {
  RegionScores s;
  s.probability.assign(static_cast<std::size_t>(region_count_), config_.smoothing);
  if (!nb.empty()) {
    // Inverse-distance vote relative to the nearest: scale-free, so the same
    // weights work whatever the histogram distance and configuration.
    const double d1 = std::max(nb.front().distance, 1e-12);
    for (const Neighbour& x : nb) s.probability[static_cast<std::size_t>(regions_[x.index])] += d1 / std::max(x.distance, d1);
  }
  const double total = std::accumulate(s.probability.begin(), s.probability.end(), 0.0);
  for (double& p : s.probability) p /= total;
  finish_scores(s);
  return s;
}

RegionScores ImageRegionClassifier::classify(const ImageDescriptor& query, long exclude) const {
  return scores_from(nearest(query, config_.k, exclude));
}

}  // namespace vantage::localization
