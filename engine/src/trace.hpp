#pragma once
// Chrome trace output (the "Trace Event Format": one complete "X" event per job that
// ran, thread_name metadata per worker lane), loadable in chrome://tracing and
// Perfetto. Private to the engine.
#include <fstream>
#include <string>
#include <string_view>

#include "vantage/engine/engine.hpp"

namespace vantage::detail {

/// Appends `text` to `out` as a JSON string literal: quotes, backslashes and control
/// characters escaped, invalid UTF-8 replaced by U+FFFD.
void append_json_string(std::string& out, std::string_view text);

/// A trace being written: the temporary file is created up front (so a bad path fails
/// before any job runs) and renamed onto the target only when complete.
class TraceFile {
 public:
  /// Throws a BadInput Error naming the path when the file cannot be created.
  explicit TraceFile(std::string path);
  ~TraceFile();  ///< removes the temporary file unless commit() succeeded
  TraceFile(const TraceFile&) = delete;
  TraceFile& operator=(const TraceFile&) = delete;

  /// Writes the run's events and renames the file into place; throws a Runtime Error
  /// naming the path on failure.
  void commit(const RunReport& report, int cpu_threads, int io_threads);

 private:
  std::string path_, temp_path_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace vantage::detail
