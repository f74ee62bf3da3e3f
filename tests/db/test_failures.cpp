// Failures on real files: concurrent reader and writer processes, a locked database, corrupt
// files, a full disk; and the backup and integrity check.
#include <catch2/catch.hpp>

#include <sys/resource.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>

#include "db/store.hpp"
#include "tests/db/db_test_util.hpp"

using namespace wetbase::db;
using namespace std::chrono_literals;
using wetbase::db::testing::Child;
using wetbase::db::testing::lwd_result;
using wetbase::db::testing::lwd_runs;
using wetbase::db::testing::TempDir;

namespace {

// Completes n jobs of a fresh sweep; returns run id -> state hash of each stored result.
std::map<std::int64_t, std::string> complete_some(Store& store, int n) {
  std::map<std::int64_t, std::string> done;
  for (int i = 0; i < n; ++i) {
    const auto job = store.lease_next_job("setup", 60s);
    REQUIRE(job);
    const std::string hash = "setup-" + std::to_string(i);
    REQUIRE(store.complete_job(job->lease, lwd_result(100 + i, hash)));
    done[job->lease.run_id] = hash;
  }
  return done;
}

// Every result in `expected` is in the file, with its state hash, and the file is sound.
void check_results_intact(const std::string& path,
                          const std::map<std::int64_t, std::string>& expected) {
  Store store(path);
  const IntegrityReport report = store.integrity_check();
  INFO(report.messages.front());
  CHECK(report.ok);
  for (const auto& [run_id, hash] : expected) {
    INFO("run " << run_id);
    const auto r = store.result(run_id);
    REQUIRE(r);
    CHECK(r->record.state_hash == hash);
    CHECK(store.run(run_id)->status == RunStatus::kDone);
  }
  Statement mismatch(store.database(),
                     "SELECT count(*) FROM runs LEFT JOIN results ON results.run_id = runs.id "
                     "WHERE (runs.status = 'done') <> (results.run_id IS NOT NULL)");
  REQUIRE(mismatch.step());
  CHECK(mismatch.int64(0) == 0);  // a result exactly for each done run
}

}  // namespace

TEST_CASE("A reader sees consistent snapshots while another process writes", "[db]") {
  TempDir dir;
  const std::string path = dir.file("wal.db");
  constexpr int kJobs = 60;
  std::int64_t sweep = 0;
  {
    Store store(path);
    sweep = store.create_sweep(R"({"grid":"wal"})", lwd_runs(kJobs)).sweep_id;
  }
  Child writer([&] {
    Store store(path);
    while (const auto job = store.lease_next_job("writer", 60s)) {
      if (!store.complete_job(job->lease, lwd_result(1, "w"), {{"cycles", "c\n1\n"}}))
        return 1;
    }
    return 0;
  });
  Store reader(path);
  int reads = 0;
  int last_done = 0;
  int inconsistent = 0;
  for (;;) {
    const SweepStatus st = reader.sweep_status(sweep);
    ++reads;
    if (st.done != st.results || st.total() != kJobs || st.done < last_done)
      ++inconsistent;
    last_done = st.done;
    int done_rows = 0;
    for (const ExportRow& row : reader.export_rows(sweep)) {
      const bool done = row.run.status == RunStatus::kDone;
      if (done != row.result.has_value())
        ++inconsistent;
      done_rows += done;
    }
    if (done_rows < last_done)
      ++inconsistent;
    if (st.done == kJobs)
      break;
  }
  CHECK(writer.wait() == 0);
  INFO(reads << " snapshots read while the writer wrote");
  CHECK(inconsistent == 0);
  CHECK(reads >= 1);
}

TEST_CASE("A locked database gives a clear error and loses nothing", "[db]") {
  TempDir dir;
  const std::string path = dir.file("locked.db");
  std::map<std::int64_t, std::string> finished;
  Lease held;
  std::int64_t sweep = 0;
  {
    Store store(path);
    sweep = store.create_sweep(R"({"grid":"locked"})", lwd_runs(5)).sweep_id;
    finished = complete_some(store, 2);
    held = store.lease_next_job("parent", 600s)->lease;
  }
  int locked_pipe[2];
  int release_pipe[2];
  REQUIRE(pipe(locked_pipe) == 0);
  REQUIRE(pipe(release_pipe) == 0);
  // Another process takes the write lock and holds it far beyond the busy timeout.
  Child holder([&] {
    Database db(path);
    db.exec("BEGIN EXCLUSIVE", "hold the lock");
    db.exec("UPDATE sweeps SET status = status", "write under the lock");
    char c = 1;
    if (write(locked_pipe[1], &c, 1) != 1)
      return 2;
    if (read(release_pipe[0], &c, 1) != 1)
      return 3;
    db.exec("ROLLBACK", "release the lock");
    return 0;
  });
  char c = 0;
  REQUIRE(read(locked_pipe[0], &c, 1) == 1);
  {
    StoreOptions options;
    options.busy_timeout_ms = 200;
    Store store(path, options);
    std::string message;
    try {
      store.complete_job(held, lwd_result(7, "held"));
      FAIL("a write went through a held lock");
    } catch (const Error& e) {
      message = e.what();
      CHECK(e.kind() == ErrorKind::kBusy);
      CHECK((e.sqlite_code() & 0xff) == 5);  // SQLITE_BUSY
    }
    WARN("locked: " << message);
    CHECK(message.find("complete job " + std::to_string(held.run_id)) != std::string::npos);
    CHECK(message.find(path) != std::string::npos);
    CHECK(message.find("database is locked") != std::string::npos);
    CHECK(message.find("200 ms busy timeout") != std::string::npos);
    // WAL: reading goes on under the other process's write lock.
    CHECK(store.sweep_status(sweep).done == 2);
    CHECK(write(release_pipe[1], &c, 1) == 1);
    CHECK(holder.wait() == 0);
    // The refused completion wrote nothing and kept the lease: it goes through now.
    CHECK(store.complete_job(held, lwd_result(7, "held")));
  }
  finished[held.run_id] = "held";
  for (int fd : {locked_pipe[0], locked_pipe[1], release_pipe[0], release_pipe[1]})
    close(fd);
  check_results_intact(path, finished);
}

TEST_CASE("A file of garbage bytes is refused as not a database", "[db]") {
  TempDir dir;
  const std::string path = dir.file("garbage.db");
  {
    std::ofstream out(path, std::ios::binary);
    for (int i = 0; i < 8192; ++i)
      out.put(static_cast<char>((i * 7919 + 13) & 0xff));
  }
  try {
    Store store(path);
    FAIL("garbage opened as a database");
  } catch (const Error& e) {
    WARN("garbage: " << e.what());
    CHECK(e.kind() == ErrorKind::kNotADatabase);
    CHECK(std::string(e.what()).find(path) != std::string::npos);
    CHECK(std::string(e.what()).find("file is not a database") != std::string::npos);
  }
  CHECK(std::filesystem::file_size(path) == 8192);  // left as it was
}

TEST_CASE("A truncated database gives a clear error", "[db]") {
  TempDir dir;
  const std::string path = dir.file("truncated.db");
  {
    Store store(path);
    store.create_sweep(R"({"grid":"truncated"})", lwd_runs(300));
    complete_some(store, 150);
    store.database().exec("PRAGMA wal_checkpoint(TRUNCATE)", "checkpoint");
  }
  const auto size = std::filesystem::file_size(path);
  REQUIRE(size > 16 * 4096);  // pages beyond the first few, to cut away
  std::filesystem::resize_file(path, size / 2);
  // Opening reads the first pages only; the damage shows when the lost pages are read.
  std::string message;
  try {
    Store store(path);
    const IntegrityReport report = store.integrity_check();
    CHECK_FALSE(report.ok);
    store.export_rows(1);
    FAIL("a truncated file read without error");
  } catch (const Error& e) {
    message = e.what();
    CHECK(e.kind() == ErrorKind::kCorrupt);
  }
  WARN("truncated: " << message);
  CHECK(message.find(path) != std::string::npos);
  CHECK(message.find("malformed") != std::string::npos);
}

TEST_CASE("A full disk gives a clear error and loses no finished result", "[db]") {
  TempDir dir;
  const std::string path = dir.file("full.db");
  std::map<std::int64_t, std::string> finished;
  {
    Store store(path);
    store.create_sweep(R"({"grid":"full"})", lwd_runs(100));
    finished = complete_some(store, 5);
  }
  namespace fs = std::filesystem;
  const std::uintmax_t largest =
      std::max(fs::file_size(path), fs::exists(path + "-wal") ? fs::file_size(path + "-wal") : 0);
  // A child whose files may not grow past the largest file + 256 KiB stores results with
  // 64 KiB histories until a write fails (RLIMIT_FSIZE: EFBIG; SIGXFSZ ignored).
  const std::string stored_list = dir.file("stored.txt");
  const std::string error_file = dir.file("error.txt");
  Child child([&] {
    std::ofstream stored(stored_list);
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{static_cast<rlim_t>(largest + 256 * 1024),
                       static_cast<rlim_t>(largest + 256 * 1024)};
    if (setrlimit(RLIMIT_FSIZE, &limit) != 0)
      return 4;
    const std::string history(64 * 1024, '7');
    try {
      Store store(path);
      for (int i = 0; i < 90; ++i) {
        const auto job = store.lease_next_job("child", 600s);
        if (!job)
          return 3;
        const std::string hash = "child-" + std::to_string(i);
        if (!store.complete_job(job->lease, lwd_result(1, hash), {{"cycles", history}}))
          return 5;
        stored << job->lease.run_id << ' ' << hash << std::endl;
      }
    } catch (const Error& e) {
      std::ofstream(error_file) << e.what() << " errno=" << e.system_errno();
      return e.kind() == ErrorKind::kDiskFull ? 0 : 6;
    }
    return 7;  // never filled up
  });
  const int code = child.wait();
  std::string message;
  std::getline(std::ifstream(error_file), message);
  INFO("child exit " << code << ": " << message);
  REQUIRE(code == 0);
  WARN("full: " << message);
  CHECK(message.find(path) != std::string::npos);
  CHECK(message.find("disk or the file-size limit is full") != std::string::npos);
  std::ifstream in(stored_list);
  std::int64_t id = 0;
  std::string hash;
  int by_child = 0;
  while (in >> id >> hash) {
    finished[id] = hash;
    ++by_child;
  }
  CHECK(by_child >= 1);  // some results went in before the limit was reached
  check_results_intact(path, finished);
}

TEST_CASE("A backup holds the same rows and passes the integrity check", "[db]") {
  TempDir dir;
  const std::string path = dir.file("source.db");
  const std::string copy = dir.file("copy.db");
  Store store(path);
  const std::int64_t sweep = store.create_sweep(R"({"grid":"backup"})", lwd_runs(20)).sweep_id;
  const auto finished = complete_some(store, 12);
  store.insert_fit(R"({"fit_id":"fit-b"})", "fit-b", {finished.begin()->first}, true);
  store.backup_to(copy);
  CHECK_FALSE(std::filesystem::exists(copy + ".partial"));
  // Writes after the backup are not in it.
  store.lease_next_job("later", 60s);

  Store restored(copy);
  const IntegrityReport report = restored.integrity_check();
  CHECK(report.ok);
  CHECK(report.messages == std::vector<std::string>{"ok"});
  const auto a = restored.export_rows(sweep);
  REQUIRE(a.size() == 20);
  int done = 0;
  for (const ExportRow& row : a) {
    if (row.run.status == RunStatus::kDone) {
      ++done;
      REQUIRE(row.result);
      CHECK(row.run.state_hash == finished.at(row.run.id));
      CHECK(row.result->result_json == store.result(row.run.id)->record.result_json);
    }
  }
  CHECK(done == 12);
  CHECK(restored.sweep_status(sweep).running == 0);  // the later lease is not in the copy
  REQUIRE(restored.current_fit());
  CHECK(restored.current_fit()->label == "fit-b");
}
