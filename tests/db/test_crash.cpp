// Processes killed with SIGKILL: no partial write, no lock left behind, the lease expires and
// another worker finishes the job. Named locks; requeueing failed runs.
#include <catch2/catch.hpp>

#include <signal.h>

#include <thread>

#include "db/store.hpp"
#include "tests/db/db_test_util.hpp"

using namespace wetbase::db;
using namespace std::chrono_literals;
using wetbase::db::testing::lwd_result;
using wetbase::db::testing::lwd_runs;
using wetbase::db::testing::TempDir;

namespace {

// A forked child that runs f (which signals readiness by writing to the pipe, then blocks),
// killed with SIGKILL once ready.
void kill_when_ready(const std::function<void(int ready_fd)>& f) {
  int ready[2];
  REQUIRE(pipe(ready) == 0);
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    close(ready[0]);
    try {
      f(ready[1]);
    } catch (...) {
    }
    _exit(1);
  }
  close(ready[1]);
  char c = 0;
  REQUIRE(read(ready[0], &c, 1) == 1);
  close(ready[0]);
  REQUIRE(kill(pid, SIGKILL) == 0);
  int status = 0;
  waitpid(pid, &status, 0);
  REQUIRE(WIFSIGNALED(status));
  CHECK(WTERMSIG(status) == SIGKILL);
}

void signal_ready(int fd) {
  const char c = 1;
  if (write(fd, &c, 1) != 1)
    _exit(2);
}

}  // namespace

TEST_CASE("A process killed inside a write transaction leaves no partial write and no lock",
          "[db]") {
  TempDir dir;
  const std::string path = dir.file("killed.db");
  std::int64_t sweep = 0;
  {
    Store store(path);
    sweep = store.create_sweep(R"({"grid":"killed"})", lwd_runs(3)).sweep_id;
  }
  kill_when_ready([&](int ready) {
    Store store(path);
    // Half of a completion: the run marked done, its result not yet stored, not committed.
    Transaction t(store.database(), TransactionKind::kImmediate, "half a completion");
    store.database().exec("UPDATE runs SET status = 'done' WHERE id = 1", "mark done");
    signal_ready(ready);
    for (;;)
      pause();
  });
  StoreOptions options;
  options.busy_timeout_ms = 200;  // the dead process's lock is gone: no wait at all
  Store store(path, options);
  const SweepStatus st = store.sweep_status(sweep);
  CHECK(st.done == 0);
  CHECK(st.queued == 3);
  CHECK(store.lease_next_job("survivor", 60s));  // a write goes through at once
  CHECK(store.integrity_check().ok);
}

TEST_CASE("A worker killed with SIGKILL loses its lease and another worker finishes the job",
          "[db]") {
  TempDir dir;
  const std::string path = dir.file("sigkill.db");
  {
    Store store(path);
    store.create_sweep(R"({"grid":"sigkill"})", lwd_runs(1));
  }
  kill_when_ready([&](int ready) {
    Store store(path);
    const auto job = store.lease_next_job("doomed", 300ms);
    if (!job)
      _exit(3);
    signal_ready(ready);
    for (;;) {  // "running" the job, heartbeating, until killed
      store.heartbeat(job->lease, 300ms);
      std::this_thread::sleep_for(50ms);
    }
  });
  Store store(path);
  const auto before = store.run(1);
  REQUIRE(before);
  CHECK(before->status == RunStatus::kRunning);
  CHECK(before->worker == "doomed");
  // The real clock: the lease (300 ms after the last heartbeat) runs out.
  std::optional<Job> job;
  for (int i = 0; i < 250 && !job; ++i) {  // up to ~5 s on a loaded machine
    job = store.lease_next_job("rescuer", 60s);
    if (!job)
      std::this_thread::sleep_for(20ms);
  }
  REQUIRE(job);
  CHECK(job->lease.run_id == 1);
  CHECK(job->lease.attempt == 2);
  CHECK(store.complete_job(job->lease, lwd_result(5, "rescued")));
  CHECK(store.result(1)->record.state_hash == "rescued");
  CHECK(store.run(1)->worker == "rescuer");
}

TEST_CASE("A named lock has one holder until released or expired", "[db]") {
  TempDir dir;
  const std::string path = dir.file("locks.db");
  std::int64_t now = 1'000'000;
  StoreOptions options;
  options.clock_unix_ms = [&] { return now; };
  Store a(path, options);
  Store b(path, options);
  CHECK(a.try_lock("nightly", "a", 10s));
  CHECK_FALSE(b.try_lock("nightly", "b", 10s));
  CHECK(b.lock_holder("nightly") == "a");
  now += 8'000;
  CHECK(a.try_lock("nightly", "a", 10s));  // renewed to +18 s
  now += 8'000;
  CHECK_FALSE(b.try_lock("nightly", "b", 10s));
  CHECK_FALSE(b.unlock("nightly", "b"));
  CHECK(a.unlock("nightly", "a"));
  CHECK_FALSE(a.lock_holder("nightly"));
  CHECK(b.try_lock("nightly", "b", 1s));
  now += 2'000;  // b's lock expired
  CHECK_FALSE(a.lock_holder("nightly"));
  CHECK(a.try_lock("nightly", "a", 10s));
  CHECK(a.try_lock("specimen:standard:1", "a", 10s));  // locks are independent
  CHECK_FALSE(b.try_lock("specimen:standard:1", "b", 10s));
}

TEST_CASE("Failed runs of a sweep can be requeued", "[db]") {
  TempDir dir;
  Store store(dir.file("requeue.db"));
  const std::int64_t sweep = store.create_sweep(R"({"grid":"requeue"})", lwd_runs(2)).sweep_id;
  for (int i = 0; i < 2; ++i) {
    const auto job = store.lease_next_job("w", 60s);
    REQUIRE(job);
    REQUIRE(store.fail_job(job->lease, "unstable", 1) == RunStatus::kFailed);
  }
  CHECK(store.sweep(sweep)->status == "finished");
  CHECK(store.requeue_failed(sweep) == 2);
  CHECK(store.sweep(sweep)->status == "active");
  const auto job = store.lease_next_job("w", 60s);
  REQUIRE(job);
  CHECK(job->lease.attempt == 1);
  CHECK(store.requeue_failed(sweep) == 0);
}
