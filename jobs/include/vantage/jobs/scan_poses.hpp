#pragma once
// Where a job puts each scan of a store: at the poses it is given (the batch pipeline's,
// before they are written anywhere), else at the scan's registered pose, else at its
// initial one.
#include <cstdint>
#include <map>

#include "vantage/storage/scan_store.hpp"

namespace vantage::jobs {

using ScanPoses = std::map<std::int64_t, Pose>;

inline Pose pose_of(const ScanInfo& s, const ScanPoses* poses = nullptr) {
  if (poses) {
    if (const auto it = poses->find(s.id); it != poses->end()) return it->second;
  }
  return s.T_world_scan_registered.value_or(s.meta.T_world_scan);
}

}  // namespace vantage::jobs
