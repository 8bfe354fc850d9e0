// Pose filter checkpoints: snapshot / restore and the flat number list for JSON.
#include <algorithm>
#include <cmath>
#include <string>

#include "vantage/engine/error.hpp"
#include "vantage/localization/pose_filter.hpp"

namespace vantage::localization {

namespace {
constexpr double kSnapshotVersion = 1;
constexpr std::size_t kSnapshotSize = 61;
}  // namespace

PoseFilter::Snapshot PoseFilter::snapshot() const {
  Snapshot s;
  s.state = x_;
  s.covariance = P_;
  s.counters = counters_;
  s.last_odometry = last_odometry_;
  s.have_odometry = have_odometry_;
  s.gps_rejected_run = gps_rejected_run_;
  s.gps_first_rejected = gps_first_rejected_;
  return s;
}

void PoseFilter::restore(const Snapshot& s) {
  const bool finite = s.state.allFinite() && s.covariance.allFinite() && std::isfinite(s.counters.time) &&
                      std::isfinite(s.counters.distance) && std::isfinite(s.last_odometry.x) &&
                      std::isfinite(s.last_odometry.y) && std::isfinite(s.last_odometry.heading) &&
                      std::isfinite(s.last_odometry.time) && s.gps_first_rejected.allFinite();
  if (!finite) throw bad_input("pose filter: snapshot holds a value that is not finite");
  if ((s.covariance - s.covariance.transpose()).cwiseAbs().maxCoeff() > 1e-9 * std::max(1.0, s.covariance.cwiseAbs().maxCoeff()) ||
      s.covariance.diagonal().minCoeff() < 0) {
    throw bad_input("pose filter: snapshot covariance is not symmetric with a non-negative diagonal");
  }
  if (s.gps_rejected_run < 0) throw bad_input("pose filter: snapshot GPS rejection run is negative");
  x_ = s.state;
  x_(2) = wrap_angle(x_(2));
  P_ = s.covariance;
  counters_ = s.counters;
  last_odometry_ = s.last_odometry;
  have_odometry_ = s.have_odometry;
  gps_rejected_run_ = s.gps_rejected_run;
  gps_first_rejected_ = s.gps_first_rejected;
}

std::vector<double> snapshot_to_numbers(const PoseFilter::Snapshot& s) {
  std::vector<double> v;
  v.reserve(kSnapshotSize);
  v.push_back(kSnapshotVersion);
  for (int i = 0; i < PoseFilter::kStates; ++i) v.push_back(s.state(i));
  for (int r = 0; r < PoseFilter::kStates; ++r)
    for (int c = 0; c < PoseFilter::kStates; ++c) v.push_back(s.covariance(r, c));
  const PoseEstimate& k = s.counters;
  for (double x : {k.time, k.distance}) v.push_back(x);
  for (std::int64_t n : {k.predictions, k.gps_updates, k.gps_rejected, k.gps_reacquired, k.compass_updates,
                         k.compass_rejected, k.pose_updates, k.pose_rejected}) {
    v.push_back(static_cast<double>(n));
  }
  for (double x : {s.last_odometry.x, s.last_odometry.y, s.last_odometry.heading, s.last_odometry.time}) v.push_back(x);
  v.push_back(s.have_odometry ? 1 : 0);
  v.push_back(s.gps_rejected_run);
  v.push_back(s.gps_first_rejected.x());
  v.push_back(s.gps_first_rejected.y());
  return v;
}

PoseFilter::Snapshot snapshot_from_numbers(const std::vector<double>& v) {
  if (v.size() != kSnapshotSize) {
    throw bad_input("pose filter snapshot: expected " + std::to_string(kSnapshotSize) + " numbers, got " +
                    std::to_string(v.size()));
  }
  if (v[0] != kSnapshotVersion) throw bad_input("pose filter snapshot: unknown format version " + std::to_string(v[0]));
  PoseFilter::Snapshot s;
  std::size_t i = 1;
  for (int j = 0; j < PoseFilter::kStates; ++j) s.state(j) = v[i++];
  for (int r = 0; r < PoseFilter::kStates; ++r)
    for (int c = 0; c < PoseFilter::kStates; ++c) s.covariance(r, c) = v[i++];
  PoseEstimate& k = s.counters;
  k.time = v[i++];
  k.distance = v[i++];
  for (std::int64_t* n : {&k.predictions, &k.gps_updates, &k.gps_rejected, &k.gps_reacquired, &k.compass_updates,
                          &k.compass_rejected, &k.pose_updates, &k.pose_rejected}) {
    const double x = v[i++];
    if (!(x >= 0 && x < 9e15) || x != std::floor(x)) throw bad_input("pose filter snapshot: a counter is not a count");
    *n = static_cast<std::int64_t>(x);
  }
  s.last_odometry = {v[i], v[i + 1], v[i + 2], v[i + 3]};
  i += 4;
  s.have_odometry = v[i++] != 0;
  const double run = v[i++];
  if (!(run >= 0 && run < 1e9) || run != std::floor(run)) throw bad_input("pose filter snapshot: GPS rejection run is not a count");
  s.gps_rejected_run = static_cast<int>(run);
  s.gps_first_rejected = {v[i], v[i + 1]};
  return s;
}

}  // namespace vantage::localization
