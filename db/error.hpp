#pragma once

#include <stdexcept>
#include <string>

namespace wetbase::db {

// What went wrong, in the terms a user acts on. Derived from the SQLite result code (and, for
// write failures, the operating system's errno), so callers branch on this, not on codes.
enum class ErrorKind {
  kBusy,          // SQLITE_BUSY / SQLITE_LOCKED: another connection held a lock past the timeout
  kDiskFull,      // SQLITE_FULL, or a write refused with ENOSPC / EFBIG / EDQUOT
  kCorrupt,       // SQLITE_CORRUPT: the file is damaged (truncated, overwritten)
  kNotADatabase,  // SQLITE_NOTADB, or an SQLite file that is not a wetbase database
  kSchemaTooNew,  // PRAGMA user_version above what this binary knows
  kCannotOpen,    // SQLITE_CANTOPEN: missing folder, no permission
  kConstraint,    // SQLITE_CONSTRAINT: a uniqueness / check / foreign-key rule refused a write
  kReadOnly,      // SQLITE_READONLY
  kIo,            // other SQLITE_IOERR
  kInvalidInput,  // an argument the db layer refuses before SQL (bad JSON, unknown test)
  kOther,
};

// The one exception type of db/. what() names the operation, the file, SQLite's own message,
// the symbolic code and, for the kinds a user can act on, what to do. Example:
//   "lease next job on /data/w.db: database is locked [SQLITE_BUSY] (another connection held
//    the write lock longer than the 5000 ms busy timeout; nothing was written)"
class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, int sqlite_code, int system_errno, std::string operation, std::string path,
        std::string detail);

  ErrorKind kind() const { return kind_; }
  int sqlite_code() const { return sqlite_code_; }    // extended result code; 0 if none
  int system_errno() const { return system_errno_; }  // errno of the failed I/O; 0 if none
  const std::string& operation() const { return operation_; }
  const std::string& path() const { return path_; }
  const std::string& detail() const { return detail_; }  // SQLite's message, without context

  // The same error, re-labelled with a higher-level operation ("complete job 17").
  Error with_operation(const std::string& operation) const;

 private:
  ErrorKind kind_;
  int sqlite_code_;
  int system_errno_;
  std::string operation_;
  std::string path_;
  std::string detail_;
};

// Kind of an SQLite extended result code (plus errno for I/O errors).
ErrorKind kind_of(int sqlite_code, int system_errno);
// "SQLITE_BUSY", "SQLITE_IOERR_WRITE", ... for the codes we name; "SQLITE_<n>" otherwise.
std::string code_name(int sqlite_code);
const char* kind_name(ErrorKind kind);

// SQLite's errno of a failed write is often lost (later system calls overwrite errno before
// SQLite reads it), so after a write error this finds which limit the database's files are at:
// ENOSPC when the file system is (nearly) full, EFBIG when the file or its WAL is at
// RLIMIT_FSIZE, 0 when neither.
int diagnose_write_failure(const std::string& path);

}  // namespace wetbase::db
