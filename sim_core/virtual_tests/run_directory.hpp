#pragma once

// A run directory (`wetbase lwd|dcp --out DIR`, and a job runner's or HTTP handler's run):
//   procedure.json  the definition (the service's scene format; written by the caller)
//   progress.json   everything a resumed run needs besides the state (progress_json)
//   history.csv     the history rows so far
//   state-a.ckpt / state-b.ckpt  the world at the last checkpoint, written alternately so that
//                   a crash between a state and its progress leaves the previous pair intact
//   result.json     the result, once finished (written by the caller)
//   vtk/            frames and run.pvd, with vtk_every_steps > 0

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim_core/virtual_tests/procedures.hpp"

namespace wetbase::sim {

inline constexpr const char* kProcedureFile = "procedure.json";
inline constexpr const char* kProgressFile = "progress.json";
inline constexpr const char* kHistoryFile = "history.csv";
inline constexpr const char* kResultFile = "result.json";

// progress.json's object (format 1); the stage as stage_number(kind, ...).
nlohmann::json progress_json(const ProcedureProgress& p, TestKind kind);
// Reads it back, also from runs saved before the loading window, the energy column or the
// bridges existed; throws std::runtime_error / nlohmann::json::exception when malformed.
ProcedureProgress progress_from_json(const nlohmann::json& j, TestKind kind);
// history.csv: one row per HistoryRow, empty cells for NaN.
std::string history_csv(const std::vector<HistoryRow>& rows);
// Writes a temporary file beside path and renames it; throws std::runtime_error.
void write_atomically(const std::string& path, const std::string& text);

// A run saved in a directory: its progress and the frame interval it ran with.
struct SavedRun {
  ProcedureProgress progress;
  std::uint64_t vtk_every_steps = 0;
};
SavedRun read_saved_run(const std::string& dir, TestKind kind);
// The same from progress.json's text.
SavedRun parse_saved_run(const std::string& progress_text, TestKind kind);

// Makes `control` run into dir: checkpoints there (also every checkpoint_every_wall_s of wall
// time within a phase, 0: at phase ends only), history.csv and progress.json after each, VTK
// frames into dir/vtk every vtk_every_steps (0: none). Creates the directory.
void attach_run_directory(RunControl& control, const std::string& dir, TestKind kind,
                          std::uint64_t vtk_every_steps, double checkpoint_every_wall_s);

}  // namespace wetbase::sim
