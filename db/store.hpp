#pragma once

// The repositories of the surrogate database: sweeps and their runs, the job queue (runs are
// the jobs), results and histories, fits, backup and integrity check. Every method that writes
// more than one row does so in one transaction; every write transaction is BEGIN IMMEDIATE.
// One Store is one connection: use it from one thread at a time; give every thread or process
// its own Store (SQLite's WAL handles the rest).

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "db/import.hpp"
#include "db/records.hpp"
#include "db/sqlite.hpp"

namespace wetbase::db {

struct StoreOptions {
  int busy_timeout_ms = 5000;  // (unit: ms)
  // Create the file when missing; false (e.g. `wetbase db check`): a missing file is an Error
  // of kind kCannotOpen.
  bool create = true;
  // Current time (unit: ms since the Unix epoch); empty: the system clock. Tests set it to
  // expire leases without sleeping.
  std::function<std::int64_t()> clock_unix_ms;
};

class Store {
 public:
  // Opens (creating when missing) and migrates to kSchemaVersion. Throws Error: kNotADatabase,
  // kSchemaTooNew, kCorrupt, kBusy, kCannotOpen, ...
  explicit Store(const std::string& path, StoreOptions options = {});

  // --- sweeps and runs ---
  // Idempotent on the definition (canonical JSON): an existing sweep is returned with
  // created = false and nothing added; otherwise the sweep and its runs are inserted in one
  // transaction.
  SweepCreated create_sweep(const std::string& definition_json, const std::vector<NewRun>& runs);
  // Adds runs (e.g. more seeds) to a sweep in one transaction; a run already there (same test,
  // procedure and seed) is skipped. Returns how many were added; reopens a finished sweep.
  int add_runs(std::int64_t sweep_id, const std::vector<NewRun>& runs);
  std::optional<SweepRecord> sweep(std::int64_t sweep_id);
  std::vector<SweepRecord> sweeps();
  std::optional<RunRecord> run(std::int64_t run_id);
  std::vector<RunRecord> runs(std::int64_t sweep_id);
  // Counts and summed wall time, from one read snapshot.
  SweepStatus sweep_status(std::int64_t sweep_id);
  // One row per run, in run id order, from one read snapshot.
  std::vector<ExportRow> export_rows(std::int64_t sweep_id);

  // --- the job queue ---
  // Atomically takes the oldest queued job, or a running one whose lease expired, for
  // `worker`: status running, attempts + 1, lease until now + lease. nullopt: nothing leasable.
  std::optional<Job> lease_next_job(const std::string& worker, std::chrono::milliseconds lease);
  // Extends the lease to now + lease if `lease` still holds the job. false: it does not.
  bool heartbeat(const Lease& lease, std::chrono::milliseconds extend);
  // Stores the result and histories and marks the run done, in one transaction, if `lease`
  // still holds the job. false (nothing written): the lease was lost or the job is finished.
  // A second result for a run is also refused by the schema (results.run_id UNIQUE).
  bool complete_job(const Lease& lease, const ResultRecord& result,
                    const std::vector<History>& histories = {});
  // Records the error; requeues the job when its attempts < max_attempts, else marks it
  // failed. Returns the new status, or nullopt (nothing written) when the lease was lost.
  std::optional<RunStatus> fail_job(const Lease& lease, const std::string& error, int max_attempts);
  // A run finished elsewhere (an imported result file): run and result in one transaction,
  // status done. Returns the run id; a run already in the sweep (same test, procedure, seed)
  // is not duplicated: its id is returned and nothing is written.
  std::int64_t insert_finished_run(std::int64_t sweep_id, const NewRun& run,
                                   const ResultRecord& result,
                                   const std::vector<History>& histories = {});

  // Imports results made elsewhere (one file of them), in one transaction: all of them or, on
  // an Error, none. A result whose test, seed and state hash a done run anywhere in the
  // database already has is a duplicate: counted, not stored again (so importing a file twice,
  // or two files holding the same run, stores it once). Every other result is stored as a done
  // run of the sweep of its sweep_definition_json (found, or created). A new result whose
  // test, procedure and seed its sweep already holds with another state hash is refused
  // (kConstraint, naming its origin) rather than dropped.
  ImportSummary import_results(const std::vector<ImportedResult>& results);

  // Requeues the failed runs of a sweep with their attempts reset (the error is kept until the
  // next run ends). Returns how many; reopens the sweep when any.
  int requeue_failed(std::int64_t sweep_id);

  // --- named locks (work one process at a time may do) ---
  // Takes the lock `name` for `holder` until now + ttl if it is free, expired, or already
  // `holder`'s (then renewed). false: another holder has it. One statement under the write lock.
  bool try_lock(const std::string& name, const std::string& holder, std::chrono::milliseconds ttl);
  // Releases the lock if `holder` has it; false otherwise.
  bool unlock(const std::string& name, const std::string& holder);
  // The current holder of an unexpired lock.
  std::optional<std::string> lock_holder(const std::string& name);

  // --- results and histories ---
  std::optional<StoredResult> result(std::int64_t run_id);
  std::optional<std::string> history(std::int64_t run_id, const std::string& name);
  std::vector<std::string> history_names(std::int64_t run_id);

  // --- fits ---
  // Inserts a fit with its input runs (one transaction); current when make_current.
  std::int64_t insert_fit(const std::string& fit_json, const std::optional<std::string>& label,
                          const std::vector<std::int64_t>& input_run_ids,
                          bool make_current = false);
  // Makes fit_id the only current fit (one transaction). Throws Error (kInvalidInput) if absent.
  void set_current_fit(std::int64_t fit_id);
  std::optional<FitRecord> current_fit();
  std::optional<FitRecord> fit(std::int64_t fit_id);

  // --- maintenance ---
  // A consistent copy with SQLite's online backup API, written to path + ".partial" and renamed
  // onto path when complete (so path is never a half copy). Writers may go on meanwhile.
  void backup_to(const std::string& path);
  IntegrityReport integrity_check();
  int schema_version();

  Database& database() { return db_; }
  std::int64_t now_unix_ms() const;

 private:
  void finish_sweep_if_drained(std::int64_t sweep_id);
  // In the caller's write transaction: the sweep of a canonical definition, inserted if new.
  SweepCreated find_or_insert_sweep(const std::string& definition);
  // In the caller's write transaction: the run as done with its result. {id, true}; or
  // {the existing run's id, false}, nothing written, when the sweep has the run already.
  std::pair<std::int64_t, bool> insert_done_run(std::int64_t sweep_id, const NewRun& run,
                                                const ResultRecord& result,
                                                const std::vector<History>& histories);
  int insert_runs(std::int64_t sweep_id, const std::vector<NewRun>& runs);
  void store_result(std::int64_t run_id, const ResultRecord& result,
                    const std::vector<History>& histories);
  std::optional<FitRecord> read_fit(const char* where, std::int64_t id);

  Database db_;
  StoreOptions options_;
};

// Canonical text of a JSON document (parsed and re-serialised with sorted keys) and its FNV-1a
// 64-bit hash as 16 hex digits. Throws Error (kInvalidInput) on malformed JSON.
std::string canonical_json(const std::string& json, const std::string& what);
std::string fnv1a64_hex(const std::string& text);

}  // namespace wetbase::db
