#pragma once
// The scan store's writer lock (issue 17, "two processes, one store"). SQLite lets two
// processes write one store in turn, so two missions (or a mission and an import) would
// interleave their scans and checkpoints. A writable ScanStore holds an exclusive
// advisory lock (flock) on a lock file beside the store, `<store>.lock`, taken without
// waiting: a second writing process fails at once. The lock belongs to the open file, so
// the kernel releases it when the process ends, however it ends; the empty lock file
// stays (removing it would race with a writer that has just opened it).
//
// Within one process every holder for a store shares one lock (one ScanStore per thread
// is the store's model). Readers (read-only opens) take none: SQLite's WAL gives them
// whole committed transactions beside the writer. A command that must fail before it
// does any work (a mission, an import that first reads its files) takes the lock first
// and keeps it. Thread-safe.
#include <memory>
#include <string>

namespace vantage {

class StoreWriterLock {
 public:
  /// Takes the lock for the store at `store_path` (which need not exist yet). Throws a
  /// Runtime Error naming the store, "store in use by another writer (process N)", when
  /// another process holds it, and a BadInput Error when the lock file cannot be made.
  explicit StoreWriterLock(const std::string& store_path);
  /// The lock file of a store: `<store>.lock`.
  static std::string lock_file(const std::string& store_path);

 private:
  std::shared_ptr<const void> held_;
};

}  // namespace vantage
