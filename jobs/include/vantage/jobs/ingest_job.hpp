#pragma once
// The ingest job: point files into the scan store. Each file is parsed by its own
// `io` job (in parallel); one `cpu` job then writes every scan in a single
// transaction (chunks compressed in parallel), so a bad file adds nothing at all.
#include <optional>
#include <string>
#include <vector>

#include "vantage/engine/engine.hpp"
#include "vantage/storage/pose.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage::jobs {

struct IngestRequest {
  std::string store_path;
  std::vector<std::string> files;
  std::optional<Pose> T_world_scan;  ///< initial pose for every file; identity if unset
  bool drop_invalid = false;         ///< drop points with NaN/inf coordinates
  StoreOptions store;                ///< chunk size, compression; creates the store
};

struct IngestedScan {
  std::int64_t id = 0;
  std::string file;
  std::uint64_t points = 0;
  std::size_t dropped = 0;
};

struct IngestResult {
  std::vector<IngestedScan> scans;
  RunReport report;
};

/// Runs the ingest graph on `engine`; throws the first job's error (BadInput for a
/// bad file, naming it) after the graph has finished.
IngestResult ingest(Engine& engine, const IngestRequest& request, const RunOptions& options = {});

}  // namespace vantage::jobs
