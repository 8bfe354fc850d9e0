#pragma once
// Jobs over an existing scan store: export one scan to a point file, and the
// integrity check. Both stream chunk by chunk and report progress in points.
#include <cstdint>
#include <string>

#include "vantage/engine/engine.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage::jobs {

enum class ExportFrame {
  scan,   ///< points as stored, in the scanner frame
  world,  ///< transformed by the registered pose, or the initial one when unregistered
};

struct ExportRequest {
  std::string store_path;
  std::int64_t scan_id = 0;
  std::string out_path;  ///< .ply, .pcd or .xyz
  ExportFrame frame = ExportFrame::scan;
  bool ascii = false;
};

/// Writes the scan atomically (no partial file on failure); returns its point count.
std::uint64_t export_scan(Engine& engine, const ExportRequest& request,
                          const RunOptions& options = {});

StoreCheckReport check_store(Engine& engine, const std::string& store_path,
                             const RunOptions& options = {});

}  // namespace vantage::jobs
