// UJIIndoorLoc regions, splits and evaluation (wifi_ujiindoorloc.hpp; issue 6, "Real
// data"). The published validation file was recorded months later with other phones;
// holding out whole phones (or users) of the training file is the closest stand-in, a
// random row split is not (the same person stood at the same spot with the same phone).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <set>
#include <tuple>

#include "vantage/engine/error.hpp"
#include "vantage/localization/wifi_ujiindoorloc.hpp"

namespace vantage::localization {

int UjiRegionMap::id(int building, int floor) const {
  auto it = std::lower_bound(keys.begin(), keys.end(), std::pair{building, floor});
  return it != keys.end() && *it == std::pair{building, floor} ? static_cast<int>(it - keys.begin()) : -1;
}

std::vector<std::string> UjiRegionMap::names() const {
  std::vector<std::string> out;
  for (const auto& [b, f] : keys) {
    std::string s = "B";
    s += std::to_string(b);
    s += 'F';
    s += std::to_string(f);
    out.push_back(std::move(s));
  }
  return out;
}

UjiRegionMap uji_regions(const UjiDataset& reference, const std::vector<std::size_t>* rows) {
  std::set<std::pair<int, int>> keys;
  auto add = [&](std::size_t i) { keys.emplace(reference.building[i], reference.floor[i]); };
  if (rows)
    for (std::size_t i : *rows) add(i);
  else
    for (std::size_t i = 0; i < reference.size(); ++i) add(i);
  return UjiRegionMap{{keys.begin(), keys.end()}};
}

FingerprintSet uji_fingerprints(const UjiDataset& data, const UjiRegionMap& regions,
                                const std::vector<std::size_t>* rows) {
  FingerprintSet out;
  out.access_points = data.fingerprints.access_points;
  const std::size_t n = rows ? rows->size() : data.size();
  out.rssi.reserve(n * out.access_points);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = rows ? (*rows)[k] : k;
    out.add(data.fingerprints.row(i), regions.id(data.building[i], data.floor[i]), data.fingerprints.x[i],
            data.fingerprints.y[i]);
  }
  return out;
}

const char* to_string(UjiSplitSpec::Key k) noexcept { return k == UjiSplitSpec::Key::user ? "user" : "phone"; }

void UjiSplitSpec::validate() const {
  if (leave_one_out) return;
  if (!holdout.empty() && test_fraction != 0)
    throw bad_input("UjiSplitSpec: give holdout groups or a test_fraction, not both");
  if (holdout.empty() && !(test_fraction > 0 && test_fraction < 1))
    throw bad_input("UjiSplitSpec.test_fraction must be in (0, 1) when no holdout group is given");
}

std::vector<UjiFold> uji_split(const UjiDataset& data, const UjiSplitSpec& spec) {
  spec.validate();
  const std::vector<int>& key = spec.key == UjiSplitSpec::Key::user ? data.user : data.phone;
  const std::set<int> present(key.begin(), key.end());
  auto fold_of = [&](const std::vector<int>& groups) {
    UjiFold f;
    f.test_groups = groups;
    std::sort(f.test_groups.begin(), f.test_groups.end());
    for (std::size_t i = 0; i < key.size(); ++i)
      (std::binary_search(f.test_groups.begin(), f.test_groups.end(), key[i]) ? f.test : f.train).push_back(i);
    if (f.train.empty() || f.test.empty())
      throw bad_input(std::string("holding out ") + to_string(spec.key) + "s leaves no " +
                          (f.train.empty() ? "training" : "test") + " rows",
                      {.file = data.path});
    return f;
  };
  std::vector<UjiFold> folds;
  if (spec.leave_one_out) {
    if (present.size() < 2)
      throw bad_input(std::string("leave-one-out needs at least 2 ") + to_string(spec.key) + "s", {.file = data.path});
    for (int g : present) folds.push_back(fold_of({g}));
    return folds;
  }
  if (!spec.holdout.empty()) {
    for (int g : spec.holdout)
      if (!present.count(g))
        throw bad_input(std::string("no row has ") + (spec.key == UjiSplitSpec::Key::user ? "USERID " : "PHONEID ") +
                            std::to_string(g),
                        {.file = data.path});
    folds.push_back(fold_of(spec.holdout));
    return folds;
  }
  // Random whole groups (seeded Fisher-Yates on the sorted ids) until the share is met.
  std::vector<int> order(present.begin(), present.end());
  std::mt19937_64 rng(spec.seed);
  for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng() % i]);
  std::vector<std::size_t> count_of(order.empty() ? 0 : *present.rbegin() - *present.begin() + 1, 0);
  for (int g : key) ++count_of[g - *present.begin()];
  const double want = spec.test_fraction * static_cast<double>(key.size());
  std::vector<int> chosen;
  std::size_t taken = 0;
  for (int g : order) {
    if (static_cast<double>(taken) >= want) break;
    const std::size_t c = count_of[g - *present.begin()];
    if (taken + c >= key.size()) continue;  // keep something to train on
    chosen.push_back(g);
    taken += c;
  }
  folds.push_back(fold_of(chosen));
  return folds;
}

UjiScores evaluate_uji(const UjiDataset& train, const UjiDataset& test, const std::vector<UjiFold>& folds,
                       const WifiMatcherConfig& config, const std::function<bool()>& cancelled) {
  config.validate();
  if (train.fingerprints.access_points != test.fingerprints.access_points)
    throw bad_input("training file has " + std::to_string(train.fingerprints.access_points) + " WAP columns, test file " +
                        std::to_string(test.fingerprints.access_points),
                    {.file = test.path});
  const auto start = std::chrono::steady_clock::now();
  UjiScores s;
  std::vector<double> errors;
  double conf = 0, loss = 0;
  std::size_t b_hit = 0, f_hit = 0, r_hit = 0, covered_hit = 0;
  // One region map and one copy of each file for all folds; a fold trains on its rows
  // (a region no training row of the fold has can then only get the smoothing share).
  const UjiRegionMap regions = uji_regions(train);
  const FingerprintSet train_set = uji_fingerprints(train, regions);
  const bool same = &train == &test;
  FingerprintSet test_copy;
  if (!same) test_copy = uji_fingerprints(test, regions);
  const FingerprintSet& queries = same ? train_set : test_copy;
  for (const UjiFold& fold : folds) {
    WifiMatcher matcher(config);
    matcher.train(train_set, regions.size(), &fold.train);
    const auto est = matcher.match_all(queries, cancelled, &fold.test);
    std::set<std::tuple<int, int, int, int>> points;  // reference points the fold trains on
    for (std::size_t i : fold.train)
      points.emplace(train.building[i], train.floor[i], train.space[i], train.relative_position[i]);
    for (std::size_t q = 0; q < est.size(); ++q) {
      const std::size_t i = fold.test[q];
      const WifiEstimate& e = est[q];
      ++s.test_rows;
      const int truth = queries.region[i];
      loss -= std::log(std::max(truth >= 0 ? e.region_probability[truth] : 0.0, 1e-12));
      const bool covered =
          points.count({test.building[i], test.floor[i], test.space[i], test.relative_position[i]}) > 0;
      s.covered_rows += covered;
      if (!e.ok) {
        ++s.no_signal;
        continue;
      }
      const auto [b, f] = regions.keys[e.region];
      b_hit += b == test.building[i];
      f_hit += f == test.floor[i];
      const bool hit = b == test.building[i] && f == test.floor[i];
      r_hit += hit;
      covered_hit += covered && hit;
      conf += e.confidence;
      errors.push_back(std::hypot(e.x - test.fingerprints.x[i], e.y - test.fingerprints.y[i]));
    }
  }
  if (s.test_rows == 0) throw bad_input("no test rows", {.file = test.path});
  const double n = static_cast<double>(s.test_rows);
  s.building_hit = b_hit / n;
  s.floor_hit = f_hit / n;
  s.region_hit = r_hit / n;
  s.log_loss = loss / n;
  if (s.covered_rows) s.covered_region_hit = static_cast<double>(covered_hit) / static_cast<double>(s.covered_rows);
  if (!errors.empty()) {
    const double m = static_cast<double>(errors.size());
    for (double e : errors) s.mean_error_m += e / m;
    s.mean_confidence = conf / m;
    std::sort(errors.begin(), errors.end());
    s.median_error_m = errors[errors.size() / 2];
    s.p75_error_m = errors[std::min(errors.size() - 1, errors.size() * 3 / 4)];
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return s;
}

UjiScores evaluate_uji(const UjiDataset& train, const UjiDataset& test, const WifiMatcherConfig& config,
                       const std::function<bool()>& cancelled) {
  UjiFold all;
  all.train.resize(train.size());
  all.test.resize(test.size());
  for (std::size_t i = 0; i < train.size(); ++i) all.train[i] = i;
  for (std::size_t i = 0; i < test.size(); ++i) all.test[i] = i;
  return evaluate_uji(train, test, {all}, config, cancelled);
}

}  // namespace vantage::localization
