// The job queue (runs are the jobs), results and histories.
#include "db/internal.hpp"
#include "db/store.hpp"

namespace wetbase::db {

using detail::labelled;

std::optional<Job> Store::lease_next_job(const std::string& worker,
                                         std::chrono::milliseconds lease) {
  return labelled("lease next job for " + worker, [&]() -> std::optional<Job> {
    // One UPDATE ... RETURNING under the write lock: no two connections can pick the same row.
    // Expired leases go first (their jobs resume from a checkpoint), then the oldest queued.
    Transaction t(db_, TransactionKind::kImmediate, "lease next job");
    const std::int64_t now = now_unix_ms();
    Statement s(db_,
                "UPDATE runs SET status = 'running', worker = ?1, attempts = attempts + 1, "
                "lease_expires_unix_ms = ?2 + ?3, heartbeat_unix_ms = ?2, started_unix_ms = ?2 "
                "WHERE id = (SELECT id FROM runs WHERE status = 'queued' "
                "OR (status = 'running' AND lease_expires_unix_ms < ?2) "
                "ORDER BY status = 'queued', id LIMIT 1) "
                "RETURNING id, sweep_id, test, procedure_json, procedure_hash, seed, threads, "
                "requested_time_step_s, attempts, lease_expires_unix_ms");
    s.bind_all(worker, now, static_cast<std::int64_t>(lease.count()));
    if (!s.step())
      return std::nullopt;
    Job j;
    j.lease.run_id = s.int64(0);
    j.lease.worker = worker;
    j.lease.attempt = static_cast<int>(s.int64(8));
    j.sweep_id = s.int64(1);
    j.test = s.text(2);
    j.procedure_json = s.text(3);
    j.procedure_hash = s.text(4);
    j.seed = s.int64(5);
    j.threads = static_cast<int>(s.int64(6));
    j.requested_time_step_s = s.optional_real(7);
    j.lease_expires_unix_ms = s.int64(9);
    s.run();
    t.commit();
    return j;
  });
}

bool Store::heartbeat(const Lease& lease, std::chrono::milliseconds extend) {
  return labelled("heartbeat job " + std::to_string(lease.run_id), [&] {
    const std::int64_t now = now_unix_ms();
    Statement s(db_,
                "UPDATE runs SET lease_expires_unix_ms = ?4 + ?5, heartbeat_unix_ms = ?4 "
                "WHERE id = ?1 AND worker = ?2 AND attempts = ?3 AND status = 'running'");
    s.bind_all(lease.run_id, lease.worker, lease.attempt, now,
               static_cast<std::int64_t>(extend.count()))
        .run();
    return db_.changes() == 1;
  });
}

void Store::store_result(std::int64_t run_id, const ResultRecord& r,
                         const std::vector<History>& histories) {
  Statement insert(db_,
                   "INSERT INTO results (run_id, result_json, tau_kPa, friction, moisture_model, "
                   "deflection_um, modulus_MPa, dpi_mm_per_blow, solid_fraction, "
                   "fill_height_mm, stored_unix_ms) "
                   "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)");
  insert
      .bind_all(run_id, r.result_json, r.tau_kPa, r.friction, r.moisture_model, r.deflection_um,
                r.modulus_MPa, r.dpi_mm_per_blow, r.solid_fraction, r.fill_height_mm, now_unix_ms())
      .run();
  Statement history(db_, "INSERT INTO histories (run_id, name, csv) VALUES (?1, ?2, ?3)");
  for (const History& h : histories) {
    history.reset();
    history.bind_all(run_id, h.name, h.csv).run();
  }
}

bool Store::complete_job(const Lease& lease, const ResultRecord& result,
                         const std::vector<History>& histories) {
  return labelled("complete job " + std::to_string(lease.run_id), [&] {
    Transaction t(db_, TransactionKind::kImmediate, "complete job");
    Statement done(db_,
                   "UPDATE runs SET status = 'done', finished_unix_ms = ?4, "
                   "lease_expires_unix_ms = NULL, error = NULL, wall_s = ?5, simulated_s = ?6, "
                   "time_step_s = ?7, engine_version = ?8, state_hash = ?9 "
                   "WHERE id = ?1 AND worker = ?2 AND attempts = ?3 AND status = 'running' "
                   "RETURNING sweep_id");
    done.bind_all(lease.run_id, lease.worker, lease.attempt, now_unix_ms(), result.wall_s,
                  result.simulated_s, result.time_step_s, result.engine_version, result.state_hash);
    if (!done.step())
      return false;  // lease lost or job finished: rolled back, nothing written
    const std::int64_t sweep_id = done.int64(0);
    done.run();
    store_result(lease.run_id, result, histories);
    finish_sweep_if_drained(sweep_id);
    t.commit();
    return true;
  });
}

std::optional<RunStatus> Store::fail_job(const Lease& lease, const std::string& error,
                                         int max_attempts) {
  return labelled("fail job " + std::to_string(lease.run_id), [&]() -> std::optional<RunStatus> {
    Transaction t(db_, TransactionKind::kImmediate, "fail job");
    Statement s(db_,
                "UPDATE runs SET "
                "status = CASE WHEN attempts >= ?4 THEN 'failed' ELSE 'queued' END, "
                "finished_unix_ms = CASE WHEN attempts >= ?4 THEN ?6 ELSE NULL END, "
                "error = ?5, lease_expires_unix_ms = NULL "
                "WHERE id = ?1 AND worker = ?2 AND attempts = ?3 AND status = 'running' "
                "RETURNING status, sweep_id");
    s.bind_all(lease.run_id, lease.worker, lease.attempt, max_attempts, error, now_unix_ms());
    if (!s.step())
      return std::nullopt;
    const RunStatus status = run_status_from(s.text(0));
    const std::int64_t sweep_id = s.int64(1);
    s.run();
    finish_sweep_if_drained(sweep_id);
    t.commit();
    return status;
  });
}

std::pair<std::int64_t, bool> Store::insert_done_run(std::int64_t sweep_id, const NewRun& run,
                                                     const ResultRecord& result,
                                                     const std::vector<History>& histories) {
  const std::string procedure = canonical_json(run.procedure_json, "procedure");
  const std::string hash = fnv1a64_hex(procedure);
  Statement existing(db_,
                     "SELECT id FROM runs WHERE sweep_id = ?1 AND test = ?2 AND "
                     "procedure_hash = ?3 AND seed = ?4");
  existing.bind_all(sweep_id, run.test, hash, run.seed);
  if (existing.step())
    return {existing.int64(0), false};
  if (insert_runs(sweep_id, {run}) != 1) {
    throw detail::invalid_input("import run", db_.path(), "the run was not inserted");
  }
  const std::int64_t run_id = db_.last_insert_rowid();
  const std::int64_t now = now_unix_ms();
  Statement done(db_,
                 "UPDATE runs SET status = 'done', started_unix_ms = ?2, finished_unix_ms = ?2, "
                 "wall_s = ?3, simulated_s = ?4, time_step_s = ?5, engine_version = ?6, "
                 "state_hash = ?7 WHERE id = ?1");
  done.bind_all(run_id, now, result.wall_s, result.simulated_s, result.time_step_s,
                result.engine_version, result.state_hash)
      .run();
  store_result(run_id, result, histories);
  return {run_id, true};
}

std::int64_t Store::insert_finished_run(std::int64_t sweep_id, const NewRun& run,
                                        const ResultRecord& result,
                                        const std::vector<History>& histories) {
  return labelled("import run into sweep " + std::to_string(sweep_id), [&] {
    Transaction t(db_, TransactionKind::kImmediate, "import run");
    const auto [run_id, inserted] = insert_done_run(sweep_id, run, result, histories);
    if (!inserted)
      return run_id;  // nothing written
    finish_sweep_if_drained(sweep_id);
    t.commit();
    return run_id;
  });
}

std::optional<StoredResult> Store::result(std::int64_t run_id) {
  return labelled("read result of run " + std::to_string(run_id),
                  [&]() -> std::optional<StoredResult> {
                    Statement s(db_, std::string("SELECT ") + detail::kResultColumns +
                                         ", stored_unix_ms, runs.engine_version, "
                                         "runs.state_hash, runs.wall_s, runs.simulated_s, "
                                         "runs.time_step_s FROM results JOIN runs ON runs.id = "
                                         "results.run_id WHERE results.run_id = ?1");
                    s.bind_all(run_id);
                    if (!s.step())
                      return std::nullopt;
                    StoredResult out;
                    out.run_id = run_id;
                    out.record = detail::read_result_columns(s, 0);
                    const int c = detail::kResultColumnCount;
                    out.stored_unix_ms = s.int64(c);
                    out.record.engine_version = s.optional_text(c + 1);
                    out.record.state_hash = s.optional_text(c + 2);
                    out.record.wall_s = s.optional_real(c + 3);
                    out.record.simulated_s = s.optional_real(c + 4);
                    out.record.time_step_s = s.optional_real(c + 5);
                    return out;
                  });
}

std::optional<std::string> Store::history(std::int64_t run_id, const std::string& name) {
  return labelled("read history " + name + " of run " + std::to_string(run_id),
                  [&]() -> std::optional<std::string> {
                    Statement s(db_, "SELECT csv FROM histories WHERE run_id = ?1 AND name = ?2");
                    s.bind_all(run_id, name);
                    if (!s.step())
                      return std::nullopt;
                    return s.text(0);
                  });
}

std::vector<std::string> Store::history_names(std::int64_t run_id) {
  return labelled("list histories of run " + std::to_string(run_id), [&] {
    std::vector<std::string> out;
    Statement s(db_, "SELECT name FROM histories WHERE run_id = ?1 ORDER BY name");
    s.bind_all(run_id);
    while (s.step())
      out.push_back(s.text(0));
    return out;
  });
}

}  // namespace wetbase::db
