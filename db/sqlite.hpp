#pragma once

// The RAII layer over the SQLite C API: a connection, a prepared statement, a transaction.
// Nothing here knows wetbase's schema; store.hpp builds the repositories on it.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "db/error.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace wetbase::db {

struct OpenOptions {
  // How long a connection waits for another one's lock before SQLITE_BUSY (unit: ms).
  int busy_timeout_ms = 5000;
  bool create = true;  // create the file when missing
};

// One connection. Opening sets, per connection: journal_mode=WAL (readers never block the
// writer and see a consistent snapshot), synchronous=FULL (every commit is fsynced into the WAL,
// so a finished result survives a power loss, not only a crash: the cost is one fsync per
// commit, and wetbase commits a few times a minute), foreign_keys=ON, busy_timeout.
class Database {
 public:
  Database(const std::string& path, const OpenOptions& options = {});
  ~Database();
  Database(Database&& other) noexcept;
  Database& operator=(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  // Runs SQL with no parameters and no rows (DDL, PRAGMA settings); several statements allowed.
  void exec(std::string_view sql, const std::string& operation);
  // Value of a PRAGMA that returns one integer (user_version, application_id, ...).
  std::int64_t pragma_int(const std::string& name);

  const std::string& path() const { return path_; }
  int busy_timeout_ms() const { return busy_timeout_ms_; }
  sqlite3* handle() { return db_; }
  bool in_transaction() const;
  std::int64_t last_insert_rowid() const;
  int changes() const;  // rows changed by the last INSERT / UPDATE / DELETE

  // An Error for the connection's current error state (the last failed call's code and message).
  Error error(int code, const std::string& operation) const;

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
  int busy_timeout_ms_ = 0;
};

// A prepared statement. Parameters are 1-based (SQLite's convention), columns 0-based.
class Statement {
 public:
  Statement(Database& db, std::string_view sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
  Statement& bind(int index, double value);
  Statement& bind(int index, std::string_view value);
  Statement& bind(int index, const std::string& value) {
    return bind(index, std::string_view(value));
  }
  Statement& bind(int index, const char* value) { return bind(index, std::string_view(value)); }
  Statement& bind(int index, std::nullptr_t);
  template <class T>
  Statement& bind(int index, const std::optional<T>& value) {
    return value ? bind(index, *value) : bind(index, nullptr);
  }
  // Binds the arguments to parameters 1, 2, ... in order.
  template <class... A>
  Statement& bind_all(const A&... args) {
    int i = 0;
    (bind(++i, args), ...);
    return *this;
  }

  // Advances: true when a row is ready, false when done. Throws Error on failure.
  bool step();
  // Steps a statement that returns no rows (or whose rows are not wanted) to completion.
  void run();
  void reset();  // ready to step again; bindings kept

  bool is_null(int column) const;
  std::int64_t int64(int column) const;
  double real(int column) const;
  std::string text(int column) const;
  std::optional<std::int64_t> optional_int64(int column) const;
  std::optional<double> optional_real(int column) const;
  std::optional<std::string> optional_text(int column) const;

 private:
  Database& db_;
  sqlite3_stmt* stmt_ = nullptr;
  std::string sql_;
};

enum class TransactionKind {
  kDeferred,   // a read snapshot: the lock is taken by the first statement (BEGIN)
  kImmediate,  // a write: takes the write lock at BEGIN, so it cannot fail later with BUSY
};

// BEGIN at construction, ROLLBACK at destruction unless commit() was called.
class Transaction {
 public:
  Transaction(Database& db, TransactionKind kind, std::string operation);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  Database& db_;
  std::string operation_;
  bool open_ = false;
};

}  // namespace wetbase::db
