#include "db/schema.hpp"

#include <array>
#include <string>

namespace wetbase::db {
namespace {

// Migration n takes the file from version n - 1 to n. Append only; never edit a shipped one.
// Units are in the column names (SI or the unit-suffixed user units of DESIGN.md); times are
// Unix epoch milliseconds (UTC).
constexpr std::array<const char*, kSchemaVersion> kMigrations = {
    // 1: sweeps, their runs (which are also the job queue), results and histories.
    R"sql(
CREATE TABLE sweeps (
  id INTEGER PRIMARY KEY,
  definition_json TEXT NOT NULL,           -- canonical JSON (keys sorted)
  definition_hash TEXT NOT NULL UNIQUE,    -- FNV-1a 64 of definition_json, 16 hex digits
  status TEXT NOT NULL DEFAULT 'active' CHECK (status IN ('active', 'finished')),
  created_unix_ms INTEGER NOT NULL,
  finished_unix_ms INTEGER                 -- set when no run is queued or running
);

CREATE TABLE runs (
  id INTEGER PRIMARY KEY,
  sweep_id INTEGER NOT NULL REFERENCES sweeps(id) ON DELETE CASCADE,
  test TEXT NOT NULL CHECK (test IN ('lwd', 'dcp')),
  procedure_json TEXT NOT NULL,            -- the full resolved procedure, canonical JSON
  procedure_hash TEXT NOT NULL,            -- FNV-1a 64 of procedure_json
  seed INTEGER NOT NULL,
  threads INTEGER NOT NULL CHECK (threads >= 1),
  requested_time_step_s REAL,              -- NULL: the engine chooses
  time_step_s REAL,                        -- the step the run used (from its result)
  engine_version TEXT,                     -- of the binary that produced the result
  state_hash TEXT,                         -- final state hash of the result
  status TEXT NOT NULL DEFAULT 'queued'
    CHECK (status IN ('queued', 'running', 'done', 'failed')),
  error TEXT,                              -- last failure message
  wall_s REAL,                             -- measured wall time of the finished run
  simulated_s REAL,                        -- simulated time of the finished run
  worker TEXT,                             -- holder of the lease (or the last holder)
  attempts INTEGER NOT NULL DEFAULT 0,     -- leases taken so far
  lease_expires_unix_ms INTEGER,
  heartbeat_unix_ms INTEGER,
  created_unix_ms INTEGER NOT NULL,
  started_unix_ms INTEGER,                 -- last lease
  finished_unix_ms INTEGER,
  UNIQUE (sweep_id, test, procedure_hash, seed)
);
-- Leasing scans queued runs and running runs whose lease expired.
CREATE INDEX runs_queue ON runs (status, lease_expires_unix_ms);
CREATE INDEX runs_sweep_status ON runs (sweep_id, status);

CREATE TABLE results (
  id INTEGER PRIMARY KEY,
  run_id INTEGER NOT NULL UNIQUE REFERENCES runs(id) ON DELETE CASCADE,
  result_json TEXT NOT NULL,               -- the `wetbase lwd|dcp --json` object
  tau_kPa REAL,                            -- model suction tau (kPa); NULL when dry
  friction REAL,                           -- particle friction mu (dimensionless)
  moisture_model TEXT,
  deflection_um REAL,                      -- LWD Delta (um)
  modulus_MPa REAL,                        -- LWD E (MPa)
  dpi_mm_per_blow REAL,                    -- DCP DPI (mm/blow)
  solid_fraction REAL,                     -- (dimensionless)
  fill_height_mm REAL,
  stored_unix_ms INTEGER NOT NULL
);
CREATE INDEX results_tau_friction ON results (tau_kPa, friction);

CREATE TABLE histories (
  run_id INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  name TEXT NOT NULL,                      -- e.g. "cycles", "blows", "progress"
  csv TEXT NOT NULL,                       -- header line, then one line per row
  PRIMARY KEY (run_id, name)
) WITHOUT ROWID;
)sql",
    // 2: fits, their input runs, and at most one current fit.
    R"sql(
CREATE TABLE fits (
  id INTEGER PRIMARY KEY,
  fit_json TEXT NOT NULL,                  -- the `wetbase fit` JSON
  label TEXT,                              -- e.g. the fit's own "fit-..." id
  is_current INTEGER NOT NULL DEFAULT 0 CHECK (is_current IN (0, 1)),
  created_unix_ms INTEGER NOT NULL
);
CREATE UNIQUE INDEX fits_one_current ON fits (is_current) WHERE is_current = 1;

CREATE TABLE fit_inputs (
  fit_id INTEGER NOT NULL REFERENCES fits(id) ON DELETE CASCADE,
  run_id INTEGER NOT NULL REFERENCES runs(id),
  PRIMARY KEY (fit_id, run_id)
) WITHOUT ROWID;
CREATE INDEX fit_inputs_run ON fit_inputs (run_id);
)sql",
    // 3: named locks with an expiry, for work that one process at a time may do (the nightly
    // job, building one dry specimen).
    R"sql(
CREATE TABLE locks (
  name TEXT PRIMARY KEY,                   -- e.g. "nightly", "specimen:standard:seed3"
  holder TEXT NOT NULL,
  acquired_unix_ms INTEGER NOT NULL,
  expires_unix_ms INTEGER NOT NULL
) WITHOUT ROWID;
)sql",
};

Error too_new(const Database& db, int found) {
  return Error(ErrorKind::kSchemaTooNew, 0, 0, "open database", db.path(),
               "its schema version " + std::to_string(found) +
                   " is newer than this wetbase knows (version " + std::to_string(kSchemaVersion) +
                   "); use a newer wetbase, or restore a backup made by this one");
}

// A version 0 file must be empty (or ours): never add wetbase tables to another program's file.
void refuse_foreign(Database& db) {
  const std::int64_t app = db.pragma_int("application_id");
  Statement tables(db, "SELECT count(*) FROM sqlite_schema");
  tables.step();
  if ((app != 0 && app != kApplicationId) || tables.int64(0) > 0) {
    throw Error(ErrorKind::kNotADatabase, 0, 0, "open database", db.path(),
                "an SQLite file with tables of its own and no wetbase schema version");
  }
}

}  // namespace

int schema_version(Database& db) {
  return static_cast<int>(db.pragma_int("user_version"));
}

int migrate(Database& db, int target) {
  const int before = schema_version(db);
  if (before > kSchemaVersion)
    throw too_new(db, before);
  if (before >= target)
    return before;
  for (;;) {
    Transaction t(db, TransactionKind::kImmediate, "migrate schema");
    // Re-read under the write lock: another process may have migrated meanwhile.
    const int v = schema_version(db);
    if (v > kSchemaVersion)
      throw too_new(db, v);
    if (v >= target)
      break;
    if (v == 0)
      refuse_foreign(db);
    const std::string op = "migrate schema to version " + std::to_string(v + 1);
    db.exec(kMigrations[static_cast<std::size_t>(v)], op);
    if (v == 0)
      db.exec("PRAGMA application_id = " + std::to_string(kApplicationId), op);
    db.exec("PRAGMA user_version = " + std::to_string(v + 1), op);
    t.commit();
  }
  return before;
}

}  // namespace wetbase::db
