// The job queue: leases across processes, expiry, exactly-once completion, retries.
#include <catch2/catch.hpp>

#include <fstream>
#include <map>
#include <set>

#include "db/store.hpp"
#include "tests/db/db_test_util.hpp"

using namespace wetbase::db;
using namespace std::chrono_literals;
using wetbase::db::testing::Child;
using wetbase::db::testing::lwd_result;
using wetbase::db::testing::lwd_runs;
using wetbase::db::testing::TempDir;

TEST_CASE("Processes leasing from one queue never get the same job", "[db]") {
  TempDir dir;
  const std::string path = dir.file("queue.db");
  constexpr int kJobs = 200;
  constexpr int kWorkers = 4;
  std::int64_t sweep = 0;
  {
    Store store(path);
    sweep = store.create_sweep(R"({"grid":"queue"})", lwd_runs(kJobs)).sweep_id;
  }  // closed before forking: no child inherits a connection
  std::vector<Child> workers;
  for (int w = 0; w < kWorkers; ++w) {
    workers.emplace_back([&, w] {
      Store store(path);
      const std::string name = "worker-" + std::to_string(w);
      std::ofstream leased(dir.file(name + ".txt"));
      int lost = 0;
      while (const auto job = store.lease_next_job(name, 60s)) {
        leased << job->lease.run_id << '\n' << std::flush;
        if (!store.complete_job(job->lease, lwd_result(100.0 + w, name)))
          ++lost;
      }
      return lost;
    });
  }
  for (auto& w : workers)
    CHECK(w.wait() == 0);  // every completion found its lease held

  // Every job leased exactly once, across all workers.
  std::map<std::int64_t, int> times_leased;
  int workers_with_jobs = 0;
  for (int w = 0; w < kWorkers; ++w) {
    std::ifstream in(dir.file("worker-" + std::to_string(w) + ".txt"));
    std::int64_t id = 0;
    int n = 0;
    while (in >> id) {
      ++times_leased[id];
      ++n;
    }
    workers_with_jobs += n > 0;
  }
  CHECK(times_leased.size() == kJobs);
  for (const auto& [id, n] : times_leased) {
    INFO("run " << id);
    CHECK(n == 1);
  }
  INFO(workers_with_jobs << " of " << kWorkers << " workers got jobs");
  Store store(path);
  const SweepStatus st = store.sweep_status(sweep);
  CHECK(st.done == kJobs);
  CHECK(st.results == kJobs);
  for (const RunRecord& r : store.runs(sweep))
    CHECK(r.attempts == 1);
  CHECK(store.sweep(sweep)->status == "finished");
}

TEST_CASE("An expired lease is leased again and the first worker's late result is refused",
          "[db]") {
  TempDir dir;
  const std::string path = dir.file("expiry.db");
  std::int64_t now = 5'000'000;
  StoreOptions options;
  options.clock_unix_ms = [&] { return now; };
  Store first(path, options);
  Store second(path, options);
  first.create_sweep(R"({"grid":"expiry"})", lwd_runs(1));
  const auto a = first.lease_next_job("a", 10s);
  REQUIRE(a);
  CHECK(a->lease_expires_unix_ms == now + 10'000);
  CHECK_FALSE(second.lease_next_job("b", 10s));  // held
  now += 9'000;
  CHECK(first.heartbeat(a->lease, 10s));  // now expires at +19 s
  now += 9'500;
  CHECK_FALSE(second.lease_next_job("b", 10s));  // the heartbeat kept it
  now += 1'000;                                  // expired: a stopped heartbeating
  const auto b = second.lease_next_job("b", 10s);
  REQUIRE(b);
  CHECK(b->lease.run_id == a->lease.run_id);
  CHECK(b->lease.attempt == 2);
  // The first worker comes back late: no heartbeat, no completion, no failure.
  CHECK_FALSE(first.heartbeat(a->lease, 10s));
  CHECK_FALSE(first.complete_job(a->lease, lwd_result(1, "late")));
  CHECK_FALSE(first.fail_job(a->lease, "late", 3));
  CHECK(second.complete_job(b->lease, lwd_result(2, "on-time")));
  const auto stored = second.result(b->lease.run_id);
  REQUIRE(stored);
  CHECK(stored->record.state_hash == "on-time");
  CHECK(first.run(a->lease.run_id)->worker == "b");
}

TEST_CASE("A job's result is stored exactly once", "[db]") {
  TempDir dir;
  Store store(dir.file("once.db"));
  store.create_sweep(R"({"grid":"once"})", lwd_runs(1));
  const auto job = store.lease_next_job("w", 60s);
  REQUIRE(job);
  CHECK(store.complete_job(job->lease, lwd_result(10, "first"), {{"cycles", "a\n1\n"}}));
  CHECK_FALSE(store.complete_job(job->lease, lwd_result(20, "second"), {{"cycles", "b\n2\n"}}));
  CHECK_FALSE(store.lease_next_job("w2", 60s));  // a done job is not leasable
  Statement count(store.database(), "SELECT count(*) FROM results");
  REQUIRE(count.step());
  CHECK(count.int64(0) == 1);
  CHECK(store.result(job->lease.run_id)->record.state_hash == "first");
  CHECK(store.history(job->lease.run_id, "cycles") == "a\n1\n");
  // The schema is the backstop: a second result row for the run is a constraint error.
  try {
    store.database().exec("INSERT INTO results (run_id, result_json, stored_unix_ms) VALUES (" +
                              std::to_string(job->lease.run_id) + ", '{}', 0)",
                          "insert a duplicate result");
    FAIL("a second result was stored");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::kConstraint);
    CHECK(e.sqlite_code() == 2067);  // SQLITE_CONSTRAINT_UNIQUE
  }
}

TEST_CASE("A failing job is retried up to max attempts and then marked failed with its error",
          "[db]") {
  TempDir dir;
  Store store(dir.file("retry.db"));
  const std::int64_t sweep = store.create_sweep(R"({"grid":"retry"})", lwd_runs(1)).sweep_id;
  for (int attempt = 1; attempt <= 3; ++attempt) {
    const auto job = store.lease_next_job("w", 60s);
    REQUIRE(job);
    CHECK(job->lease.attempt == attempt);
    const auto status = store.fail_job(job->lease, "NaN in phase drop", 3);
    CHECK(status == (attempt < 3 ? RunStatus::kQueued : RunStatus::kFailed));
  }
  CHECK_FALSE(store.lease_next_job("w", 60s));
  const RunRecord r = store.runs(sweep).at(0);
  CHECK(r.status == RunStatus::kFailed);
  CHECK(r.error == "NaN in phase drop");
  CHECK(r.attempts == 3);
  CHECK(store.sweep(sweep)->status == "finished");
}
