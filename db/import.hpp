#pragma once

// Results made elsewhere as finished runs: the `wetbase lwd|dcp --json` objects of the
// bench/results files, and the lines of `wetbase export --format jsonl`, so that no run already
// made is lost and a fresh database can be seeded from a file.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "db/records.hpp"

namespace wetbase::db {

// One result to import: its sweep, the run it came from and the result itself.
struct ImportedResult {
  std::string sweep_definition_json;
  NewRun run;
  ResultRecord result;
  std::string origin;  // where it was read, for messages ("sweep-quick.jsonl:3")
};

// One line (or file) of JSON as a result to import; origin is copied into the result.
// - A result object (`wetbase lwd|dcp --json`): it goes to the sweep of file_sweep_definition
//   (the file's). It must have "test" (lwd or dcp), an integer
//   "seed" and a 16-hex-digit "state_hash" (the run's identity); "threads" defaults to 1. The
//   result files do not hold the full resolved procedure, so the run's procedure is
//   {"result_inputs": {...}}: the result's fields minus its measured outputs and provenance
//   (the list is in import.cpp), i.e. what the result echoes of its inputs.
// - An export line {"run": {...}, "result": {...}}: the run's own sweep definition (else the
//   file's), procedure, seed, threads and requested step; nullopt when "result" is null (a run
//   that had not finished).
// Throws Error (kInvalidInput) whose detail() says what is wrong.
std::optional<ImportedResult> imported_result_from_json(const std::string& text,
                                                        const std::string& origin,
                                                        const std::string& file_sweep_definition);

// What Store::import_results did.
struct ImportSummary {
  std::vector<std::int64_t> sweep_ids;  // the sweeps of the imported runs, in first-seen order
  int sweeps_created = 0;
  int imported = 0;    // new finished runs
  int duplicates = 0;  // already in the database (same test, seed and state hash)
};

}  // namespace wetbase::db
