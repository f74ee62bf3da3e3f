// Sweeps and their runs: creation (idempotent on the definition), more runs, status, export.
#include "db/internal.hpp"
#include "db/store.hpp"

namespace wetbase::db {

using detail::labelled;

namespace {

SweepRecord read_sweep(const Statement& s) {
  SweepRecord r;
  r.id = s.int64(0);
  r.definition_json = s.text(1);
  r.definition_hash = s.text(2);
  r.status = s.text(3);
  r.created_unix_ms = s.int64(4);
  r.finished_unix_ms = s.optional_int64(5);
  return r;
}

constexpr const char* kSweepColumns =
    "id, definition_json, definition_hash, status, created_unix_ms, finished_unix_ms";

}  // namespace

int Store::insert_runs(std::int64_t sweep_id, const std::vector<NewRun>& runs) {
  Statement insert(db_,
                   "INSERT INTO runs (sweep_id, test, procedure_json, procedure_hash, seed, "
                   "threads, requested_time_step_s, created_unix_ms) "
                   "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8) "
                   "ON CONFLICT (sweep_id, test, procedure_hash, seed) DO NOTHING");
  const std::int64_t now = now_unix_ms();
  int added = 0;
  for (const NewRun& r : runs) {
    if (r.test != "lwd" && r.test != "dcp") {
      throw detail::invalid_input("add run", db_.path(),
                                  "test must be lwd or dcp, not '" + r.test + "'");
    }
    if (r.threads < 1)
      throw detail::invalid_input("add run", db_.path(), "threads must be >= 1");
    const std::string procedure = canonical_json(r.procedure_json, "procedure");
    insert.reset();
    insert
        .bind_all(sweep_id, r.test, procedure, fnv1a64_hex(procedure), r.seed, r.threads,
                  r.requested_time_step_s, now)
        .run();
    added += db_.changes();
  }
  return added;
}

SweepCreated Store::find_or_insert_sweep(const std::string& definition) {
  const std::string hash = fnv1a64_hex(definition);
  SweepCreated out;
  Statement find(db_, "SELECT id, definition_json FROM sweeps WHERE definition_hash = ?1");
  find.bind_all(hash);
  if (find.step()) {
    if (find.text(1) != definition) {
      throw Error(ErrorKind::kConstraint, 0, 0, "create sweep", db_.path(),
                  "definition hash " + hash + " collides with sweep " +
                      std::to_string(find.int64(0)) + " of another definition");
    }
    out.sweep_id = find.int64(0);
    return out;
  }
  Statement insert(db_,
                   "INSERT INTO sweeps (definition_json, definition_hash, created_unix_ms) "
                   "VALUES (?1, ?2, ?3)");
  insert.bind_all(definition, hash, now_unix_ms()).run();
  out.sweep_id = db_.last_insert_rowid();
  out.created = true;
  return out;
}

SweepCreated Store::create_sweep(const std::string& definition_json,
                                 const std::vector<NewRun>& runs) {
  const std::string definition = canonical_json(definition_json, "sweep definition");
  return labelled("create sweep " + fnv1a64_hex(definition), [&] {
    Transaction t(db_, TransactionKind::kImmediate, "create sweep");
    SweepCreated out = find_or_insert_sweep(definition);
    if (!out.created)
      return out;  // rolls back: nothing was written
    out.runs_added = insert_runs(out.sweep_id, runs);
    if (runs.empty())
      finish_sweep_if_drained(out.sweep_id);
    t.commit();
    return out;
  });
}

int Store::add_runs(std::int64_t sweep_id, const std::vector<NewRun>& runs) {
  return labelled("add runs to sweep " + std::to_string(sweep_id), [&] {
    Transaction t(db_, TransactionKind::kImmediate, "add runs");
    if (!sweep(sweep_id)) {
      throw detail::invalid_input("add runs", db_.path(), "no sweep " + std::to_string(sweep_id));
    }
    const int added = insert_runs(sweep_id, runs);
    if (added > 0)
      detail::reopen_sweep(db_, sweep_id);
    t.commit();
    return added;
  });
}

void Store::finish_sweep_if_drained(std::int64_t sweep_id) {
  Statement s(db_,
              "UPDATE sweeps SET status = 'finished', finished_unix_ms = ?2 "
              "WHERE id = ?1 AND status = 'active' AND NOT EXISTS (SELECT 1 FROM runs "
              "WHERE sweep_id = ?1 AND status IN ('queued', 'running'))");
  s.bind_all(sweep_id, now_unix_ms()).run();
}

std::optional<SweepRecord> Store::sweep(std::int64_t sweep_id) {
  return labelled("read sweep " + std::to_string(sweep_id), [&]() -> std::optional<SweepRecord> {
    Statement s(db_, std::string("SELECT ") + kSweepColumns + " FROM sweeps WHERE id = ?1");
    s.bind_all(sweep_id);
    if (!s.step())
      return std::nullopt;
    return read_sweep(s);
  });
}

std::vector<SweepRecord> Store::sweeps() {
  return labelled("list sweeps", [&] {
    std::vector<SweepRecord> out;
    Statement s(db_, std::string("SELECT ") + kSweepColumns + " FROM sweeps ORDER BY id");
    while (s.step())
      out.push_back(read_sweep(s));
    return out;
  });
}

std::optional<RunRecord> Store::run(std::int64_t run_id) {
  return labelled("read run " + std::to_string(run_id), [&]() -> std::optional<RunRecord> {
    Statement s(db_, std::string("SELECT ") + detail::kRunColumns + " FROM runs WHERE id = ?1");
    s.bind_all(run_id);
    if (!s.step())
      return std::nullopt;
    return detail::read_run(s);
  });
}

std::vector<RunRecord> Store::runs(std::int64_t sweep_id) {
  return labelled("list runs of sweep " + std::to_string(sweep_id), [&] {
    std::vector<RunRecord> out;
    Statement s(db_, std::string("SELECT ") + detail::kRunColumns +
                         " FROM runs WHERE sweep_id = ?1 ORDER BY id");
    s.bind_all(sweep_id);
    while (s.step())
      out.push_back(detail::read_run(s));
    return out;
  });
}

SweepStatus Store::sweep_status(std::int64_t sweep_id) {
  return labelled("sweep status " + std::to_string(sweep_id), [&] {
    // Two statements, one snapshot: the counts and the results agree even while a worker
    // commits between them.
    Transaction snapshot(db_, TransactionKind::kDeferred, "sweep status");
    SweepStatus st;
    st.sweep_id = sweep_id;
    Statement counts(db_,
                     "SELECT status, count(*), total(wall_s), "
                     "sum(status = 'running' AND lease_expires_unix_ms < ?2) "
                     "FROM runs WHERE sweep_id = ?1 GROUP BY status");
    counts.bind_all(sweep_id, now_unix_ms());
    while (counts.step()) {
      const int n = static_cast<int>(counts.int64(1));
      switch (run_status_from(counts.text(0))) {
        case RunStatus::kQueued:
          st.queued = n;
          break;
        case RunStatus::kRunning:
          st.running = n;
          st.running_expired = static_cast<int>(counts.int64(3));
          break;
        case RunStatus::kDone:
          st.done = n;
          st.done_wall_s = counts.real(2);
          break;
        case RunStatus::kFailed:
          st.failed = n;
          break;
      }
    }
    Statement results(db_,
                      "SELECT count(*) FROM results JOIN runs ON runs.id = results.run_id "
                      "WHERE runs.sweep_id = ?1");
    results.bind_all(sweep_id);
    results.step();
    st.results = static_cast<int>(results.int64(0));
    snapshot.commit();
    return st;
  });
}

std::vector<ExportRow> Store::export_rows(std::int64_t sweep_id) {
  return labelled("export sweep " + std::to_string(sweep_id), [&] {
    std::vector<ExportRow> out;
    // The run columns qualified with their table (results has columns of the same names).
    std::string sql = "SELECT runs.";
    for (const char* c = detail::kRunColumns; *c; ++c) {
      sql += *c;
      if (*c == ' ')
        sql += "runs.";
    }
    sql +=
        ", results.run_id, "
        "results.result_json, results.tau_kPa, results.friction, results.moisture_model, "
        "results.deflection_um, results.modulus_MPa, results.dpi_mm_per_blow, "
        "results.solid_fraction, results.fill_height_mm "
        "FROM runs LEFT JOIN results ON results.run_id = runs.id "
        "WHERE runs.sweep_id = ?1 ORDER BY runs.id";
    Statement s(db_, sql);
    s.bind_all(sweep_id);
    while (s.step()) {
      ExportRow row;
      row.run = detail::read_run(s);
      if (!s.is_null(22)) {
        ResultRecord r = detail::read_result_columns(s, 23);
        r.engine_version = row.run.engine_version;
        r.state_hash = row.run.state_hash;
        r.wall_s = row.run.wall_s;
        r.simulated_s = row.run.simulated_s;
        r.time_step_s = row.run.time_step_s;
        row.result = std::move(r);
      }
      out.push_back(std::move(row));
    }
    return out;
  });
}

}  // namespace wetbase::db
