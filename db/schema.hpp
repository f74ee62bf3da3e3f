#pragma once

#include "db/sqlite.hpp"

namespace wetbase::db {

// The schema version this binary writes (PRAGMA user_version). db/README.md has the rule:
// migrations are append-only; each one moves the file from version n - 1 to n in one
// transaction, and a released migration is never edited.
inline constexpr int kSchemaVersion = 3;
// PRAGMA application_id of a wetbase database ("WETB" in ASCII).
inline constexpr std::int64_t kApplicationId = 0x57455442;

// Brings the file to `target` (default: kSchemaVersion), one transaction per step. Refuses
// (ErrorKind::kSchemaTooNew) a file newer than this binary, naming both versions, and
// (kNotADatabase) an SQLite file with tables of its own but no wetbase version. Safe when two
// processes open a fresh file at once: the version is re-read inside each step's write lock.
// Returns the version the file had before.
int migrate(Database& db, int target = kSchemaVersion);

int schema_version(Database& db);

}  // namespace wetbase::db
