#pragma once
// A thin RAII layer over the SQLite C API for the scan store. Errors become
// vantage::Error naming the store's file. Not thread-safe: one Db per thread.
#include <sqlite3.h>

#include <cstdint>
#include <string>
#include <string_view>

namespace vantage::sqlite {

class Db;

class Stmt {
 public:
  Stmt(Db& db, const char* sql);
  ~Stmt();
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  Stmt& bind(int index, std::int64_t v);
  Stmt& bind(int index, double v);
  Stmt& bind(int index, std::string_view text);
  Stmt& bind_blob(int index, const void* data, std::size_t size);
  Stmt& bind_null(int index);

  /// Steps once: true when a row is available, false when done.
  bool step();
  /// Steps to completion (for statements without result rows).
  void run();
  void reset();

  std::int64_t int64(int col) const { return sqlite3_column_int64(stmt_, col); }
  double real(int col) const { return sqlite3_column_double(stmt_, col); }
  bool is_null(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  /// SQLITE_INTEGER, SQLITE_FLOAT, SQLITE_TEXT, SQLITE_BLOB or SQLITE_NULL.
  int type(int col) const { return sqlite3_column_type(stmt_, col); }
  Db& db() const { return db_; }
  std::string text(int col) const;
  const void* blob(int col) const { return sqlite3_column_blob(stmt_, col); }
  std::size_t blob_size(int col) const {
    return static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col));
  }

 private:
  Db& db_;
  sqlite3_stmt* stmt_ = nullptr;
};

class Db {
 public:
  /// Opens (or, with create, creates) the database file; throws a BadInput Error
  /// naming the file when it cannot be opened.
  Db(const std::string& path, bool create, bool read_only);
  ~Db();
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;

  void exec(const char* sql);
  /// The first column of the first row of `sql` as an integer.
  std::int64_t query_int(const char* sql);
  sqlite3* handle() const noexcept { return db_; }
  const std::string& path() const noexcept { return path_; }
  /// Throws the Error for the last failure, prefixed with `what`.
  [[noreturn]] void fail(const std::string& what, int code) const;

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
};

/// RAII savepoint: nested transactions that roll back unless released.
class Savepoint {
 public:
  explicit Savepoint(Db& db);
  ~Savepoint();
  Savepoint(const Savepoint&) = delete;
  Savepoint& operator=(const Savepoint&) = delete;
  void release();

 private:
  Db& db_;
  std::string name_;
  bool done_ = false;
};

}  // namespace vantage::sqlite
