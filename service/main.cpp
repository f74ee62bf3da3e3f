#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "service/commands.hpp"
#include "sim_core/version.hpp"

namespace {

constexpr const char* kUsage = R"(wetbase - virtual LWD and DCP tests of moist granular base (DEM)

Usage: wetbase <command> [options]

Commands:
  run SCENE.json [--until SECONDS] [--json]
        Run a scene described in JSON and print its final state summary.
  bench [--scene dense-bed|dilute-fall|lwd-cycle|dcp-blow] [--steps N] [--threads T] [--json]
        [--cache-dir DIR] [--particles N] [--settle-cap S] [--moisture JSON]
        [--export-bed FILE.csv]
        Time N steps of a named benchmark scene (particle-steps per second): the settled
        dense bed (built once, falling capped at S s simulated, default 0.25, relaxing at
        0.4 S, and cached in DIR), the same particles' dilute fall from the loose column, or
        the LWD plate's load cycle / the DCP cone's blow on the settled bed.
  demo [--particles 2000] [--threads 2] [--json]
        Drop and settle a few thousand granite spheres in a cylinder; print what was measured.
  lwd | dcp [--preset quick|standard|report] [--scene FILE]
        [--moisture-model none|suction|exponential|liquid-bridge|composition|hybrid]
        [--suction-kPa T] [--moisture-pct W] [--surface-tension-factor G]
        [--moisture-vol-pct W --silt-pct S] [--grading-number GN] [--friction MU] [--seed N]
        [--threads T] [--out DIR] [--vtk N] [--resume DIR] [--cache-dir DIR]
        [--hold-until SECONDS] [--json]
        The report's virtual LWD / DCP test: drop (cached), moisture, compaction, loading.
        --out DIR writes result.json, history.csv, procedure.json and checkpoints (at each
        phase's end and every 10 min); Ctrl-C saves one and --resume DIR continues it.
        --hold-until T then lets the specimen rest to T s simulated and reports whether it
        stays at rest (also on a finished run's --resume). See docs/virtual-tests.md,
        docs/moisture.md, docs/accuracy.md.
  study accuracy --test lwd|dcp [--preset quick|standard|report | --scene FILE]
        [--ladder quick|step|settle|size|history|ci] [--seeds N] [--out DIR] [--json]
        One test at a ladder of numerical settings against the finest, beside the seed
        spread. See docs/accuracy.md.
  fit --results FILE.jsonl [--table TARGETS.csv] [--out FIT.json] [--json]
        Fit the DEM surfaces and the translation to result records (lwd/dcp --json lines).
  predict --gn G --moisture-pct W [--fit FIT.json] [--table TARGETS.csv] [--json]
        Target deflection, E_LWD and DPI from the target table and, with a fit, the DEM path.
  import --db FILE RESULTS.jsonl|RESULT.json ...
        Store result files (lwd/dcp --json objects, or export --format jsonl lines) as
        finished runs, one sweep per file; a run already in the database is not stored again.
  export --db FILE --sweep ID|all [--format csv|jsonl]
        One row per run: provenance and the result's indexed columns (jsonl: the whole result).
  sweep list --db FILE
        The sweeps with their run counts and definitions.
  db check --db FILE | db backup --db FILE --out FILE
        PRAGMA integrity_check (exit 1 when damaged); a consistent copy (SQLite's backup API).
        See db/README.md.

Options:
  --help       Show this help (also: wetbase <command> --help)
  --version    Print the version

Documentation: README.md, docs/step.md, docs/scene-format.md
)";

// The engine's arrays in transparent huge pages. Debian's default (THP `madvise`) gives them only
// to memory that asks, and the pair pass reads particles scattered through some 10 MB, a TLB
// miss per 4 KiB page: with them the pair pass runs faster, with the same bits
// (docs/decisions.md#huge-pages). glibc asks for them when its tunable says so
// (2.35 and later; older ones ignore it), with the large arrays taken from its heap, which it
// advises as it grows, instead of each mapped on its own. It reads its tunables only as a
// process starts, so a command that simulates starts the binary once more with them set.
// GLIBC_TUNABLES already set, or WETBASE_HUGE_PAGES=0, leaves the process as it is; so does
// valgrind (its preload in LD_PRELOAD), under which /proc/self/exe is the tool, which refuses to
// be started directly.
void restart_with_huge_pages(char** argv) {
  const char* preload = std::getenv("LD_PRELOAD");
  if (preload != nullptr && std::strstr(preload, "vgpreload") != nullptr)
    return;
  const char* choice = std::getenv("WETBASE_HUGE_PAGES");
  if (std::getenv("GLIBC_TUNABLES") != nullptr ||
      (choice != nullptr && std::strcmp(choice, "0") == 0))
    return;
  if (setenv("GLIBC_TUNABLES", wetbase::service::kHugePagesTunables, 1) != 0)
    return;
  execv("/proc/self/exe", argv);
  unsetenv("GLIBC_TUNABLES");  // could not start again: go on with 4 KiB pages
}

// The commands: name, entry point, and whether it simulates (restarts with huge pages).
struct Command {
  const char* name;
  int (*run)(const std::vector<std::string>& args);
  bool simulates;
};
constexpr Command kCommands[] = {{"run", wetbase::service::run_command, true},
                                 {"bench", wetbase::service::bench_command, true},
                                 {"demo", wetbase::service::demo_command, true},
                                 {"lwd", wetbase::service::lwd_command, true},
                                 {"dcp", wetbase::service::dcp_command, true},
                                 {"fit", wetbase::service::fit_command, false},
                                 {"predict", wetbase::service::predict_command, false},
                                 {"study", wetbase::service::study_command, true},
                                 {"db", wetbase::service::db_command, false},
                                 {"import", wetbase::service::import_command, false},
                                 {"export", wetbase::service::export_command, false},
                                 {"sweep", wetbase::service::sweep_command, false}};

const Command* command_named(const std::string& name) {
  for (const Command& c : kCommands) {
    if (name == c.name)
      return &c;
  }
  return nullptr;
}

}  // namespace

int main(int argc, char** argv) {
  if (const Command* c = argc > 1 ? command_named(argv[1]) : nullptr; c && c->simulates)
    restart_with_huge_pages(argv);
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::fputs(kUsage, args.empty() ? stderr : stdout);
    return args.empty() ? 2 : 0;
  }
  if (args[0] == "--version") {
    std::printf("wetbase %s\n", wetbase::kVersion);
    return 0;
  }
  const std::string command = args[0];
  args.erase(args.begin());
  for (const std::string& a : args) {
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
  }
  if (const Command* c = command_named(command))
    return c->run(args);
  std::fprintf(stderr, "wetbase: unknown command '%s' (see wetbase --help)\n", command.c_str());
  return 2;
}
