#pragma once
// Incremental registration (seed section 4.3 and section 5: "once this scan has been
// acquired, the new data are integrated into the model of the world using
// registration"): the mission calls add() after every scan. The registrar holds the
// world-frame model of the scans registered so far (one point per model voxel, the
// centroid of what fell in it); a new scan is registered by point-to-plane ICP against
// the part of the model near it (the scan's box at its initial pose, grown by the
// coarsest ICP distance), prepared as an ICP target, and then merged into the model at
// its registered pose.
//
// The first scan defines the model: it is accepted at its initial pose. A scan whose
// registration fails (too little overlap, no convergence) keeps its initial (fused)
// pose, status failed; with IncrementalConfig::add_failed it still joins the model, so
// that the next scans of a new area have something to register against.
//
// Thread-safety: not thread-safe (one mission thread adds scans); add() runs parallel
// loops in the caller's TBB arena. Deterministic for the same sequence of scans.
#include <cstddef>
#include <cstdint>
#include <memory>

#include "vantage/registration/icp.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage::registration {

struct IncrementalConfig {
  IcpConfig icp;
  /// Model voxel (metres); 0: the finest ICP level's voxel size (0.05 m if that is 0).
  double model_voxel = 0;
  bool add_failed = true;  ///< failed scans join the model at their initial pose
  /// Names the bad field; throws a BadInput Error.
  void validate() const;
};

struct IncrementalOutcome {
  Pose T_world_scan = Pose::Identity();  ///< registered, or the initial pose when it failed
  RegistrationQuality quality;           ///< status registered or failed; reference 0 (model)
  IcpResult icp;                         ///< T_target_source is T_world_scan; empty for the first scan
  bool first = false;                    ///< the scan that started the model
  std::size_t model_points = 0;          ///< in the model after adding this scan
};

class IncrementalRegistrar {
 public:
  explicit IncrementalRegistrar(IncrementalConfig config = {});
  ~IncrementalRegistrar();
  IncrementalRegistrar(IncrementalRegistrar&&) noexcept;
  IncrementalRegistrar& operator=(IncrementalRegistrar&&) noexcept;

  /// Registers `scan` (scanner frame) from `T_world_scan_init` (the robot's fused
  /// estimate) against the model and adds it. BadInput when the scan has no points.
  IncrementalOutcome add(std::int64_t id, const PointCloud& scan, const Pose& T_world_scan_init);
  /// Adds a scan whose pose is already known (e.g. registered before a mission resumed).
  void add_registered(std::int64_t id, const PointCloud& scan, const Pose& T_world_scan);

  std::size_t scans() const noexcept;
  std::size_t model_points() const noexcept;
  /// The model's points (world frame), in voxel order.
  PointCloud model() const;
  const IncrementalConfig& config() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vantage::registration
