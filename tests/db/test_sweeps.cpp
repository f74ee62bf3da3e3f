// Sweeps and runs: idempotent creation, more seeds, status, export, fits.
#include <catch2/catch.hpp>

#include "db/store.hpp"
#include "tests/db/db_test_util.hpp"

using namespace wetbase::db;
using namespace std::chrono_literals;
using wetbase::db::testing::lwd_result;
using wetbase::db::testing::lwd_runs;
using wetbase::db::testing::TempDir;

TEST_CASE("Creating a sweep is idempotent on its definition", "[db]") {
  TempDir dir;
  Store store(dir.file("sweeps.db"));
  const SweepCreated first =
      store.create_sweep(R"({"tau_kPa":[27.5,80.5],"friction":[0.2],"seeds":3})", lwd_runs(6));
  CHECK(first.created);
  CHECK(first.runs_added == 6);
  // The same definition with other key order and spacing: the same sweep, nothing added.
  const SweepCreated again = store.create_sweep(
      R"({ "seeds": 3, "friction": [0.2], "tau_kPa": [27.5, 80.5] })", lwd_runs(9));
  CHECK_FALSE(again.created);
  CHECK(again.sweep_id == first.sweep_id);
  CHECK(again.runs_added == 0);
  CHECK(store.runs(first.sweep_id).size() == 6);
  CHECK(store.sweeps().size() == 1);
  // Another definition is another sweep.
  const SweepCreated other = store.create_sweep(R"({"tau_kPa":[250]})", lwd_runs(2));
  CHECK(other.created);
  CHECK(other.sweep_id != first.sweep_id);

  SECTION("an invalid run writes nothing") {
    std::vector<NewRun> runs = lwd_runs(2);
    runs[1].test = "cbr";
    try {
      store.create_sweep(R"({"tau_kPa":[114]})", runs);
      FAIL("an unknown test was accepted");
    } catch (const Error& e) {
      CHECK(e.kind() == ErrorKind::kInvalidInput);
      CHECK(std::string(e.what()).find("test must be lwd or dcp, not 'cbr'") != std::string::npos);
    }
    CHECK(store.sweeps().size() == 2);  // the sweep row was rolled back with the first run
  }
  SECTION("malformed JSON is refused") {
    CHECK_THROWS_AS(store.create_sweep("{tau: 1", {}), Error);
  }
}

TEST_CASE("Adding seeds adds only new runs and reopens a finished sweep", "[db]") {
  TempDir dir;
  Store store(dir.file("seeds.db"));
  const std::int64_t sweep = store.create_sweep(R"({"grid":"small"})", lwd_runs(2)).sweep_id;
  for (int i = 0; i < 2; ++i) {
    const auto job = store.lease_next_job("w", 60s);
    REQUIRE(job);
    REQUIRE(store.complete_job(job->lease, lwd_result(100.0 + i, "h" + std::to_string(i))));
  }
  auto s = store.sweep(sweep);
  REQUIRE(s);
  CHECK(s->status == "finished");
  CHECK(s->finished_unix_ms);
  CHECK(store.add_runs(sweep, lwd_runs(3)) == 1);  // seeds 1 and 2 exist; seed 3 is new
  s = store.sweep(sweep);
  CHECK(s->status == "active");
  CHECK_FALSE(s->finished_unix_ms);
  CHECK(store.runs(sweep).size() == 3);
  CHECK_THROWS_AS(store.add_runs(sweep + 100, lwd_runs(1)), Error);
}

TEST_CASE("Sweep status counts every state and sums the measured wall times", "[db]") {
  TempDir dir;
  std::int64_t now = 1'000'000;
  StoreOptions options;
  options.clock_unix_ms = [&] { return now; };
  Store store(dir.file("status.db"), options);
  const std::int64_t sweep = store.create_sweep(R"({"grid":"status"})", lwd_runs(5)).sweep_id;
  const auto a = store.lease_next_job("w", 60s);
  const auto b = store.lease_next_job("w", 60s);
  const auto c = store.lease_next_job("w", 60s);
  const auto d = store.lease_next_job("w", 1s);
  REQUIRE((a && b && c && d));
  REQUIRE(store.complete_job(a->lease, lwd_result(100, "a", 10.0)));
  REQUIRE(store.complete_job(b->lease, lwd_result(110, "b", 32.5)));
  REQUIRE(store.fail_job(c->lease, "unstable", 1) == RunStatus::kFailed);
  now += 2000;  // d's lease has expired
  const SweepStatus st = store.sweep_status(sweep);
  CHECK(st.done == 2);
  CHECK(st.results == 2);
  CHECK(st.failed == 1);
  CHECK(st.running == 1);
  CHECK(st.running_expired == 1);
  CHECK(st.queued == 1);
  CHECK(st.total() == 5);
  CHECK(st.done_wall_s == 42.5);  // 10.0 + 32.5, exact in binary

  const auto rows = store.export_rows(sweep);
  REQUIRE(rows.size() == 5);
  CHECK(rows[0].run.status == RunStatus::kDone);
  REQUIRE(rows[0].result);
  CHECK(rows[0].result->deflection_um == 100.0);
  CHECK(rows[0].result->tau_kPa == 27.5);  // from "suction_kPa"
  CHECK(rows[0].result->moisture_model == "suction");
  CHECK(rows[0].run.state_hash == "a");
  CHECK(rows[0].run.engine_version == "0.1.0");
  CHECK(rows[0].run.time_step_s == 2.5e-6);
  CHECK(rows[0].run.simulated_s == 3.25);
  CHECK(rows[2].run.status == RunStatus::kFailed);
  CHECK(rows[2].run.error == "unstable");
  CHECK_FALSE(rows[2].result);
  CHECK(rows[4].run.status == RunStatus::kQueued);
}

TEST_CASE("Histories are stored with their run and read back as CSV", "[db]") {
  TempDir dir;
  Store store(dir.file("hist.db"));
  store.create_sweep(R"({"grid":"hist"})", lwd_runs(1));
  const auto job = store.lease_next_job("w", 60s);
  REQUIRE(job);
  const std::string cycles = "cycle,peak_deflection_um\n1,8909.7\n2,3772.4\n";
  REQUIRE(store.complete_job(job->lease, lwd_result(100, "h"),
                             {{"cycles", cycles}, {"progress", "t_s,phase\n0,drop\n"}}));
  CHECK(store.history(job->lease.run_id, "cycles") == cycles);
  CHECK(store.history_names(job->lease.run_id) == std::vector<std::string>{"cycles", "progress"});
  CHECK_FALSE(store.history(job->lease.run_id, "blows"));
}

TEST_CASE("An imported run is stored once with its result", "[db]") {
  TempDir dir;
  Store store(dir.file("import.db"));
  const std::int64_t sweep =
      store.create_sweep(R"({"import":"bench/results/x.jsonl"})", {}).sweep_id;
  NewRun run = lwd_runs(1)[0];
  const std::int64_t id = store.insert_finished_run(sweep, run, lwd_result(422, "imp"));
  CHECK(store.insert_finished_run(sweep, run, lwd_result(999, "again")) == id);
  const auto rows = store.export_rows(sweep);
  REQUIRE(rows.size() == 1);
  REQUIRE(rows[0].result);
  CHECK(rows[0].result->deflection_um == 422);
  CHECK(rows[0].run.status == RunStatus::kDone);
  CHECK(store.sweep(sweep)->status == "finished");
}

TEST_CASE("At most one fit is current and a fit records its input runs", "[db]") {
  TempDir dir;
  Store store(dir.file("fits.db"));
  const std::int64_t sweep = store.create_sweep(R"({"grid":"fits"})", {}).sweep_id;
  const std::int64_t r1 = store.insert_finished_run(sweep, lwd_runs(2)[0], lwd_result(1, "a"));
  const std::int64_t r2 = store.insert_finished_run(sweep, lwd_runs(2)[1], lwd_result(2, "b"));
  CHECK_FALSE(store.current_fit());
  const std::int64_t f1 = store.insert_fit(R"({"fit_id":"fit-1"})", "fit-1", {r2, r1}, true);
  const std::int64_t f2 = store.insert_fit(R"({"fit_id":"fit-2"})", std::nullopt, {r1});
  REQUIRE(store.current_fit());
  CHECK(store.current_fit()->id == f1);
  CHECK(store.current_fit()->input_run_ids == std::vector<std::int64_t>{r1, r2});
  store.set_current_fit(f2);
  CHECK(store.current_fit()->id == f2);
  CHECK_FALSE(store.fit(f1)->is_current);
  CHECK_THROWS_AS(store.set_current_fit(f2 + 10), Error);
  CHECK(store.current_fit()->id == f2);
  // The schema itself refuses a second current fit.
  try {
    store.database().exec("UPDATE fits SET is_current = 1 WHERE id = " + std::to_string(f1),
                          "second current fit");
    FAIL("two current fits");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::kConstraint);
  }
  // A fit of a run that does not exist is refused whole (foreign key).
  CHECK_THROWS_AS(store.insert_fit(R"({"fit_id":"fit-3"})", "fit-3", {r1, 9999}), Error);
  Statement count(store.database(), "SELECT count(*) FROM fits");
  REQUIRE(count.step());
  CHECK(count.int64(0) == 2);
}
