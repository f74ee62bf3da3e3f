#include "db/error.hpp"

#include <sqlite3.h>

#include <sys/resource.h>
#include <sys/statvfs.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace wetbase::db {
namespace {

// What a user can do about each kind; empty where SQLite's message says enough.
std::string hint(ErrorKind kind, int system_errno) {
  switch (kind) {
    case ErrorKind::kBusy:
      return "another connection held the lock longer than the busy timeout; nothing was "
             "written by this operation; retry when the other writer is done";
    case ErrorKind::kDiskFull:
      return std::string("the disk or the file-size limit is full") +
             (system_errno != 0 ? std::string(" (") + std::strerror(system_errno) + ")" : "") +
             "; this transaction was rolled back, every committed one is intact";
    case ErrorKind::kCorrupt:
      return "the file is damaged; run `wetbase db check` and restore the last backup";
    case ErrorKind::kNotADatabase:
      return "wrong file, or its header was overwritten; restore the last backup";
    default:
      return "";
  }
}

std::string compose(ErrorKind kind, int code, int system_errno, const std::string& operation,
                    const std::string& path, const std::string& detail) {
  std::string m = operation;
  if (!path.empty())
    m += " on " + path;
  m += ": " + detail;
  if (code != 0)
    m += " [" + code_name(code) + "]";
  const std::string h = hint(kind, system_errno);
  if (!h.empty())
    m += " (" + h + ")";
  return m;
}

}  // namespace

// SQLite's errno of a failed write is often lost (later system calls overwrite errno before
// SQLite reads it): after a write error, find which limit the files of the database are at.
// ENOSPC when the file system has less than two of SQLite's largest pages (64 KiB) plus frame
// header free, EFBIG when the database or its WAL is that close to RLIMIT_FSIZE; 0 otherwise.
int diagnose_write_failure(const std::string& path) {
  constexpr std::uintmax_t kMargin = 2 * (65536 + 24);
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path p = fs::absolute(path, ec);
  struct statvfs vfs {};
  if (!ec && statvfs(p.parent_path().c_str(), &vfs) == 0 &&
      static_cast<std::uintmax_t>(vfs.f_bavail) * vfs.f_frsize < kMargin) {
    return ENOSPC;
  }
  rlimit limit{};
  if (getrlimit(RLIMIT_FSIZE, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY) {
    for (const std::string& f : {path, path + "-wal", path + "-journal"}) {
      const std::uintmax_t size = fs::file_size(f, ec);
      if (!ec && size + kMargin >= limit.rlim_cur)
        return EFBIG;
    }
  }
  return 0;
}

Error::Error(ErrorKind kind, int sqlite_code, int system_errno, std::string operation,
             std::string path, std::string detail)
    : std::runtime_error(compose(kind, sqlite_code, system_errno, operation, path, detail)),
      kind_(kind),
      sqlite_code_(sqlite_code),
      system_errno_(system_errno),
      operation_(std::move(operation)),
      path_(std::move(path)),
      detail_(std::move(detail)) {}

Error Error::with_operation(const std::string& operation) const {
  return Error(kind_, sqlite_code_, system_errno_, operation, path_, detail_);
}

ErrorKind kind_of(int sqlite_code, int system_errno) {
  switch (sqlite_code & 0xff) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return ErrorKind::kBusy;
    case SQLITE_FULL:
      return ErrorKind::kDiskFull;
    case SQLITE_CORRUPT:
      return ErrorKind::kCorrupt;
    case SQLITE_NOTADB:
      return ErrorKind::kNotADatabase;
    case SQLITE_CANTOPEN:
      return ErrorKind::kCannotOpen;
    case SQLITE_CONSTRAINT:
      return ErrorKind::kConstraint;
    case SQLITE_READONLY:
      return ErrorKind::kReadOnly;
    case SQLITE_IOERR:
      // SQLite reports SQLITE_FULL only for ENOSPC on a short write; a write refused outright
      // by a quota or RLIMIT_FSIZE (EFBIG) arrives as SQLITE_IOERR_WRITE: the same to a user.
      if (system_errno == ENOSPC || system_errno == EFBIG || system_errno == EDQUOT) {
        return ErrorKind::kDiskFull;
      }
      return ErrorKind::kIo;
    default:
      return ErrorKind::kOther;
  }
}

std::string code_name(int code) {
  switch (code) {
    case SQLITE_ERROR:
      return "SQLITE_ERROR";
    case SQLITE_BUSY:
      return "SQLITE_BUSY";
    case SQLITE_BUSY_SNAPSHOT:
      return "SQLITE_BUSY_SNAPSHOT";
    case SQLITE_LOCKED:
      return "SQLITE_LOCKED";
    case SQLITE_FULL:
      return "SQLITE_FULL";
    case SQLITE_CORRUPT:
      return "SQLITE_CORRUPT";
    case SQLITE_NOTADB:
      return "SQLITE_NOTADB";
    case SQLITE_CANTOPEN:
      return "SQLITE_CANTOPEN";
    case SQLITE_CONSTRAINT:
      return "SQLITE_CONSTRAINT";
    case SQLITE_CONSTRAINT_UNIQUE:
      return "SQLITE_CONSTRAINT_UNIQUE";
    case SQLITE_CONSTRAINT_PRIMARYKEY:
      return "SQLITE_CONSTRAINT_PRIMARYKEY";
    case SQLITE_CONSTRAINT_FOREIGNKEY:
      return "SQLITE_CONSTRAINT_FOREIGNKEY";
    case SQLITE_CONSTRAINT_CHECK:
      return "SQLITE_CONSTRAINT_CHECK";
    case SQLITE_CONSTRAINT_NOTNULL:
      return "SQLITE_CONSTRAINT_NOTNULL";
    case SQLITE_READONLY:
      return "SQLITE_READONLY";
    case SQLITE_IOERR:
      return "SQLITE_IOERR";
    case SQLITE_IOERR_WRITE:
      return "SQLITE_IOERR_WRITE";
    case SQLITE_IOERR_READ:
      return "SQLITE_IOERR_READ";
    case SQLITE_IOERR_SHORT_READ:
      return "SQLITE_IOERR_SHORT_READ";
    case SQLITE_IOERR_FSYNC:
      return "SQLITE_IOERR_FSYNC";
    case SQLITE_IOERR_TRUNCATE:
      return "SQLITE_IOERR_TRUNCATE";
    case SQLITE_MISUSE:
      return "SQLITE_MISUSE";
    case SQLITE_RANGE:
      return "SQLITE_RANGE";
    default:
      return "SQLITE_" + std::to_string(code);
  }
}

const char* kind_name(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kBusy:
      return "busy";
    case ErrorKind::kDiskFull:
      return "disk-full";
    case ErrorKind::kCorrupt:
      return "corrupt";
    case ErrorKind::kNotADatabase:
      return "not-a-database";
    case ErrorKind::kSchemaTooNew:
      return "schema-too-new";
    case ErrorKind::kCannotOpen:
      return "cannot-open";
    case ErrorKind::kConstraint:
      return "constraint";
    case ErrorKind::kReadOnly:
      return "read-only";
    case ErrorKind::kIo:
      return "io";
    case ErrorKind::kInvalidInput:
      return "invalid-input";
    case ErrorKind::kOther:
      return "other";
  }
  return "other";
}

}  // namespace wetbase::db
