// Schema, migrations and the connection settings, on real files.
#include <catch2/catch.hpp>

#include <filesystem>

#include "db/schema.hpp"
#include "db/store.hpp"
#include "tests/db/db_test_util.hpp"

using namespace wetbase::db;
using wetbase::db::testing::TempDir;

namespace {

std::string text_pragma(Database& db, const std::string& name) {
  Statement s(db, "PRAGMA " + name);
  REQUIRE(s.step());
  return s.text(0);
}

}  // namespace

TEST_CASE("A fresh file is migrated to the current schema with WAL and foreign keys", "[db]") {
  TempDir dir;
  const std::string path = dir.file("fresh.db");
  {
    Store store(path);
    CHECK(store.schema_version() == kSchemaVersion);
    Database& db = store.database();
    CHECK(db.pragma_int("application_id") == kApplicationId);
    CHECK(text_pragma(db, "journal_mode") == "wal");
    CHECK(db.pragma_int("foreign_keys") == 1);
    CHECK(db.pragma_int("synchronous") == 2);  // FULL
    CHECK(db.pragma_int("busy_timeout") == 5000);
    Statement tables(db,
                     "SELECT group_concat(name, ',') FROM (SELECT name FROM sqlite_schema "
                     "WHERE type = 'table' ORDER BY name)");
    REQUIRE(tables.step());
    CHECK(tables.text(0) == "fit_inputs,fits,histories,locks,results,runs,sweeps");
  }
  // Reopening migrates nothing.
  Database again(path);
  CHECK(migrate(again) == kSchemaVersion);
}

TEST_CASE("A version 1 file is upgraded to the current version keeping its rows", "[db]") {
  TempDir dir;
  const std::string path = dir.file("v1.db");
  {
    // A file as version 1 of the schema wrote it, with a finished run.
    Database db(path);
    CHECK(migrate(db, 1) == 0);
    CHECK(schema_version(db) == 1);
    db.exec(R"sql(
      INSERT INTO sweeps (id, definition_json, definition_hash, created_unix_ms)
        VALUES (1, '{"grid":"table5"}', 'abc', 1000);
      INSERT INTO runs (id, sweep_id, test, procedure_json, procedure_hash, seed, threads,
                        status, wall_s, state_hash, created_unix_ms)
        VALUES (7, 1, 'dcp', '{}', 'def', 3, 1, 'done', 12.5, '48b87ade80e73c55', 1000);
      INSERT INTO results (run_id, result_json, dpi_mm_per_blow, stored_unix_ms)
        VALUES (7, '{"dpi_mm_per_blow":3.5}', 3.5, 1001);
    )sql",
            "seed version 1 rows");
    Statement fits(db, "SELECT count(*) FROM sqlite_schema WHERE name = 'fits'");
    REQUIRE(fits.step());
    CHECK(fits.int64(0) == 0);
  }
  Store store(path);
  CHECK(store.schema_version() == kSchemaVersion);
  const auto run = store.run(7);
  REQUIRE(run);
  CHECK(run->status == RunStatus::kDone);
  CHECK(run->state_hash == "48b87ade80e73c55");
  const auto result = store.result(7);
  REQUIRE(result);
  CHECK(result->record.dpi_mm_per_blow == 3.5);
  CHECK(result->record.wall_s == 12.5);
  // Version 2's tables work on the upgraded file, referring to the version 1 rows.
  const std::int64_t fit = store.insert_fit(R"({"fit_id":"fit-1"})", "fit-1", {7}, true);
  const auto current = store.current_fit();
  REQUIRE(current);
  CHECK(current->id == fit);
  CHECK(current->input_run_ids == std::vector<std::int64_t>{7});
  CHECK(store.integrity_check().ok);
}

TEST_CASE("Each previous schema version upgrades to the current one", "[db]") {
  for (int from = 1; from < kSchemaVersion; ++from) {
    INFO("from version " << from);
    TempDir dir;
    const std::string path = dir.file("previous.db");
    {
      Database db(path);
      migrate(db, from);
      REQUIRE(schema_version(db) == from);
    }
    Store store(path);
    CHECK(store.schema_version() == kSchemaVersion);
    // Something of every version works on the upgraded file.
    const std::int64_t sweep = store.create_sweep(R"({"grid":"upgrade"})", {}).sweep_id;
    const std::int64_t run = store.insert_finished_run(sweep, wetbase::db::testing::lwd_runs(1)[0],
                                                       wetbase::db::testing::lwd_result(1, "u"));
    store.insert_fit(R"({"fit_id":"fit-u"})", "fit-u", {run}, true);
    CHECK(store.try_lock("nightly", "me", std::chrono::seconds(60)));
    CHECK(store.integrity_check().ok);
  }
}

TEST_CASE("A file with a newer schema is refused naming both versions", "[db]") {
  TempDir dir;
  const std::string path = dir.file("newer.db");
  { Store store(path); }
  {
    Database db(path);
    db.exec("PRAGMA user_version = " + std::to_string(kSchemaVersion + 5), "pretend newer");
  }
  try {
    Store store(path);
    FAIL("a newer schema was opened");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::kSchemaTooNew);
    const std::string m = e.what();
    INFO(m);
    CHECK(m.find(path) != std::string::npos);
    CHECK(m.find("schema version " + std::to_string(kSchemaVersion + 5)) != std::string::npos);
    CHECK(m.find("(version " + std::to_string(kSchemaVersion) + ")") != std::string::npos);
  }
  // Refusing wrote nothing.
  Database db(path);
  CHECK(schema_version(db) == kSchemaVersion + 5);
}

TEST_CASE("An SQLite file of another program is refused and not migrated", "[db]") {
  TempDir dir;
  const std::string path = dir.file("other.db");
  {
    Database db(path);
    db.exec("CREATE TABLE notes (id INTEGER PRIMARY KEY, body TEXT)", "create foreign table");
  }
  try {
    Store store(path);
    FAIL("another program's file was opened");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::kNotADatabase);
    CHECK(std::string(e.what()).find("no wetbase schema version") != std::string::npos);
  }
  Database db(path);
  CHECK(schema_version(db) == 0);
}

TEST_CASE("Processes opening a fresh file at once migrate it exactly once", "[db]") {
  TempDir dir;
  const std::string path = dir.file("race.db");
  std::vector<wetbase::db::testing::Child> children;
  for (int i = 0; i < 4; ++i) {
    children.emplace_back([&] {
      Store store(path);
      return store.schema_version() == kSchemaVersion ? 0 : 1;
    });
  }
  for (auto& c : children)
    CHECK(c.wait() == 0);
  Store store(path);
  CHECK(store.schema_version() == kSchemaVersion);
  CHECK(store.integrity_check().ok);
}

TEST_CASE("A missing file is created or refused as asked", "[db]") {
  TempDir dir;
  StoreOptions options;
  options.create = false;
  try {
    Store store(dir.file("missing.db"), options);
    FAIL("a missing file opened without create");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::kCannotOpen);
    CHECK(std::string(e.what()).find(dir.file("missing.db")) != std::string::npos);
  }
  CHECK_FALSE(std::filesystem::exists(dir.file("missing.db")));
  { Store created(dir.file("missing.db")); }
  Store reopened(dir.file("missing.db"), options);
  CHECK(reopened.schema_version() == kSchemaVersion);
}
