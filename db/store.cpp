#include "db/store.hpp"

#include <sqlite3.h>

#include <cerrno>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "db/internal.hpp"
#include "db/schema.hpp"

namespace wetbase::db {

using detail::labelled;

namespace detail {

Error invalid_input(const std::string& operation, const std::string& path,
                    const std::string& detail) {
  return Error(ErrorKind::kInvalidInput, 0, 0, operation, path, detail);
}

void reopen_sweep(Database& db, std::int64_t sweep_id) {
  Statement reopen(db,
                   "UPDATE sweeps SET status = 'active', finished_unix_ms = NULL WHERE id = ?1");
  reopen.bind_all(sweep_id).run();
}

RunRecord read_run(const Statement& s, int c) {
  RunRecord r;
  r.id = s.int64(c + 0);
  r.sweep_id = s.int64(c + 1);
  r.test = s.text(c + 2);
  r.procedure_json = s.text(c + 3);
  r.procedure_hash = s.text(c + 4);
  r.seed = s.int64(c + 5);
  r.threads = static_cast<int>(s.int64(c + 6));
  r.requested_time_step_s = s.optional_real(c + 7);
  r.time_step_s = s.optional_real(c + 8);
  r.engine_version = s.optional_text(c + 9);
  r.state_hash = s.optional_text(c + 10);
  r.status = run_status_from(s.text(c + 11));
  r.error = s.optional_text(c + 12);
  r.wall_s = s.optional_real(c + 13);
  r.simulated_s = s.optional_real(c + 14);
  r.worker = s.optional_text(c + 15);
  r.attempts = static_cast<int>(s.int64(c + 16));
  r.lease_expires_unix_ms = s.optional_int64(c + 17);
  r.heartbeat_unix_ms = s.optional_int64(c + 18);
  r.created_unix_ms = s.int64(c + 19);
  r.started_unix_ms = s.optional_int64(c + 20);
  r.finished_unix_ms = s.optional_int64(c + 21);
  return r;
}

ResultRecord read_result_columns(const Statement& s, int c) {
  ResultRecord r;
  r.result_json = s.text(c + 0);
  r.tau_kPa = s.optional_real(c + 1);
  r.friction = s.optional_real(c + 2);
  r.moisture_model = s.optional_text(c + 3);
  r.deflection_um = s.optional_real(c + 4);
  r.modulus_MPa = s.optional_real(c + 5);
  r.dpi_mm_per_blow = s.optional_real(c + 6);
  r.solid_fraction = s.optional_real(c + 7);
  r.fill_height_mm = s.optional_real(c + 8);
  return r;
}

}  // namespace detail

const char* to_string(RunStatus s) {
  switch (s) {
    case RunStatus::kQueued:
      return "queued";
    case RunStatus::kRunning:
      return "running";
    case RunStatus::kDone:
      return "done";
    case RunStatus::kFailed:
      return "failed";
  }
  return "queued";
}

RunStatus run_status_from(const std::string& s) {
  if (s == "queued")
    return RunStatus::kQueued;
  if (s == "running")
    return RunStatus::kRunning;
  if (s == "done")
    return RunStatus::kDone;
  if (s == "failed")
    return RunStatus::kFailed;
  throw detail::invalid_input("read run status", "", "unknown run status '" + s + "'");
}

std::string canonical_json(const std::string& json, const std::string& what) {
  try {
    return nlohmann::json::parse(json).dump();
  } catch (const nlohmann::json::exception& e) {
    throw detail::invalid_input("read " + what, "", std::string("malformed JSON: ") + e.what());
  }
}

std::string fnv1a64_hex(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

ResultRecord ResultRecord::from_json(const std::string& result_json) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(result_json);
  } catch (const nlohmann::json::exception& e) {
    throw detail::invalid_input("read result", "", std::string("malformed JSON: ") + e.what());
  }
  if (!j.is_object())
    throw detail::invalid_input("read result", "", "not a JSON object");
  auto number = [&](const char* key) -> std::optional<double> {
    const auto it = j.find(key);
    if (it == j.end() || !it->is_number())
      return std::nullopt;
    return it->get<double>();
  };
  auto text = [&](const char* key) -> std::optional<std::string> {
    const auto it = j.find(key);
    if (it == j.end() || !it->is_string())
      return std::nullopt;
    return it->get<std::string>();
  };
  ResultRecord r;
  r.result_json = result_json;
  r.tau_kPa = number("tau_kPa");
  if (!r.tau_kPa)
    r.tau_kPa = number("suction_kPa");
  r.friction = number("friction");
  r.moisture_model = text("moisture_model");
  r.deflection_um = number("deflection_um");
  r.modulus_MPa = number("modulus_MPa");
  r.dpi_mm_per_blow = number("dpi_mm_per_blow");
  r.solid_fraction = number("solid_fraction");
  r.fill_height_mm = number("fill_height_mm");
  r.engine_version = text("engine_version");
  r.state_hash = text("state_hash");
  r.wall_s = number("wall_s");
  r.simulated_s = number("simulated_s");
  r.time_step_s = number("dt_s");
  return r;
}

Store::Store(const std::string& path, StoreOptions options)
    : db_(path, OpenOptions{options.busy_timeout_ms, options.create}),
      options_(std::move(options)) {
  labelled("open database", [&] { return migrate(db_); });
}

std::int64_t Store::now_unix_ms() const {
  if (options_.clock_unix_ms)
    return options_.clock_unix_ms();
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

int Store::schema_version() {
  return db::schema_version(db_);
}

void Store::backup_to(const std::string& path) {
  const std::string op = "back up to " + path;
  const std::string partial = path + ".partial";
  std::remove(partial.c_str());
  sqlite3* dest = nullptr;
  int rc =
      sqlite3_open_v2(partial.c_str(), &dest,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_EXRESCODE, nullptr);
  auto fail = [&](int code, const std::string& detail) {
    int sys = dest ? sqlite3_system_errno(dest) : 0;
    if (sys == 0)
      sys = diagnose_write_failure(partial);
    sqlite3_close(dest);
    std::remove(partial.c_str());
    throw Error(kind_of(code, sys), code, sys, op, db_.path(), detail);
  };
  if (rc != SQLITE_OK)
    fail(rc, dest ? sqlite3_errmsg(dest) : sqlite3_errstr(rc));
  sqlite3_backup* b = sqlite3_backup_init(dest, "main", db_.handle(), "main");
  if (!b)
    fail(sqlite3_extended_errcode(dest), sqlite3_errmsg(dest));
  // All pages in one step: one read snapshot of the source, so the copy is consistent even
  // while other connections write (WAL lets them).
  do {
    rc = sqlite3_backup_step(b, -1);
    if (rc == SQLITE_BUSY || rc == SQLITE_LOCKED)
      sqlite3_sleep(50);
  } while (rc == SQLITE_OK || rc == SQLITE_BUSY || rc == SQLITE_LOCKED);
  sqlite3_backup_finish(b);
  if (rc != SQLITE_DONE)
    fail(rc, sqlite3_errstr(rc));
  rc = sqlite3_errcode(dest);
  if (rc != SQLITE_OK)
    fail(sqlite3_extended_errcode(dest), sqlite3_errmsg(dest));
  rc = sqlite3_close(dest);
  dest = nullptr;
  if (rc != SQLITE_OK)
    fail(rc, sqlite3_errstr(rc));
  if (std::rename(partial.c_str(), path.c_str()) != 0) {
    const int e = errno;
    std::remove(partial.c_str());
    throw Error(ErrorKind::kIo, 0, e, op, db_.path(), "cannot rename the finished copy into place");
  }
}

IntegrityReport Store::integrity_check() {
  return labelled("integrity check", [&] {
    IntegrityReport report;
    Statement s(db_, "PRAGMA integrity_check");
    while (s.step())
      report.messages.push_back(s.text(0));
    report.ok = report.messages.size() == 1 && report.messages[0] == "ok";
    Statement fk(db_, "PRAGMA foreign_key_check");
    while (fk.step()) {
      report.ok = false;
      report.messages.push_back("foreign key: table " + fk.text(0) + " row " +
                                std::to_string(fk.int64(1)) + " refers to missing " + fk.text(2));
    }
    return report;
  });
}

}  // namespace wetbase::db
