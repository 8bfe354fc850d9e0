#pragma once
// Private parts of the scan store shared by its translation units.
#include <memory>

#include "sqlite_db.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage {

struct ScanStore::Impl {
  StoreOptions options;
  std::unique_ptr<sqlite::Db> db;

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
    "chunk_count, chunk_size, fields, min_x, min_y, min_z, max_x, max_y, max_z";

ScanInfo scan_from_row(const sqlite::Stmt& row);

/// Binds a pose as 7 values (tx ty tz qx qy qz qw) starting at `first`.
void bind_pose(sqlite::Stmt& stmt, int first, const Pose& pose);

}  // namespace vantage
