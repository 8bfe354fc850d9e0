#include "vantage/registration/incremental.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_map>
#include <vector>

#include "box.hpp"
#include "kdtree.hpp"
#include "vantage/engine/error.hpp"

namespace vantage::registration {

void IncrementalConfig::validate() const {
  icp.validate();
  if (!(model_voxel >= 0) || !std::isfinite(model_voxel))
    throw bad_input("IncrementalConfig.model_voxel must be >= 0 metres, got " + std::to_string(model_voxel));
}

namespace {
constexpr std::int64_t kHalf = std::int64_t{1} << 20;  // 21 bits per axis, as preprocess.cpp

std::uint64_t cell_key(const Eigen::Vector3f& p, double inv) {
  std::uint64_t key = 0;
  for (int d = 0; d < 3; ++d) {
    const double c = std::floor(static_cast<double>(p[d]) * inv);
    if (!(c >= -kHalf && c < kHalf))
      throw bad_input("incremental registration: a point lies beyond 2^20 model voxels from the origin");
    key = (key << 21) | static_cast<std::uint64_t>(static_cast<std::int64_t>(c) + kHalf);
  }
  return key;
}

struct Cell {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::uint32_t count = 0;
  Eigen::Vector3d centroid() const { return sum / count; }
};
}  // namespace

struct IncrementalRegistrar::Impl {
  IncrementalConfig config;
  double voxel = 0.05;
  std::unordered_map<std::uint64_t, Cell> cells;
  std::size_t scans = 0;

  void merge(const PointCloud& scan, const Pose& T) {
    const double inv = 1.0 / voxel;
    // Serial, in point order: the sums (and so the model) are the same for the same scans.
    for (const auto& p : detail::to_points(scan, T)) {
      Cell& c = cells[cell_key(p, inv)];
      c.sum += p.cast<double>();
      ++c.count;
    }
    ++scans;
  }

  /// Centroids of the cells inside `box`, in key order.
  PointCloud crop(const BoundingBox& box) const {
    std::vector<std::pair<std::uint64_t, Eigen::Vector3d>> inside;
    for (const auto& [key, cell] : cells) {
      const Eigen::Vector3d c = cell.centroid();
      if ((c.array() >= box.min.array()).all() && (c.array() <= box.max.array()).all()) inside.emplace_back(key, c);
    }
    std::sort(inside.begin(), inside.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    PointCloud out;
    out.reserve(inside.size(), false, false);
    for (const auto& [key, c] : inside) {
      out.x.push_back(static_cast<float>(c.x()));
      out.y.push_back(static_cast<float>(c.y()));
      out.z.push_back(static_cast<float>(c.z()));
    }
    return out;
  }
};

IncrementalRegistrar::IncrementalRegistrar(IncrementalConfig config) : impl_(std::make_unique<Impl>()) {
  config.validate();
  impl_->config = std::move(config);
  const double fine = impl_->config.icp.levels.back().voxel_size;
  impl_->voxel = impl_->config.model_voxel > 0 ? impl_->config.model_voxel : fine > 0 ? fine : 0.05;
}
IncrementalRegistrar::~IncrementalRegistrar() = default;
IncrementalRegistrar::IncrementalRegistrar(IncrementalRegistrar&&) noexcept = default;
IncrementalRegistrar& IncrementalRegistrar::operator=(IncrementalRegistrar&&) noexcept = default;

std::size_t IncrementalRegistrar::scans() const noexcept { return impl_->scans; }
std::size_t IncrementalRegistrar::model_points() const noexcept { return impl_->cells.size(); }
const IncrementalConfig& IncrementalRegistrar::config() const noexcept { return impl_->config; }

PointCloud IncrementalRegistrar::model() const {
  BoundingBox all;
  all.min.setConstant(-std::numeric_limits<double>::infinity());
  all.max.setConstant(std::numeric_limits<double>::infinity());
  return impl_->crop(all);
}

void IncrementalRegistrar::add_registered(std::int64_t id, const PointCloud& scan, const Pose& T_world_scan) {
  if (scan.empty()) throw bad_input("incremental registration: the scan has no points", {.scan = id});
  impl_->merge(scan, T_world_scan);
}

IncrementalOutcome IncrementalRegistrar::add(std::int64_t id, const PointCloud& scan, const Pose& T_init) {
  if (scan.empty()) throw bad_input("incremental registration: the scan has no points", {.scan = id});
  const IcpConfig& icp = impl_->config.icp;
  IncrementalOutcome out;
  out.T_world_scan = T_init;
  out.icp.T_target_source = T_init;
  RegistrationQuality& q = out.quality;
  q.reference = 0;
  if (impl_->cells.empty()) {
    out.first = true;
    q.status = RegistrationStatus::registered;
    q.note = "first scan: defines the model";
    impl_->merge(scan, T_init);
    out.model_points = model_points();
    return out;
  }
  // The model near the scan: its box at the initial pose, grown by the largest distance
  // a correspondence may span (and one coarse voxel).
  BoundingBox box = detail::moved_box(BoundingBox::of(scan), T_init);
  const double margin = icp.levels.front().max_distance + icp.levels.front().voxel_size;
  box.min.array() -= margin;
  box.max.array() += margin;
  const PointCloud local = impl_->crop(box);
  char buf[240];
  if (local.size() < icp.min_inliers) {
    out.icp.status = IcpStatus::too_little_overlap;
    std::snprintf(buf, sizeof buf, "too little overlap: %zu model points near the scan", local.size());
    out.icp.message = buf;
  } else {
    const PreparedCloud target(local, icp);
    const PreparedCloud source(scan, icp, Pose::Identity(), false);
    out.icp = align(target, source, T_init, icp);
  }
  if (out.icp.converged) {
    out.T_world_scan = out.icp.T_target_source;
    q.status = RegistrationStatus::registered;
    q.rmse = out.icp.rmse;
    q.inlier_fraction = out.icp.inlier_fraction;
    q.iterations = out.icp.iterations;
    std::snprintf(buf, sizeof buf, "registered to the model (%zu points near it): %s", local.size(),
                  out.icp.message.c_str());
    q.note = buf;
  } else {
    q.status = RegistrationStatus::failed;
    q.rmse = out.icp.rmse;
    q.inlier_fraction = out.icp.inlier_fraction;
    q.iterations = out.icp.iterations;
    q.note = out.icp.message + "; the initial pose is kept";
  }
  if (out.icp.converged || impl_->config.add_failed) impl_->merge(scan, out.T_world_scan);
  out.model_points = model_points();
  return out;
}

}  // namespace vantage::registration
