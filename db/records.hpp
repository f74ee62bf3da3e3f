#pragma once

// Typed records in and out of the store. Units are in the field names; times are Unix epoch
// milliseconds (UTC). JSON travels as text: db/ parses it only to canonicalise and hash it and
// to read the indexed result columns.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace wetbase::db {

enum class RunStatus { kQueued, kRunning, kDone, kFailed };
const char* to_string(RunStatus s);
RunStatus run_status_from(const std::string& s);  // throws Error (kInvalidInput)

// A run to create: one test at one procedure and seed.
struct NewRun {
  std::string test;            // "lwd" or "dcp"
  std::string procedure_json;  // the full resolved procedure; stored canonical (keys sorted)
  std::int64_t seed = 1;
  int threads = 1;
  std::optional<double> requested_time_step_s;  // unset: the engine chooses (unit: s)
};

struct SweepCreated {
  std::int64_t sweep_id = 0;
  bool created = false;  // false: a sweep with this definition existed; nothing was added
  int runs_added = 0;
};

struct SweepRecord {
  std::int64_t id = 0;
  std::string definition_json;
  std::string definition_hash;
  std::string status;  // "active" or "finished"
  std::int64_t created_unix_ms = 0;
  std::optional<std::int64_t> finished_unix_ms;
};

struct RunRecord {
  std::int64_t id = 0;
  std::int64_t sweep_id = 0;
  std::string test;
  std::string procedure_json;
  std::string procedure_hash;
  std::int64_t seed = 0;
  int threads = 1;
  std::optional<double> requested_time_step_s;
  std::optional<double> time_step_s;
  std::optional<std::string> engine_version;
  std::optional<std::string> state_hash;
  RunStatus status = RunStatus::kQueued;
  std::optional<std::string> error;
  std::optional<double> wall_s;
  std::optional<double> simulated_s;
  std::optional<std::string> worker;
  int attempts = 0;
  std::optional<std::int64_t> lease_expires_unix_ms;
  std::optional<std::int64_t> heartbeat_unix_ms;
  std::int64_t created_unix_ms = 0;
  std::optional<std::int64_t> started_unix_ms;
  std::optional<std::int64_t> finished_unix_ms;
};

// Proof of holding a job: the run, the worker and which lease (attempt) it was. Every queue
// write checks all three, so a worker whose lease expired and was taken by another (or by a
// later lease of its own) cannot complete, fail or extend it.
struct Lease {
  std::int64_t run_id = 0;
  std::string worker;
  int attempt = 0;
};

// A leased job: what a worker needs to run it.
struct Job {
  Lease lease;
  std::int64_t sweep_id = 0;
  std::string test;
  std::string procedure_json;
  std::string procedure_hash;
  std::int64_t seed = 0;
  int threads = 1;
  std::optional<double> requested_time_step_s;
  std::int64_t lease_expires_unix_ms = 0;
};

// A finished run's result: the JSON object plus the columns indexed for queries and the
// provenance copied onto the run. from_json() fills everything from a `wetbase lwd|dcp --json`
// object (tau_kPa from "tau_kPa" or "suction_kPa"; time_step_s from "dt_s").
struct ResultRecord {
  std::string result_json;
  std::optional<double> tau_kPa;
  std::optional<double> friction;
  std::optional<std::string> moisture_model;
  std::optional<double> deflection_um;
  std::optional<double> modulus_MPa;
  std::optional<double> dpi_mm_per_blow;
  std::optional<double> solid_fraction;
  std::optional<double> fill_height_mm;
  // Provenance (onto the run row).
  std::optional<std::string> engine_version;
  std::optional<std::string> state_hash;
  std::optional<double> wall_s;
  std::optional<double> simulated_s;
  std::optional<double> time_step_s;

  // Throws Error (kInvalidInput) when the text is not a JSON object.
  static ResultRecord from_json(const std::string& result_json);
};

struct History {
  std::string name;  // e.g. "cycles" (LWD), "blows" (DCP)
  std::string csv;   // header line, then rows
};

struct StoredResult {
  std::int64_t run_id = 0;
  ResultRecord record;  // provenance fields from the run row
  std::int64_t stored_unix_ms = 0;
};

struct SweepStatus {
  std::int64_t sweep_id = 0;
  int queued = 0;
  int running = 0;
  int running_expired = 0;  // running, but the lease expired: leasable again
  int done = 0;
  int failed = 0;
  int results = 0;           // stored results (equals done; read in the same snapshot)
  double done_wall_s = 0.0;  // sum of the measured wall times of the done runs (unit: s)
  int total() const { return queued + running + done + failed; }
};

// One row per run of a sweep, for `wetbase export`: provenance plus the result (if any).
struct ExportRow {
  RunRecord run;
  std::optional<ResultRecord> result;
};

struct FitRecord {
  std::int64_t id = 0;
  std::string fit_json;
  std::optional<std::string> label;
  bool is_current = false;
  std::int64_t created_unix_ms = 0;
  std::vector<std::int64_t> input_run_ids;  // ascending
};

struct IntegrityReport {
  bool ok = false;
  // PRAGMA integrity_check's rows ("ok" alone when sound), then one line per row of PRAGMA
  // foreign_key_check.
  std::vector<std::string> messages;
};

}  // namespace wetbase::db
