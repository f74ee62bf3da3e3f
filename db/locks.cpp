// Named locks with an expiry, and requeueing failed runs.
#include "db/internal.hpp"
#include "db/store.hpp"

namespace wetbase::db {

using detail::labelled;

bool Store::try_lock(const std::string& name, const std::string& holder,
                     std::chrono::milliseconds ttl) {
  return labelled("take lock " + name + " for " + holder, [&] {
    const std::int64_t now = now_unix_ms();
    // Insert, or take over when expired or ours; the WHERE of DO UPDATE leaves a live lock of
    // another holder alone (no row changed).
    Statement s(db_,
                "INSERT INTO locks (name, holder, acquired_unix_ms, expires_unix_ms) "
                "VALUES (?1, ?2, ?3, ?3 + ?4) "
                "ON CONFLICT (name) DO UPDATE SET holder = excluded.holder, "
                "acquired_unix_ms = CASE WHEN locks.holder = excluded.holder "
                "THEN locks.acquired_unix_ms ELSE excluded.acquired_unix_ms END, "
                "expires_unix_ms = excluded.expires_unix_ms "
                "WHERE locks.holder = excluded.holder OR locks.expires_unix_ms < ?3");
    s.bind_all(name, holder, now, static_cast<std::int64_t>(ttl.count())).run();
    return db_.changes() == 1;
  });
}

bool Store::unlock(const std::string& name, const std::string& holder) {
  return labelled("release lock " + name + " of " + holder, [&] {
    Statement s(db_, "DELETE FROM locks WHERE name = ?1 AND holder = ?2");
    s.bind_all(name, holder).run();
    return db_.changes() == 1;
  });
}

std::optional<std::string> Store::lock_holder(const std::string& name) {
  return labelled("read lock " + name, [&]() -> std::optional<std::string> {
    Statement s(db_, "SELECT holder FROM locks WHERE name = ?1 AND expires_unix_ms >= ?2");
    s.bind_all(name, now_unix_ms());
    if (!s.step())
      return std::nullopt;
    return s.text(0);
  });
}

int Store::requeue_failed(std::int64_t sweep_id) {
  return labelled("requeue failed runs of sweep " + std::to_string(sweep_id), [&] {
    Transaction t(db_, TransactionKind::kImmediate, "requeue failed runs");
    Statement s(db_,
                "UPDATE runs SET status = 'queued', attempts = 0, worker = NULL, "
                "finished_unix_ms = NULL WHERE sweep_id = ?1 AND status = 'failed'");
    s.bind_all(sweep_id).run();
    const int n = db_.changes();
    if (n > 0)
      detail::reopen_sweep(db_, sweep_id);
    t.commit();
    return n;
  });
}

}  // namespace wetbase::db
