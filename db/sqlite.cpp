#include "db/sqlite.hpp"

#include <chrono>
#include <thread>

#include <sqlite3.h>

#include <cerrno>
#include <utility>

namespace wetbase::db {
namespace {

// The first line of a statement's SQL, as the operation name of an error raised by it.
std::string sql_label(std::string_view sql) {
  std::string s(sql.substr(0, 80));
  for (char& c : s) {
    if (c == '\n' || c == '\t')
      c = ' ';
  }
  return "SQL `" + s + (sql.size() > 80 ? "...`" : "`");
}

}  // namespace

Database::Database(const std::string& path, const OpenOptions& options)
    : path_(path), busy_timeout_ms_(options.busy_timeout_ms) {
  const int flags = SQLITE_OPEN_READWRITE | (options.create ? SQLITE_OPEN_CREATE : 0) |
                    SQLITE_OPEN_NOMUTEX | SQLITE_OPEN_EXRESCODE;
  const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    Error e = db_ ? error(rc, "open database")
                  : Error(kind_of(rc, 0), rc, 0, "open database", path, sqlite3_errstr(rc));
    sqlite3_close(db_);
    db_ = nullptr;
    throw e;
  }
  sqlite3_extended_result_codes(db_, 1);
  try {
    sqlite3_busy_timeout(db_, options.busy_timeout_ms);
    // journal_mode is the first statement to read the file: a file that is not SQLite fails
    // here with SQLITE_NOTADB.
    // Switching a fresh file to WAL takes an exclusive lock, and SQLite answers SQLITE_BUSY at
    // once, without the busy handler, while another process opens the same fresh file (seen:
    // four workers starting together). So the switch is retried, every 10 ms, up to the busy
    // timeout.
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::milliseconds(options.busy_timeout_ms);
    for (;;) {
      try {
        Statement wal(*this, "PRAGMA journal_mode=WAL");
        if (!wal.step() || wal.text(0) != "wal") {
          throw Error(ErrorKind::kOther, 0, 0, "open database", path_,
                      "could not switch to WAL journal mode");
        }
        break;
      } catch (const Error& e) {
        if (e.kind() != ErrorKind::kBusy || std::chrono::steady_clock::now() >= deadline)
          throw;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
    exec("PRAGMA synchronous=FULL; PRAGMA foreign_keys=ON;", "open database");
  } catch (const Error& e) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw e.with_operation("open database");
  }
}

Database::~Database() {
  if (db_)
    sqlite3_close(db_);  // every Statement is finalized first (they borrow the Database)
}

Database::Database(Database&& other) noexcept
    : db_(std::exchange(other.db_, nullptr)),
      path_(std::move(other.path_)),
      busy_timeout_ms_(other.busy_timeout_ms_) {}

Database& Database::operator=(Database&& other) noexcept {
  if (this != &other) {
    if (db_)
      sqlite3_close(db_);
    db_ = std::exchange(other.db_, nullptr);
    path_ = std::move(other.path_);
    busy_timeout_ms_ = other.busy_timeout_ms_;
  }
  return *this;
}

Error Database::error(int code, const std::string& operation) const {
  const int extended = db_ ? sqlite3_extended_errcode(db_) : code;
  int sys = db_ ? sqlite3_system_errno(db_) : 0;
  const int c = (extended & 0xff) == (code & 0xff) ? extended : code;
  const bool write_failed = c == SQLITE_FULL || c == SQLITE_IOERR_WRITE ||
                            c == SQLITE_IOERR_TRUNCATE || c == SQLITE_IOERR_SHMSIZE;
  if (write_failed && sys != ENOSPC && sys != EFBIG && sys != EDQUOT) {
    if (const int d = diagnose_write_failure(path_); d != 0)
      sys = d;
  }
  std::string detail = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(code);
  if ((c & 0xff) == SQLITE_BUSY) {
    detail += " after the " + std::to_string(busy_timeout_ms_) + " ms busy timeout";
  }
  return Error(kind_of(c, sys), c, sys, operation, path_, detail);
}

void Database::exec(std::string_view sql, const std::string& operation) {
  const std::string s(sql);
  const int rc = sqlite3_exec(db_, s.c_str(), nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK)
    throw error(rc, operation);
}

std::int64_t Database::pragma_int(const std::string& name) {
  Statement s(*this, "PRAGMA " + name);
  if (!s.step()) {
    throw Error(ErrorKind::kOther, 0, 0, "PRAGMA " + name, path_, "returned no row");
  }
  return s.int64(0);
}

bool Database::in_transaction() const {
  return sqlite3_get_autocommit(db_) == 0;
}
std::int64_t Database::last_insert_rowid() const {
  return sqlite3_last_insert_rowid(db_);
}
int Database::changes() const {
  return sqlite3_changes(db_);
}

Statement::Statement(Database& db, std::string_view sql) : db_(db), sql_(sql) {
  const int rc =
      sqlite3_prepare_v2(db_.handle(), sql_.data(), static_cast<int>(sql_.size()), &stmt_, nullptr);
  if (rc != SQLITE_OK)
    throw db_.error(rc, "prepare " + sql_label(sql_));
}

Statement::~Statement() {
  sqlite3_finalize(stmt_);
}

Statement& Statement::bind(int index, std::int64_t value) {
  const int rc = sqlite3_bind_int64(stmt_, index, value);
  if (rc != SQLITE_OK)
    throw db_.error(rc, "bind " + sql_label(sql_));
  return *this;
}

Statement& Statement::bind(int index, double value) {
  const int rc = sqlite3_bind_double(stmt_, index, value);
  if (rc != SQLITE_OK)
    throw db_.error(rc, "bind " + sql_label(sql_));
  return *this;
}

Statement& Statement::bind(int index, std::string_view value) {
  const int rc =
      sqlite3_bind_text64(stmt_, index, value.data(), value.size(), SQLITE_TRANSIENT, SQLITE_UTF8);
  if (rc != SQLITE_OK)
    throw db_.error(rc, "bind " + sql_label(sql_));
  return *this;
}

Statement& Statement::bind(int index, std::nullptr_t) {
  const int rc = sqlite3_bind_null(stmt_, index);
  if (rc != SQLITE_OK)
    throw db_.error(rc, "bind " + sql_label(sql_));
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW)
    return true;
  if (rc == SQLITE_DONE)
    return false;
  Error e = db_.error(rc, sql_label(sql_));
  sqlite3_reset(stmt_);
  throw e;
}

void Statement::run() {
  while (step()) {
  }
}

void Statement::reset() {
  sqlite3_reset(stmt_);
}

bool Statement::is_null(int column) const {
  return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}
std::int64_t Statement::int64(int column) const {
  return sqlite3_column_int64(stmt_, column);
}
double Statement::real(int column) const {
  return sqlite3_column_double(stmt_, column);
}
std::string Statement::text(int column) const {
  const unsigned char* p = sqlite3_column_text(stmt_, column);
  const int n = sqlite3_column_bytes(stmt_, column);
  return p ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(n))
           : std::string();
}
std::optional<std::int64_t> Statement::optional_int64(int column) const {
  if (is_null(column))
    return std::nullopt;
  return int64(column);
}
std::optional<double> Statement::optional_real(int column) const {
  if (is_null(column))
    return std::nullopt;
  return real(column);
}
std::optional<std::string> Statement::optional_text(int column) const {
  if (is_null(column))
    return std::nullopt;
  return text(column);
}

Transaction::Transaction(Database& db, TransactionKind kind, std::string operation)
    : db_(db), operation_(std::move(operation)) {
  db_.exec(kind == TransactionKind::kImmediate ? "BEGIN IMMEDIATE" : "BEGIN DEFERRED",
           operation_ + " (begin transaction)");
  open_ = true;
}

Transaction::~Transaction() {
  // After SQLITE_FULL or an I/O error SQLite may already have rolled the transaction back;
  // then there is nothing to undo.
  if (open_ && db_.in_transaction()) {
    sqlite3_exec(db_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
  }
}

void Transaction::commit() {
  db_.exec("COMMIT", operation_ + " (commit)");
  open_ = false;
}

}  // namespace wetbase::db
