#pragma once

#include <exception>
#include <string>
#include <vector>

namespace wetbase::service {

// Each subcommand takes its arguments (after the subcommand name) and returns the exit code:
// 0 success, 1 runtime failure (e.g. an unstable simulation), 2 bad usage or bad input.
int run_command(const std::vector<std::string>& args);
int bench_command(const std::vector<std::string>& args);
int demo_command(const std::vector<std::string>& args);
// `wetbase lwd` / `wetbase dcp` (cmd_test.cpp).
int lwd_command(const std::vector<std::string>& args);
int dcp_command(const std::vector<std::string>& args);
// `wetbase fit` / `wetbase predict` (cmd_calib.cpp).
int fit_command(const std::vector<std::string>& args);
int predict_command(const std::vector<std::string>& args);
// `wetbase study accuracy` (cmd_study.cpp).
int study_command(const std::vector<std::string>& args);
// `wetbase db check|backup`, `import`, `export`, `sweep list` (cmd_db.cpp).
int db_command(const std::vector<std::string>& args);
int import_command(const std::vector<std::string>& args);
int export_command(const std::vector<std::string>& args);
int sweep_command(const std::vector<std::string>& args);

// glibc's tunables the simulating commands restart with (main.cpp: transparent huge pages for
// the heap, the large arrays taken from it); bench reports whether the first is in effect.
inline constexpr char kHugePagesTunable[] = "glibc.malloc.hugetlb=1";
inline constexpr char kHugePagesTunables[] =
    "glibc.malloc.hugetlb=1:glibc.malloc.mmap_threshold=33554432";

// Small argument scanner shared by the subcommands: --flag, --key value.
class Args {
 public:
  explicit Args(std::vector<std::string> args) : args_(std::move(args)) {}
  bool flag(const std::string& name);
  // Value after --name; throws std::invalid_argument when the value is missing.
  bool value(const std::string& name, std::string& out);
  // Remaining positional arguments; throws on any unknown --option left.
  std::vector<std::string> positional() const;

 private:
  std::vector<std::string> args_;
  std::vector<bool> used_ = std::vector<bool>(args_.size(), false);
};

// Parses a number argument in [lo, hi] (an infinite bound: none on that side). Throws
// InputError (service/scene_json.hpp) with field() the option and a message giving the range
// and what was given, e.g. "must be a number in [0, 2] (got 3)", "must be a finite number
// (got nan)".
double parse_number(const std::string& option, const std::string& text, double lo, double hi);
// Any finite number.
double parse_number(const std::string& option, const std::string& text);
// Same for a whole number (counts, threads): a fraction is an error, not truncated.
long long parse_count(const std::string& option, const std::string& text, long long lo,
                      long long hi);
// --preset: throws InputError("--preset", ...) unless text names a preset.
void check_preset_option(const std::string& text);

// The one way a command reports bad input (exit code 2): on stderr "wetbase COMMAND: " and
// e.what() (an InputError's is "FIELD: MESSAGE"), then usage when given; with --json also
// {"error": {"field", "message"}} on stdout, the field "(arguments)" for errors that are not
// an InputError (the argument scanner's "unknown option --x").
int input_error(const char* command, const std::exception& e, bool json_out,
                const char* usage = nullptr);

}  // namespace wetbase::service
