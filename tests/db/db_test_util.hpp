#pragma once

// Helpers of the db tests: a unique temporary folder per test, a forked child process, small
// sweeps and results.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "db/store.hpp"

namespace wetbase::db::testing {

// A fresh folder under $TMPDIR (or /tmp), removed with its contents at the end of the test.
class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base && *base ? base : "/tmp") + "/wetbase-db-XXXXXX";
    if (!mkdtemp(pattern.data()))
      throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// A started child, waited for by wait().
class Child {
 public:
  explicit Child(const std::function<int()>& f) {
    pid_ = fork();
    if (pid_ < 0)
      throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      int code = 101;
      try {
        code = f();
      } catch (...) {
        code = 100;
      }
      _exit(code);
    }
  }
  int wait() {
    int status = 0;
    waitpid(pid_, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }

 private:
  pid_t pid_ = -1;
};

// Runs f in a forked child and returns its exit status (f's return value; 100 if it threw, 101
// for anything else). The child leaves with _exit: no destructor of the parent's objects runs
// twice. Open no connection before forking that the child could inherit and use.
inline int in_child(const std::function<int()>& f) {
  return Child(f).wait();
}

// n LWD runs with seeds 1..n at one procedure.
inline std::vector<NewRun> lwd_runs(int n, const std::string& procedure = R"({"preset":"quick"})") {
  std::vector<NewRun> runs;
  for (int seed = 1; seed <= n; ++seed) {
    NewRun r;
    r.test = "lwd";
    r.procedure_json = procedure;
    r.seed = seed;
    runs.push_back(r);
  }
  return runs;
}

// A result as `wetbase lwd --json` prints it, reduced to the fields db/ reads.
inline ResultRecord lwd_result(double deflection_um, const std::string& state_hash,
                               double wall_s = 1.5) {
  return ResultRecord::from_json(
      R"({"test":"lwd","suction_kPa":27.5,"friction":0.3,"moisture_model":"suction",)"
      R"("deflection_um":)" +
      std::to_string(deflection_um) +
      R"(,"modulus_MPa":7.3,"solid_fraction":0.49,)"
      R"("fill_height_mm":109.0,"engine_version":"0.1.0","state_hash":")" +
      state_hash + R"(","wall_s":)" + std::to_string(wall_s) +
      R"(,"simulated_s":3.25,"dt_s":2.5e-6})");
}

}  // namespace wetbase::db::testing
