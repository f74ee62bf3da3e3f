// Fits, their input runs, and the one current fit.
#include "db/internal.hpp"
#include "db/store.hpp"

namespace wetbase::db {

using detail::labelled;

std::int64_t Store::insert_fit(const std::string& fit_json, const std::optional<std::string>& label,
                               const std::vector<std::int64_t>& input_run_ids, bool make_current) {
  const std::string fit = canonical_json(fit_json, "fit");
  return labelled("insert fit", [&] {
    Transaction t(db_, TransactionKind::kImmediate, "insert fit");
    Statement insert(db_,
                     "INSERT INTO fits (fit_json, label, created_unix_ms) VALUES (?1, ?2, ?3)");
    insert.bind_all(fit, label, now_unix_ms()).run();
    const std::int64_t id = db_.last_insert_rowid();
    Statement input(db_,
                    "INSERT INTO fit_inputs (fit_id, run_id) VALUES (?1, ?2) "
                    "ON CONFLICT DO NOTHING");
    for (const std::int64_t run_id : input_run_ids) {
      input.reset();
      input.bind_all(id, run_id).run();  // a missing run fails the foreign key: all rolled back
    }
    if (make_current)
      set_current_fit(id);
    t.commit();
    return id;
  });
}

void Store::set_current_fit(std::int64_t fit_id) {
  labelled("set current fit " + std::to_string(fit_id), [&] {
    // Inside insert_fit's transaction already, or a transaction of its own.
    std::optional<Transaction> t;
    if (!db_.in_transaction())
      t.emplace(db_, TransactionKind::kImmediate, "set current fit");
    Statement exists(db_, "SELECT 1 FROM fits WHERE id = ?1");
    exists.bind_all(fit_id);
    if (!exists.step()) {
      throw detail::invalid_input("set current fit", db_.path(),
                                  "no fit " + std::to_string(fit_id));
    }
    // Clear first: the partial unique index allows one row with is_current = 1 at a time.
    Statement clear(db_, "UPDATE fits SET is_current = 0 WHERE is_current = 1 AND id <> ?1");
    clear.bind_all(fit_id).run();
    Statement set(db_, "UPDATE fits SET is_current = 1 WHERE id = ?1");
    set.bind_all(fit_id).run();
    if (t)
      t->commit();
  });
}

std::optional<FitRecord> Store::read_fit(const char* where, std::int64_t id) {
  Transaction snapshot(db_, TransactionKind::kDeferred, "read fit");
  Statement s(db_, std::string("SELECT id, fit_json, label, is_current, created_unix_ms FROM fits "
                               "WHERE ") +
                       where);
  if (std::string(where).find("?1") != std::string::npos)
    s.bind_all(id);
  if (!s.step())
    return std::nullopt;
  FitRecord f;
  f.id = s.int64(0);
  f.fit_json = s.text(1);
  f.label = s.optional_text(2);
  f.is_current = s.int64(3) != 0;
  f.created_unix_ms = s.int64(4);
  Statement inputs(db_, "SELECT run_id FROM fit_inputs WHERE fit_id = ?1 ORDER BY run_id");
  inputs.bind_all(f.id);
  while (inputs.step())
    f.input_run_ids.push_back(inputs.int64(0));
  snapshot.commit();
  return f;
}

std::optional<FitRecord> Store::current_fit() {
  return labelled("read current fit", [&] { return read_fit("is_current = 1", 0); });
}

std::optional<FitRecord> Store::fit(std::int64_t fit_id) {
  return labelled("read fit " + std::to_string(fit_id),
                  [&] { return read_fit("id = ?1", fit_id); });
}

}  // namespace wetbase::db
