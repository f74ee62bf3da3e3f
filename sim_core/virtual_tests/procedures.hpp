#pragma once

#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim_core/virtual_tests/presets.hpp"
#include "sim_core/virtual_tests/procedure_def.hpp"
#include "sim_core/world.hpp"

namespace wetbase::sim {

struct PhaseRecord {
  std::string name;
  PhaseKind kind = PhaseKind::kDrop;
  PhaseEnd ended = PhaseEnd::kSettled;
  SeriesEnd series = SeriesEnd::kNone;  // the phase that ends a compaction or cycle series
  double start_s = 0.0;
  double simulated_s = 0.0;
  double wall_s = 0.0;
};

struct HistoryRow {
  double time_s = 0.0;
  double mean_height_m = 0.0;
  double mean_speed_m_per_s = 0.0;
  double solid_fraction = 0.0;  // below the compactor / plate / surcharge (0 when none rests)
  double compactor_z_m = 0.0;
  double compactor_velocity_m_per_s = 0.0;
  double instrument_z_m = 0.0;  // LWD plate bottom or DCP cone tip
  double instrument_velocity_m_per_s = 0.0;
  double load_N = 0.0;
  std::string phase;
  PhaseKind phase_kind = PhaseKind::kDrop;
  // Particles and bodies, translation and rotation (NaN in rows of runs that predate it).
  double kinetic_energy_J = std::nan("");
};

struct VtkFrame {
  double time_s = 0.0;
  std::string file;  // relative to the output directory
};

// State of the phase in progress, saved with a checkpoint so that a resumed run continues it
// exactly.
struct PhaseProgress {
  bool active = false;
  std::string name;
  double start_s = 0.0;
  double wall_s = 0.0;  // wall time spent in it before the interruption
  double reference_z_m = 0.0;
  double lowest_z_m = 0.0;
  // Lowest height up to PhaseSpec::loading_window_s into the phase (LWD cycles: while loaded).
  double lowest_in_loading_z_m = 0.0;
  SettleMonitor::Memory monitor;
};

// Everything the procedure has done so far: results, histories, where it stands.
struct ProcedureProgress {
  Stage stage = Stage::kCompaction;  // saved as stage_number(kind, stage)
  int counter = 0;                   // impacts / cycles / blows done in the stage
  PhaseProgress phase;
  std::vector<PhaseRecord> phases;
  std::vector<double> compaction_solid_fractions;
  double compacted_fill_height_m = 0.0;
  double compacted_solid_fraction = 0.0;
  std::vector<double> peak_deflections_m;  // LWD, every cycle including seating
  // The same cycles' lowest plate height while loaded (NaN for cycles of runs before it).
  std::vector<double> loading_peak_deflections_m;
  std::vector<double> permanent_sets_m;
  double initial_penetration_m = 0.0;  // DCP
  std::vector<double> penetrations_m;
  double lowest_tip_above_floor_m = 0.0;
  std::vector<HistoryRow> history;
  std::vector<VtkFrame> vtk_frames;
  bool specimen_from_cache = false;
  BridgeDistribution bridges;  // Model I only: the distribution found when moisture went on
  std::string specimen_checkpoint;
  CheckpointSlot checkpoint = CheckpointSlot::kNone;  // state file in checkpoint_dir matching this
  double wall_s = 0.0;                                // before the interruption
};

// What the hold after the protocol showed (ProcedureDef::hold_until_s), from its history rows:
// whether a resting specimen stays at rest or creeps (energy gained, height drifting).
struct HoldSummary {
  double start_s = 0.0, end_s = 0.0;
  std::size_t rows = 0;
  bool finite = true;  // every recorded number of the hold
  double kinetic_energy_start_J = 0.0;
  double kinetic_energy_max_J = 0.0;
  // Means over the first and the last quarter of the hold's rows: a bed that gains energy
  // (an unstable integration, a wrong damping sign) ends above where it began.
  double kinetic_energy_first_quarter_J = 0.0;
  double kinetic_energy_last_quarter_J = 0.0;
  double mean_height_change_mm = 0.0;        // last row minus first
  double instrument_height_change_mm = 0.0;  // plate / cone
  double largest_mean_speed_m_per_s = 0.0;
};

// Summary of the rows of `history` in hold phases (std::nullopt without any).
std::optional<HoldSummary> summarize_hold(const std::vector<HistoryRow>& history);

struct TestResult {
  TestKind kind = TestKind::kLwd;
  Preset preset = Preset::kCustom;
  // LWD
  double deflection_um = 0.0;
  double modulus_MPa = 0.0;
  std::vector<double> peak_deflections_um;
  // Report eq 3 reads Delta as "the peak deflection during loading": the plate's lowest point
  // from the cycle's start to one settle window after the pulse, without the sinking under its
  // own weight that can follow (docs/decisions.md#loading-deflection). Mean of the same cycles and
  // eq 3 with it.
  std::vector<double> loading_peak_deflections_um;
  double loading_deflection_um = 0.0;
  double loading_modulus_MPa = 0.0;
  std::vector<double> permanent_set_um;
  bool converged = false;  // peak deflection changed by less than the tolerance
  // DCP
  double dpi_mm_per_blow = 0.0;
  std::vector<double> penetrations_mm;
  double initial_penetration_mm = 0.0;
  bool boundary_affected = false;
  // Both
  double solid_fraction = 0.0;
  double fill_height_mm = 0.0;
  std::vector<double> compaction_solid_fractions;
  std::size_t particles = 0;
  double dt_s = 0.0;
  double simulated_s = 0.0;
  double wall_s = 0.0;
  std::vector<PhaseRecord> phases;
  std::uint64_t seed = 0;
  int threads = 1;
  std::uint64_t state_hash = 0;
  std::string engine_version;
  bool specimen_from_cache = false;
  Gradation gradation;
  std::optional<BridgeDistribution> bridges;  // Model I only
  // The exponential law's decay length R_m as run (the volume-averaged radius unless given).
  std::optional<double> exponential_decay_length_m;
  std::optional<HoldSummary> hold;  // with ProcedureDef::hold_until_s
};

// The run was stopped on request; a checkpoint to resume from has been written.
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ProgressInfo {
  std::string phase;
  double phase_elapsed_s = 0.0;  // simulated
  double phase_cap_s = 0.0;
  double time_s = 0.0;
  double time_step_s = 0.0;
  double steps_per_s = 0.0;
};

// How a run talks to its caller. All optional.
struct RunControl {
  std::string cache_dir;       // dry specimens; empty: no cache
  std::string checkpoint_dir;  // state.ckpt + the caller's progress file; empty: none
  std::string vtk_dir;         // VTU frames + run.pvd; empty: none
  std::uint64_t vtk_every_steps = 0;
  const std::atomic<bool>* stop_requested = nullptr;
  // Checkpoint and stop (as on a stop request) once the step count reaches this; 0 = never.
  // For time-boxed batch jobs and for tests of resumption.
  std::uint64_t stop_at_step = 0;
  // Also checkpoint within a phase once this much wall time has passed since the last
  // checkpoint (0: at phase ends and on interruption only), so that a run killed without warning
  // loses at most that much; the run goes on, unchanged.
  double checkpoint_every_wall_s = 0.0;
  std::function<void(const ProgressInfo&)> on_progress;  // about twice a second (wall)
  std::function<void(const std::string&)> on_log;        // one line per phase end
  // Called after every phase and on interruption, once state.ckpt holds the matching state.
  std::function<void(const ProcedureProgress&)> save_progress;
};

// Runs the test. With `resume` (progress as last saved) it continues from
// checkpoint_dir/state.ckpt. Throws SceneError / std::invalid_argument for a bad definition,
// SimulationError (naming the phase) when the run turns unstable, Interrupted when stopped.
TestResult run_procedure(const ProcedureDef& def, const RunControl& control,
                         const ProcedureProgress* resume = nullptr);

}  // namespace wetbase::sim
