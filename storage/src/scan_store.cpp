// Opening, creating and querying the scan store. Schema version 2 (version 1 lacked the
// initial covariance and the registration record, kSchema2Columns):
//   meta(key, value)            format name, schema version, writer version
//   scans(...)                  one row per committed scan (kScanColumns)
//   chunks(scan_id, idx, ...)   compressed point chunks with CRC-32C
//   checkpoints(key, value)     mission state (issue 9)
// PRAGMA application_id marks the file as a Vantage store, user_version holds the
// schema version so that other tools (sqlite3, file(1)) can tell what it is.
#include <cstring>
#include <filesystem>

#include "chunk_codec.hpp"
#include "scan_store_impl.hpp"
#include "vantage/engine/error.hpp"

namespace vantage {

namespace {

constexpr std::int64_t kApplicationId = 0x564E5447;  // "VNTG"

const char* const kSchema = R"sql(
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE scans(
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL,
  sensor TEXT NOT NULL,
  acquired_at REAL NOT NULL,
  init_tx REAL NOT NULL, init_ty REAL NOT NULL, init_tz REAL NOT NULL,
  init_qx REAL NOT NULL, init_qy REAL NOT NULL, init_qz REAL NOT NULL, init_qw REAL NOT NULL,
  reg_tx REAL, reg_ty REAL, reg_tz REAL, reg_qx REAL, reg_qy REAL, reg_qz REAL, reg_qw REAL,
  point_count INTEGER NOT NULL,
  chunk_count INTEGER NOT NULL,
  chunk_size INTEGER NOT NULL,
  fields INTEGER NOT NULL,
  min_x REAL, min_y REAL, min_z REAL, max_x REAL, max_y REAL, max_z REAL,
  init_cov BLOB,
  reg_status INTEGER NOT NULL DEFAULT 0,
  reg_rmse REAL, reg_inlier_fraction REAL, reg_iterations INTEGER, reg_reference INTEGER,
  reg_note TEXT);
CREATE TABLE chunks(
  scan_id INTEGER NOT NULL REFERENCES scans(id) ON DELETE CASCADE,
  idx INTEGER NOT NULL,
  point_count INTEGER NOT NULL,
  crc32c INTEGER NOT NULL,
  data BLOB NOT NULL,
  PRIMARY KEY(scan_id, idx));
CREATE TABLE checkpoints(key TEXT PRIMARY KEY, value BLOB NOT NULL, updated_at REAL NOT NULL);
)sql";

void create_schema(sqlite::Db& db) {
  db.exec("PRAGMA page_size = 65536");  // large blobs: fewer overflow pages
  db.exec("PRAGMA journal_mode = WAL");
  sqlite::Savepoint sp(db);
  db.exec(kSchema);
  sqlite::Stmt meta(db, "INSERT INTO meta(key, value) VALUES (?, ?)");
  meta.bind(1, std::string_view("format")).bind(2, std::string_view("vantage-scan-store")).run();
  meta.bind(1, std::string_view("schema_version"))
      .bind(2, std::string_view(std::to_string(kStoreSchemaVersion)))
      .run();
  db.exec(("PRAGMA application_id = " + std::to_string(kApplicationId)).c_str());
  db.exec(("PRAGMA user_version = " + std::to_string(kStoreSchemaVersion)).c_str());
  sp.release();
}

void verify_schema(sqlite::Db& db) {
  const std::int64_t app = db.query_int("PRAGMA application_id");
  const std::int64_t version = db.query_int("PRAGMA user_version");
  if (app != kApplicationId) {
    throw bad_input("not a Vantage store (an SQLite database of another application)",
                    {.file = db.path()});
  }
  if (version > kStoreSchemaVersion) {
    throw bad_input("store schema version " + std::to_string(version) +
                        " is newer than this vantage supports (" +
                        std::to_string(kStoreSchemaVersion) + "); upgrade vantage",
                    {.file = db.path()});
  }
  if (version < 1) {
    throw bad_input("unknown store schema version " + std::to_string(version),
                    {.file = db.path()});
  }
}

/// Brings a version-1 store to version 2 in one transaction (new columns are NULL).
void upgrade_schema(sqlite::Db& db) {
  sqlite::Savepoint sp(db);
  for (const char* column : kSchema2Columns) {
    db.exec((std::string("ALTER TABLE scans ADD COLUMN ") + column).c_str());
  }
  db.exec("UPDATE meta SET value = '2' WHERE key = 'schema_version'");
  db.exec("PRAGMA user_version = 2");
  sp.release();
}

}  // namespace

const char* to_string(RegistrationStatus status) noexcept {
  switch (status) {
    case RegistrationStatus::unregistered: return "unregistered";
    case RegistrationStatus::registered: return "registered";
    case RegistrationStatus::failed: return "failed";
  }
  return "unregistered";
}

void StoreOptions::validate() const {
  if (chunk_size < 1 || chunk_size > (1u << 24)) {
    throw bad_input("StoreOptions.chunk_size must be in 1..16777216 points, got " +
                    std::to_string(chunk_size));
  }
  if (compression_level < 1 || compression_level > 19) {
    throw bad_input("StoreOptions.compression_level must be in 1..19, got " +
                    std::to_string(compression_level));
  }
  if (busy_timeout_ms < 0) throw bad_input("StoreOptions.busy_timeout_ms must be >= 0");
}

ScanStore::ScanStore(const std::string& path, const StoreOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.validate();
  impl_->options = options;
  std::error_code ec;
  const bool exists = std::filesystem::exists(path, ec);
  if (!exists && !options.create_if_missing) {
    throw bad_input("no such store", {.file = path});
  }
  if (exists && std::filesystem::is_directory(path, ec)) {
    throw bad_input("is a directory, not a store", {.file = path});
  }
  // Before anything is opened or created: a second writer fails at once.
  if (!options.read_only) impl_->writer_lock.emplace(path);
  impl_->db = std::make_unique<sqlite::Db>(path, options.create_if_missing, options.read_only);
  auto& db = *impl_->db;
  sqlite3_busy_timeout(db.handle(), options.busy_timeout_ms);
  // An empty file (just created, or zero bytes) gets the schema; anything else must
  // be a store already. The first query also detects files that are not SQLite.
  const bool empty = db.query_int("SELECT count(*) FROM sqlite_master") == 0 &&
                     db.query_int("PRAGMA user_version") == 0 &&
                     db.query_int("PRAGMA application_id") == 0;
  if (empty) {
    if (!options.create_if_missing || options.read_only) {
      throw bad_input("not a Vantage store (an empty database)", {.file = path});
    }
    create_schema(db);
  } else {
    verify_schema(db);
  }
  impl_->scan_columns = kScanColumns;
  if (db.query_int("PRAGMA user_version") == 1) {
    if (options.read_only) {
      const std::string full = kScanColumns;
      impl_->scan_columns = full.substr(0, full.find(", init_cov")) + ", " + kSchema2Defaults;
    } else {
      upgrade_schema(db);
    }
  }
  if (!options.read_only) db.exec("PRAGMA synchronous = NORMAL");
  db.exec("PRAGMA foreign_keys = ON");
}

ScanStore::~ScanStore() = default;
ScanStore::ScanStore(ScanStore&&) noexcept = default;
ScanStore& ScanStore::operator=(ScanStore&&) noexcept = default;

const std::string& ScanStore::path() const noexcept { return impl_->db->path(); }

int ScanStore::schema_version() const {
  return static_cast<int>(impl_->db->query_int("PRAGMA user_version"));
}

void bind_pose(sqlite::Stmt& stmt, int first, const Pose& pose) {
  const Eigen::Quaterniond q(pose.rotation());
  const Eigen::Vector3d t = pose.translation();
  const double v[7] = {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
  for (int i = 0; i < 7; ++i) stmt.bind(first + i, v[i]);
}

namespace {
// The scans table is not covered by the chunks' checksums: every value read from it is
// checked before it sizes an allocation or a loop (issue 17), and a damaged record is a
// BadInput naming the scan and the column.
[[noreturn]] void damaged_record(const sqlite::Stmt& row, const std::string& what) {
  throw bad_input("damaged scan record: " + what, {.file = row.db().path(), .scan = row.int64(0)});
}

std::int64_t integer_in(const sqlite::Stmt& row, int col, const char* name, std::int64_t lo,
                        std::int64_t hi) {
  const std::int64_t v = row.int64(col);
  if (row.type(col) != SQLITE_INTEGER || v < lo || v > hi)
    damaged_record(row, std::string(name) + " is " + row.text(col) + ", not a whole number in " +
                            std::to_string(lo) + ".." + std::to_string(hi));
  return v;
}

Pose pose_from_columns(const sqlite::Stmt& row, int first) {
  Pose pose = Pose::Identity();
  const Eigen::Quaterniond q(row.real(first + 6), row.real(first + 3), row.real(first + 4),
                             row.real(first + 5));
  const Eigen::Vector3d t(row.real(first), row.real(first + 1), row.real(first + 2));
  if (!q.coeffs().allFinite() || !t.allFinite() || q.norm() < 1e-9)
    damaged_record(row, std::string(first == 4 ? "the initial" : "the registered") +
                            " pose is not a finite translation and a non-zero quaternion");
  pose.linear() = q.normalized().toRotationMatrix();
  pose.translation() = Eigen::Vector3d(row.real(first), row.real(first + 1), row.real(first + 2));
  return pose;
}
}  // namespace

ScanInfo scan_from_row(const sqlite::Stmt& row) {
  ScanInfo s;
  s.id = row.int64(0);
  s.meta.name = row.text(1);
  s.meta.sensor = row.text(2);
  s.meta.acquired_at = row.real(3);
  s.meta.T_world_scan = pose_from_columns(row, 4);
  if (!row.is_null(11)) s.T_world_scan_registered = pose_from_columns(row, 11);
  s.chunk_size = static_cast<std::uint32_t>(integer_in(row, 20, "chunk_size", 1, 1 << 24));
  s.chunk_count = static_cast<std::uint32_t>(integer_in(row, 19, "chunk_count", 0, UINT32_MAX));
  s.point_count = static_cast<std::uint64_t>(
      integer_in(row, 18, "point_count", 0, static_cast<std::int64_t>(s.chunk_count) * s.chunk_size));
  const auto fields = static_cast<std::uint32_t>(integer_in(
      row, 21, "fields", 0, chunk_codec::kAllFields));
  s.has_intensity = fields & chunk_codec::kIntensity;
  s.has_normals = fields & chunk_codec::kNormals;
  s.has_time = fields & chunk_codec::kTime;
  if (!row.is_null(22)) {
    s.bbox.min = Eigen::Vector3d(row.real(22), row.real(23), row.real(24));
    s.bbox.max = Eigen::Vector3d(row.real(25), row.real(26), row.real(27));
  }
  if (!row.is_null(28) && row.blob_size(28) == sizeof(double) * 36) {
    PoseCovariance c;
    std::memcpy(c.data(), row.blob(28), sizeof(double) * 36);  // column-major, little endian
    s.meta.covariance = c;
  }
  auto& reg = s.registration;
  const std::int64_t status = row.int64(29);
  reg.status = status == 1   ? RegistrationStatus::registered
               : status == 2 ? RegistrationStatus::failed
                             : RegistrationStatus::unregistered;
  if (!row.is_null(30)) reg.rmse = row.real(30);
  if (!row.is_null(31)) reg.inlier_fraction = row.real(31);
  if (!row.is_null(32)) reg.iterations = static_cast<int>(row.int64(32));
  if (!row.is_null(33)) reg.reference = row.int64(33);
  if (!row.is_null(34)) reg.note = row.text(34);
  // Stores written before the registration record: a registered pose means registered.
  if (reg.status == RegistrationStatus::unregistered && s.T_world_scan_registered) {
    reg.status = RegistrationStatus::registered;
  }
  return s;
}

std::vector<ScanInfo> ScanStore::scans() const {
  sqlite::Stmt q(*impl_->db,
                 ("SELECT " + impl_->scan_columns + " FROM scans ORDER BY id").c_str());
  std::vector<ScanInfo> out;
  while (q.step()) out.push_back(scan_from_row(q));
  return out;
}

ScanInfo ScanStore::scan(std::int64_t id) const {
  sqlite::Stmt q(*impl_->db,
                 ("SELECT " + impl_->scan_columns + " FROM scans WHERE id = ?").c_str());
  q.bind(1, id);
  if (!q.step()) throw bad_input("no such scan in the store", impl_->at_scan(id));
  return scan_from_row(q);
}

void ScanStore::set_registered_pose(std::int64_t id, const Pose& T_world_scan) {
  set_registration(id, T_world_scan, {.status = RegistrationStatus::registered});
}

void ScanStore::set_registration(std::int64_t id, const std::optional<Pose>& T_world_scan,
                                 const RegistrationQuality& quality) {
  sqlite::Savepoint sp(*impl_->db);
  if (T_world_scan) {
    sqlite::Stmt u(*impl_->db,
                   "UPDATE scans SET reg_tx=?, reg_ty=?, reg_tz=?, reg_qx=?, reg_qy=?, reg_qz=?, "
                   "reg_qw=? WHERE id=?");
    bind_pose(u, 1, *T_world_scan);
    u.bind(8, id);
    u.run();
  }
  sqlite::Stmt q(*impl_->db,
                 "UPDATE scans SET reg_status=?, reg_rmse=?, reg_inlier_fraction=?, "
                 "reg_iterations=?, reg_reference=?, reg_note=? WHERE id=?");
  q.bind(1, static_cast<std::int64_t>(quality.status)).bind(2, quality.rmse);
  q.bind(3, quality.inlier_fraction).bind(4, static_cast<std::int64_t>(quality.iterations));
  q.bind(5, quality.reference).bind(6, std::string_view(quality.note)).bind(7, id);
  q.run();
  if (sqlite3_changes(impl_->db->handle()) == 0) {
    throw bad_input("no such scan in the store", impl_->at_scan(id));
  }
  sp.release();
}

void ScanStore::put_checkpoint(const std::string& key, const std::string& value) {
  sqlite::Stmt u(*impl_->db,
                 "INSERT INTO checkpoints(key, value, updated_at) VALUES (?, ?, "
                 "(julianday('now') - 2440587.5) * 86400.0) ON CONFLICT(key) DO UPDATE SET value=excluded.value, "
                 "updated_at=excluded.updated_at");
  u.bind(1, std::string_view(key)).bind_blob(2, value.data(), value.size()).run();
}

std::optional<std::string> ScanStore::checkpoint(const std::string& key) const {
  sqlite::Stmt q(*impl_->db, "SELECT value FROM checkpoints WHERE key = ?");
  q.bind(1, std::string_view(key));
  if (!q.step()) return std::nullopt;
  return std::string(static_cast<const char*>(q.blob(0)), q.blob_size(0));
}

struct ScanStore::Transaction::Impl {
  sqlite::Savepoint savepoint;
  explicit Impl(sqlite::Db& db) : savepoint(db) {}
};

ScanStore::Transaction::Transaction(ScanStore& store)
    : impl_(std::make_unique<Impl>(*store.impl_->db)) {}
ScanStore::Transaction::~Transaction() = default;
void ScanStore::Transaction::commit() { impl_->savepoint.release(); }

}  // namespace vantage
