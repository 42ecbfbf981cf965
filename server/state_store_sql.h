// A minimal RAII layer over SQLite for the StateStore: prepared statements with bound
// parameters, errors turned into Status naming the SQL and SQLite's message.
//
// Thread-safety: like the sqlite3 connection it wraps, one thread at a time.
#ifndef FEDEC_SERVER_STATE_STORE_SQL_H_
#define FEDEC_SERVER_STATE_STORE_SQL_H_

#include <sqlite3.h>

#include <cstdint>
#include <string>
#include <string_view>

#include "common/base/statusor.h"
#include "fmt/format.h"

namespace fedec::server::sql {

inline Status Error(sqlite3* db, std::string_view what) {
  const int code = sqlite3_extended_errcode(db);
  const std::string message = fmt::format("sqlite {}: {} (code {})", what, sqlite3_errmsg(db),
                                          code);
  // SQLITE_IOERR (fsync, write) and SQLITE_CORRUPT leave no safe way to continue.
  if ((code & 0xff) == SQLITE_IOERR || (code & 0xff) == SQLITE_CORRUPT ||
      (code & 0xff) == SQLITE_FULL) {
    return DataLossError(message);
  }
  return InternalError(message);
}

inline Status Exec(sqlite3* db, const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    sqlite3_free(err);
    return Error(db, sql);
  }
  return OkStatus();
}

// A prepared statement; Bind* take 1-based indices as SQLite does.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db), sql_(sql) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) stmt_ = nullptr;
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& Bind(int i, int64_t v) {
    if (stmt_) sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  Statement& BindText(int i, std::string_view v) {
    if (stmt_) sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()),
                                 SQLITE_TRANSIENT);
    return *this;
  }
  Statement& BindBlob(int i, const void* data, size_t size) {
    if (stmt_) sqlite3_bind_blob(stmt_, i, size ? data : "", static_cast<int>(size),
                                 SQLITE_TRANSIENT);
    return *this;
  }
  Statement& BindNull(int i) {
    if (stmt_) sqlite3_bind_null(stmt_, i);
    return *this;
  }

  // True when a row is available, false when done.
  StatusOr<bool> Step() {
    if (!stmt_) return Error(db_, fmt::format("preparing '{}'", sql_));
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    return Error(db_, fmt::format("running '{}'", sql_));
  }
  // Runs a statement that returns no rows.
  Status Run() {
    StatusOr<bool> row = Step();
    return row.ok() ? OkStatus() : row.status();
  }

  int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  bool IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  std::string Text(int col) const {
    const unsigned char* p = sqlite3_column_text(stmt_, col);
    return p ? std::string(reinterpret_cast<const char*>(p),
                           static_cast<size_t>(sqlite3_column_bytes(stmt_, col)))
             : std::string();
  }
  std::string Blob(int col) const {
    const void* p = sqlite3_column_blob(stmt_, col);
    return p ? std::string(static_cast<const char*>(p),
                           static_cast<size_t>(sqlite3_column_bytes(stmt_, col)))
             : std::string();
  }

 private:
  sqlite3* db_;
  const char* sql_;
  sqlite3_stmt* stmt_ = nullptr;
};

// BEGIN IMMEDIATE ... COMMIT; rolls back if not committed.
class Transaction {
 public:
  explicit Transaction(sqlite3* db) : db_(db) { begun_ = Exec(db, "BEGIN IMMEDIATE"); }
  ~Transaction() {
    if (begun_.ok() && !done_) Exec(db_, "ROLLBACK").IgnoreError();
  }
  const Status& begun() const { return begun_; }
  Status Commit() {
    done_ = true;
    return Exec(db_, "COMMIT");
  }

 private:
  sqlite3* db_;
  Status begun_;
  bool done_ = false;
};

}  // namespace fedec::server::sql

#endif  // FEDEC_SERVER_STATE_STORE_SQL_H_
