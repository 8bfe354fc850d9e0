#pragma once
// Private parts of the scan store shared by its translation units.
#include <memory>
#include <optional>
#include <string>

#include "sqlite_db.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/storage/scan_store.hpp"
#include "vantage/storage/store_lock.hpp"

namespace vantage {

struct ScanStore::Impl {
  StoreOptions options;
  /// A writable store's writer lock (store_lock.hpp); declared before db so that it
  /// is released after the connection closes.
  std::optional<StoreWriterLock> writer_lock;
  std::unique_ptr<sqlite::Db> db;
  /// The SELECT list for scan_from_row(): kScanColumns, or for a version-1 store opened
  /// read-only (not upgraded) the same with constants for the columns it lacks.
  std::string scan_columns;

  ErrorLocation at() const { return {.file = db->path()}; }
  ErrorLocation at_scan(std::int64_t id) const { return {.file = db->path(), .scan = id}; }
  ErrorLocation at_chunk(std::int64_t id, std::int64_t chunk) const {
    return {.file = db->path(), .scan = id, .chunk = chunk};
  }
};

/// Columns of `scans` in the order scan_from_row() reads them.
inline constexpr const char* kScanColumns =
    "id, name, sensor, acquired_at, init_tx, init_ty, init_tz, init_qx, init_qy, init_qz, "
    "init_qw, reg_tx, reg_ty, reg_tz, reg_qx, reg_qy, reg_qz, reg_qw, point_count, "
    "chunk_count, chunk_size, fields, min_x, min_y, min_z, max_x, max_y, max_z, init_cov, "
    "reg_status, reg_rmse, reg_inlier_fraction, reg_iterations, reg_reference, reg_note";
/// The columns schema version 2 added (ALTER TABLE ... ADD COLUMN, in this order).
inline constexpr const char* kSchema2Columns[] = {
    "init_cov BLOB", "reg_status INTEGER NOT NULL DEFAULT 0", "reg_rmse REAL",
    "reg_inlier_fraction REAL", "reg_iterations INTEGER", "reg_reference INTEGER",
    "reg_note TEXT"};
inline constexpr const char* kSchema2Defaults = "NULL, 0, NULL, NULL, NULL, NULL, NULL";

ScanInfo scan_from_row(const sqlite::Stmt& row);

/// Binds a pose as 7 values (tx ty tz qx qy qz qw) starting at `first`.
void bind_pose(sqlite::Stmt& stmt, int first, const Pose& pose);

}  // namespace vantage
