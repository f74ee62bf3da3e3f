// The surrogate database's commands that need no job runner: `wetbase db check|backup`,
// `wetbase import`, `wetbase export` and `wetbase sweep list` (db/README.md has the schema).
#include <charconv>
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "db/store.hpp"
#include "service/commands.hpp"
#include "service/scene_json.hpp"

namespace wetbase::service {

namespace {

using nlohmann::json;

constexpr const char* kDbUsage =
    "usage: wetbase db check --db FILE\n"
    "       wetbase db backup --db FILE --out FILE\n";
constexpr const char* kImportUsage =
    "usage: wetbase import --db FILE RESULTS.jsonl|RESULT.json ...\n";
constexpr const char* kExportUsage =
    "usage: wetbase export --db FILE --sweep ID|all [--format csv|jsonl]\n";
constexpr const char* kSweepUsage = "usage: wetbase sweep list --db FILE\n";

// A database error: on stderr "wetbase COMMAND: " and its message. Exit 2 when the file given
// is not one this wetbase can use (missing, another program's, a newer schema), the db layer
// refused an argument, or the input conflicts with what is stored (a constraint); 1 for the
// rest (locked, disk full, damaged, I/O).
int db_failure(const char* command, const db::Error& e) {
  std::fprintf(stderr, "wetbase %s: %s\n", command, e.what());
  switch (e.kind()) {
    case db::ErrorKind::kCannotOpen:
    case db::ErrorKind::kNotADatabase:
    case db::ErrorKind::kSchemaTooNew:
    case db::ErrorKind::kInvalidInput:
    case db::ErrorKind::kConstraint:
      return 2;
    default:
      return 1;
  }
}

// A database that must exist already (a missing file is an error, not a new empty database).
db::StoreOptions existing_only() {
  db::StoreOptions o;
  o.create = false;
  return o;
}

std::string required_value(Args& args, const std::string& name) {
  std::string out;
  if (!args.value(name, out) || out.empty())
    throw InputError(name, "is required");
  return out;
}

// The subcommand (first argument) and the rest.
std::string subcommand(const std::vector<std::string>& raw, std::vector<std::string>& rest) {
  if (raw.empty() || raw[0].starts_with("-"))
    return "";
  rest.assign(raw.begin() + 1, raw.end());
  return raw[0];
}

// --- db check | backup --------------------------------------------------------------------

// PRAGMA integrity_check (and foreign_key_check): exit 0 sound, 1 damaged (with the messages).
int db_check(const std::string& path) {
  db::IntegrityReport report;
  try {
    db::Store store(path, existing_only());
    report = store.integrity_check();
  } catch (const db::Error& e) {
    if (e.kind() != db::ErrorKind::kCorrupt && e.kind() != db::ErrorKind::kNotADatabase)
      throw;
    std::printf("%s: damaged: %s [%s]; restore the last backup\n", path.c_str(), e.detail().c_str(),
                db::code_name(e.sqlite_code()).c_str());
    return 1;
  }
  if (report.ok) {
    std::printf("%s: ok\n", path.c_str());
    return 0;
  }
  std::printf("%s: damaged (%zu problems; restore the last backup):\n", path.c_str(),
              report.messages.size());
  for (const std::string& m : report.messages)
    std::printf("  %s\n", m.c_str());
  return 1;
}

int db_backup(const std::string& path, const std::string& out) {
  db::Store store(path, existing_only());
  store.backup_to(out);
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(out, ec);
  std::printf("%s: backed up to %s (%" PRIuMAX " bytes)\n", path.c_str(), out.c_str(),
              static_cast<std::uintmax_t>(ec ? 0 : bytes));
  return 0;
}

// --- import -------------------------------------------------------------------------------

// One source file read: its results.
struct SourceFile {
  std::string path;
  std::string sweep_definition;  // of its result objects (export lines name their own)
  std::vector<db::ImportedResult> results;
  int unfinished = 0;  // export lines of runs without a result
};

// A file's sweep: named by its folder and name (not the path as typed), so importing it again
// from another directory or checkout finds the same sweep.
std::string import_definition(const std::string& path) {
  const std::filesystem::path p = std::filesystem::absolute(path).lexically_normal();
  const std::string name = (p.parent_path().filename() / p.filename()).generic_string();
  return json{{"import", {{"file", name}}}}.dump();
}

// Adds the result in text (from origin) to file, or its error to errors.
void add_result(SourceFile& file, const std::string& text, const std::string& origin,
                std::vector<std::string>& errors) {
  try {
    if (auto r = db::imported_result_from_json(text, origin, file.sweep_definition))
      file.results.push_back(std::move(*r));
    else
      ++file.unfinished;
  } catch (const db::Error& e) {
    errors.push_back(origin + ": " + e.detail());
  }
}

// A .json file is one result; any other is JSON Lines, skipping blank lines and '#' comments
// (bench/results files start with one naming the machine and the commit).
SourceFile read_source(const std::string& path, std::vector<std::string>& errors) {
  SourceFile file{path, import_definition(path), {}, 0};
  const std::string text = read_input_file(path);
  if (std::filesystem::path(path).extension() == ".json") {
    add_result(file, text, path, errors);
    return file;
  }
  std::size_t start = 0;
  for (int line = 1; start < text.size(); ++line) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos)
      end = text.size();
    const std::string content = text.substr(start, end - start);
    start = end + 1;
    if (content.find_first_not_of(" \t\r") == std::string::npos || content[0] == '#')
      continue;
    add_result(file, content, path + ":" + std::to_string(line), errors);
  }
  return file;
}

void print_import(const SourceFile& file, const db::ImportSummary& s) {
  const std::size_t n = file.results.size();
  std::printf("%s: %zu result%s, %d imported, %d already in the database", file.path.c_str(), n,
              n == 1 ? "" : "s", s.imported, s.duplicates);
  if (file.unfinished > 0)
    std::printf(", %d runs without a result skipped", file.unfinished);
  std::string sweeps;
  for (std::int64_t id : s.sweep_ids)
    sweeps += (sweeps.empty() ? "" : ", ") + std::to_string(id);
  if (!sweeps.empty()) {
    std::printf(" (sweep%s %s%s)", s.sweep_ids.size() == 1 ? "" : "s", sweeps.c_str(),
                s.sweeps_created > 0 ? ", new" : "");
  }
  std::printf("\n");
}

// Every file is read and checked before anything is written: one malformed line refuses the
// whole import. Then each file is imported in one transaction.
int import_files(const std::string& db_path, const std::vector<std::string>& paths) {
  std::vector<std::string> errors;
  std::vector<SourceFile> files;
  for (const std::string& p : paths)
    files.push_back(read_source(p, errors));
  if (!errors.empty()) {
    for (const std::string& e : errors)
      std::fprintf(stderr, "wetbase import: %s\n", e.c_str());
    std::fprintf(stderr, "wetbase import: %zu malformed; nothing was imported\n", errors.size());
    return 2;
  }
  db::Store store(db_path);
  int imported = 0, total = 0;
  for (const SourceFile& f : files) {
    db::ImportSummary s;
    try {
      s = store.import_results(f.results);
    } catch (const db::Error& e) {
      const int code = db_failure("import", e);
      std::fprintf(
          stderr,
          "wetbase import: nothing of %s was imported (the files before it were: %d new runs)\n",
          f.path.c_str(), imported);
      return code;
    }
    print_import(f, s);
    imported += s.imported;
    total += static_cast<int>(f.results.size());
  }
  std::printf("imported %d of %d results from %zu files into %s\n", imported, total, files.size(),
              db_path.c_str());
  return 0;
}

// --- export -------------------------------------------------------------------------------

std::string csv_number(const std::optional<double>& v) {
  if (!v)
    return "";
  // The shortest text that reads back as the same double.
  char out[32];
  const auto end = std::to_chars(out, out + sizeof out, *v).ptr;
  return std::string(out, end);
}

// RFC 4180: a field with a comma, a quote or a line break is quoted, its quotes doubled.
std::string csv_text(const std::optional<std::string>& v) {
  if (!v)
    return "";
  if (v->find_first_of(",\"\r\n") == std::string::npos)
    return *v;
  std::string out = "\"";
  for (char c : *v)
    out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

constexpr const char* kCsvHeader =
    "run_id,sweep_id,test,seed,threads,time_step_s,requested_time_step_s,engine_version,"
    "state_hash,status,wall_s,simulated_s,worker,attempts,procedure_hash,error,tau_kPa,friction,"
    "moisture_model,deflection_um,modulus_MPa,dpi_mm_per_blow,solid_fraction,fill_height_mm";

std::string csv_row(const db::ExportRow& row) {
  const db::RunRecord& r = row.run;
  const db::ResultRecord res = row.result.value_or(db::ResultRecord{});
  const std::vector<std::string> fields = {std::to_string(r.id),
                                           std::to_string(r.sweep_id),
                                           r.test,
                                           std::to_string(r.seed),
                                           std::to_string(r.threads),
                                           csv_number(r.time_step_s),
                                           csv_number(r.requested_time_step_s),
                                           csv_text(r.engine_version),
                                           csv_text(r.state_hash),
                                           db::to_string(r.status),
                                           csv_number(r.wall_s),
                                           csv_number(r.simulated_s),
                                           csv_text(r.worker),
                                           std::to_string(r.attempts),
                                           r.procedure_hash,
                                           csv_text(r.error),
                                           csv_number(res.tau_kPa),
                                           csv_number(res.friction),
                                           csv_text(res.moisture_model),
                                           csv_number(res.deflection_um),
                                           csv_number(res.modulus_MPa),
                                           csv_number(res.dpi_mm_per_blow),
                                           csv_number(res.solid_fraction),
                                           csv_number(res.fill_height_mm)};
  std::string out;
  for (const std::string& f : fields)
    out += (out.empty() ? "" : ",") + f;
  return out;
}

template <class T>
json optional_json(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}

// {"run": {provenance, procedure, its sweep's definition}, "result": the result object or
// null}; `wetbase import` reads it back into the same sweeps.
json jsonl_row(const db::ExportRow& row, const std::string& sweep_definition) {
  const db::RunRecord& r = row.run;
  json run = {{"run_id", r.id},
              {"sweep_id", r.sweep_id},
              {"test", r.test},
              {"seed", r.seed},
              {"threads", r.threads},
              {"time_step_s", optional_json(r.time_step_s)},
              {"requested_time_step_s", optional_json(r.requested_time_step_s)},
              {"engine_version", optional_json(r.engine_version)},
              {"state_hash", optional_json(r.state_hash)},
              {"status", db::to_string(r.status)},
              {"error", optional_json(r.error)},
              {"wall_s", optional_json(r.wall_s)},
              {"simulated_s", optional_json(r.simulated_s)},
              {"worker", optional_json(r.worker)},
              {"attempts", r.attempts},
              {"procedure_hash", r.procedure_hash},
              {"procedure", json::parse(r.procedure_json)},
              {"sweep_definition", json::parse(sweep_definition)}};
  return {{"run", run},
          {"result", row.result ? json::parse(row.result->result_json) : json(nullptr)}};
}

// The sweeps --sweep names: one id, or all of them.
std::vector<db::SweepRecord> chosen_sweeps(db::Store& store, const std::string& text,
                                           const std::string& db_path) {
  if (text == "all")
    return store.sweeps();
  const auto id = static_cast<std::int64_t>(
      parse_count("--sweep", text, 1, std::numeric_limits<std::int32_t>::max()));
  std::optional<db::SweepRecord> sweep = store.sweep(id);
  if (!sweep)
    throw InputError("--sweep",
                     "no sweep " + text + " in " + db_path + " (see wetbase sweep list)");
  return {*sweep};
}

int export_rows(const std::string& db_path, const std::string& sweep, const std::string& format) {
  if (format != "csv" && format != "jsonl")
    throw InputError("--format", "must be csv or jsonl (got '" + format + "')");
  db::Store store(db_path, existing_only());
  const std::vector<db::SweepRecord> sweeps = chosen_sweeps(store, sweep, db_path);
  if (format == "csv")
    std::printf("%s\n", kCsvHeader);
  for (const db::SweepRecord& s : sweeps) {
    for (const db::ExportRow& row : store.export_rows(s.id)) {
      const std::string line =
          format == "csv" ? csv_row(row) : jsonl_row(row, s.definition_json).dump();
      std::printf("%s\n", line.c_str());
    }
  }
  return 0;
}

// --- sweep list ---------------------------------------------------------------------------

int sweep_list(const std::string& db_path) {
  db::Store store(db_path, existing_only());
  std::printf("%-5s %-8s %6s %6s %6s %6s  %s\n", "id", "status", "runs", "done", "failed", "queued",
              "definition");
  for (const db::SweepRecord& s : store.sweeps()) {
    const db::SweepStatus st = store.sweep_status(s.id);
    std::printf("%-5" PRId64 " %-8s %6d %6d %6d %6d  %s\n", s.id, s.status.c_str(), st.total(),
                st.done, st.failed, st.queued + st.running, s.definition_json.c_str());
  }
  return 0;
}

}  // namespace

int db_command(const std::vector<std::string>& raw) {
  std::vector<std::string> rest;
  const std::string sub = subcommand(raw, rest);
  Args args(rest);
  try {
    if (sub != "check" && sub != "backup")
      throw InputError("(command)", "expected check or backup (got '" + sub + "')");
    const std::string path = required_value(args, "--db");
    const std::string out = sub == "backup" ? required_value(args, "--out") : "";
    if (!args.positional().empty())
      throw std::invalid_argument("unexpected argument " + args.positional()[0]);
    return sub == "check" ? db_check(path) : db_backup(path, out);
  } catch (const db::Error& e) {
    return db_failure("db", e);
  } catch (const std::invalid_argument& e) {
    return input_error("db", e, false, kDbUsage);
  }
}

int import_command(const std::vector<std::string>& raw) {
  Args args(raw);
  try {
    const std::string path = required_value(args, "--db");
    const std::vector<std::string> files = args.positional();
    if (files.empty())
      throw InputError("(files)", "expected one or more RESULTS.jsonl or RESULT.json");
    return import_files(path, files);
  } catch (const db::Error& e) {
    return db_failure("import", e);
  } catch (const std::invalid_argument& e) {
    return input_error("import", e, false, kImportUsage);
  }
}

int export_command(const std::vector<std::string>& raw) {
  Args args(raw);
  try {
    const std::string path = required_value(args, "--db");
    const std::string sweep = required_value(args, "--sweep");
    std::string format = "csv";
    args.value("--format", format);
    if (!args.positional().empty())
      throw std::invalid_argument("unexpected argument " + args.positional()[0]);
    return export_rows(path, sweep, format);
  } catch (const db::Error& e) {
    return db_failure("export", e);
  } catch (const std::invalid_argument& e) {
    return input_error("export", e, false, kExportUsage);
  }
}

int sweep_command(const std::vector<std::string>& raw) {
  std::vector<std::string> rest;
  const std::string sub = subcommand(raw, rest);
  Args args(rest);
  try {
    if (sub != "list")
      throw InputError("(command)", "expected list (got '" + sub + "')");
    const std::string path = required_value(args, "--db");
    if (!args.positional().empty())
      throw std::invalid_argument("unexpected argument " + args.positional()[0]);
    return sweep_list(path);
  } catch (const db::Error& e) {
    return db_failure("sweep", e);
  } catch (const std::invalid_argument& e) {
    return input_error("sweep", e, false, kSweepUsage);
  }
}

}  // namespace wetbase::service
