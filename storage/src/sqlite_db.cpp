#include "sqlite_db.hpp"

#include <atomic>
#include <cerrno>

#include "vantage/engine/error.hpp"
#include "vantage/storage/atomic_file.hpp"

namespace vantage::sqlite {

Db::Db(const std::string& path, bool create, bool read_only) : path_(path) {
  int flags = read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
  if (create && !read_only) flags |= SQLITE_OPEN_CREATE;
  flags |= SQLITE_OPEN_NOMUTEX;  // one connection per thread (see scan_store.hpp)
  const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    std::string msg = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    sqlite3_close(db_);
    db_ = nullptr;
    throw bad_input("cannot open store: " + msg, {.file = path});
  }
  sqlite3_extended_result_codes(db_, 1);
}

Db::~Db() { sqlite3_close_v2(db_); }

void Db::fail(const std::string& what, int code) const {
  const std::string msg = what + ": " + (db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(code));
  const int primary = code & 0xff;
  // A full disk: SQLITE_FULL for ENOSPC, SQLITE_IOERR_WRITE (or _TRUNCATE, _FSYNC) for a
  // file beyond RLIMIT_FSIZE (EFBIG) or a quota. The transaction is rolled back; the
  // store stays as its last commit left it (issue 17).
  const int sys = db_ ? sqlite3_system_errno(db_) : 0;
  if (primary == SQLITE_FULL || (primary == SQLITE_IOERR && is_out_of_space(sys))) {
    throw_write_error(path_, sys ? sys : ENOSPC, "the store");
  }
  // A file that is not a database, or is damaged, is bad input; anything else (disk
  // full, I/O error, a lock held too long) is a failure at run time. The statements are
  // the store's own, fixed and tested, so a plain SQL error ("malformed database
  // schema", "unsupported file format", "no such table: chunks") or a datatype mismatch
  // comes from the file: a damaged store, or one of another schema (issue 17's fuzzing).
  // So does "out of memory": SQLite reports a header it cannot believe (a freelist or
  // schema cookie of 0xFF bytes) that way at 50 MB of use; a real exhaustion of memory
  // would be std::bad_alloc in the store's own buffers first.
  if (primary == SQLITE_NOTADB || primary == SQLITE_CORRUPT) {
    throw bad_input(primary == SQLITE_NOTADB ? "not a Vantage store (not an SQLite database)"
                                             : "store is corrupt: " + msg,
                    {.file = path_});
  }
  if (primary == SQLITE_ERROR || primary == SQLITE_SCHEMA || primary == SQLITE_MISMATCH ||
      primary == SQLITE_FORMAT || primary == SQLITE_NOMEM)
    throw bad_input("store is damaged or not of this schema: " + msg, {.file = path_});
  throw runtime_failure(msg, {.file = path_});
}

void Db::exec(const char* sql) {
  char* err = nullptr;
  const int rc = sqlite3_exec(db_, sql, nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    sqlite3_free(err);
    fail(std::string("SQL failed (") + sql + ")", rc);
  }
}

std::int64_t Db::query_int(const char* sql) {
  Stmt stmt(*this, sql);
  return stmt.step() ? stmt.int64(0) : 0;
}

Stmt::Stmt(Db& db, const char* sql) : db_(db) {
  const int rc = sqlite3_prepare_v2(db.handle(), sql, -1, &stmt_, nullptr);
  if (rc != SQLITE_OK) db_.fail(std::string("cannot prepare '") + sql + "'", rc);
}

Stmt::~Stmt() { sqlite3_finalize(stmt_); }

Stmt& Stmt::bind(int index, std::int64_t v) {
  sqlite3_bind_int64(stmt_, index, v);
  return *this;
}
Stmt& Stmt::bind(int index, double v) {
  sqlite3_bind_double(stmt_, index, v);
  return *this;
}
Stmt& Stmt::bind(int index, std::string_view text) {
  sqlite3_bind_text(stmt_, index, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT);
  return *this;
}
Stmt& Stmt::bind_blob(int index, const void* data, std::size_t size) {
  sqlite3_bind_blob64(stmt_, index, data, size, SQLITE_STATIC);
  return *this;
}
Stmt& Stmt::bind_null(int index) {
  sqlite3_bind_null(stmt_, index);
  return *this;
}

bool Stmt::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  db_.fail(std::string("SQL failed (") + sqlite3_sql(stmt_) + ")", rc);
}

void Stmt::run() {
  while (step()) {
  }
  reset();
}

void Stmt::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

std::string Stmt::text(int col) const {
  const auto* p = sqlite3_column_text(stmt_, col);
  return p ? std::string(reinterpret_cast<const char*>(p),
                         static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col)))
           : std::string();
}

Savepoint::Savepoint(Db& db) : db_(db) {
  static std::atomic<std::uint64_t> counter{0};
  name_ = "sp" + std::to_string(counter++);
  db_.exec(("SAVEPOINT " + name_).c_str());
}

Savepoint::~Savepoint() {
  if (done_) return;
  // Roll back and drop the savepoint; errors here cannot be reported.
  sqlite3_exec(db_.handle(), ("ROLLBACK TO " + name_ + "; RELEASE " + name_).c_str(), nullptr,
               nullptr, nullptr);
}

void Savepoint::release() {
  db_.exec(("RELEASE " + name_).c_str());
  done_ = true;
}

}  // namespace vantage::sqlite
