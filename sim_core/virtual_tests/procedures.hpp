#pragma once

#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim_core/virtual_tests/generate.hpp"
#include "sim_core/moisture.hpp"
#include "sim_core/scene.hpp"
#include "sim_core/virtual_tests/settle.hpp"
#include "sim_core/world.hpp"

namespace wetbase::sim {

// The report's virtual LWD and DCP tests (chapter 4; chapter 9 and appendix C for the numbers):
// a dry specimen is dropped and settled (cached), moisture and the sweep point's friction are
// switched on, a lid or surcharge compacts it, then the instrument is loaded. Every phase ends
// when settled (SettleMonitor) or at its cap and records which.

// How the loose particles start: suspended in a tall column (the report) or packed loosely
// just above the floor (faster; its effect on the packing: docs/decisions.md#quick-compact-start).
struct SpecimenDef {
  std::string mixture_name = "mono10";
  std::vector<SizeClass> mixture = mono10_mixture();
  std::uint32_t particle_count = 1000;
  double cylinder_radius_m = 0.13;
  double start_solid_fraction = 0.1;  // of the generated column: lower = taller suspension
  std::uint64_t seed = 1;
  double fines_fraction = 0.0;  // mass share of the material below 4.75 mm, not resolved
  double fines_passing_fraction[3] = {std::nan(""), std::nan(""), std::nan("")};
  double drop_cap_s = 1.5;
  double drop_min_s = 0.05;  // the bed cannot be settled before it has fallen
};

// A disc dropped repeatedly on the bed (LWD lid; DCP surcharge, which stays on).
struct CompactionDef {
  double mass_kg = 15.0;
  double thickness_m = 0.036;
  double lift_height_m = 0.02;
  int max_impacts = 4;
  int min_impacts = 2;
  double impact_cap_s = 0.5;
  bool impact_ends_when_settled = false;  // report: every impact lasts impact_cap_s
  double impact_min_s = 0.05;
  double solid_fraction_tolerance = 0.001;
  double settle_after_removal_cap_s = 0.5;  // LWD: the lid is removed, the bed settles
};

struct TriangularPulse {
  double peak_force_N = 6280.0;
  double rise_s = 0.02;
  double fall_s = 0.02;
};

struct LwdDef {
  double plate_radius_m = 0.1;
  double plate_mass_kg = 15.0;
  double plate_thickness_m = 0.061;  // 15 kg of steel over 200 mm
  double placement_gap_m = 0.001;    // released from rest this far above the highest particle
  double placement_cap_s = 0.5;
  TriangularPulse pulse;
  double cycle_cap_s = 0.5;
  bool cycle_ends_when_settled = true;
  int seating_cycles = 3;
  int min_measured_cycles = 3;
  int max_measured_cycles = 10;
  double peak_change_tolerance = 0.05;
  // Eq 3: E = 2 r_p sigma (1 - nu_s^2) 1e6 D / Delta, sigma = peak force / plate area.
  double soil_poisson_ratio = 0.35;
  double plate_rigidity_factor = 0.79;
};

struct DcpDef {
  double surcharge_depth_m = 0.6;  // the loose layer it stands for (mass from its weight)
  double surcharge_solid_fraction = 0.6;
  double surcharge_density_kg_per_m3 = 2650.0;
  double cone_mass_kg = 13.0;
  double placement_cap_s = 1.8;
  TriangularPulse pulse{105e3, 0.05e-3, 0.05e-3};
  int blows = 5;
  double blow_cap_s = 1.5;
  double blow_min_s = 0.02;
  double boundary_diameters = 2.0;  // flag when the tip comes this many max diameters to the floor
};

enum class TestKind { kLwd, kDcp };

struct ProcedureDef {
  TestKind kind = TestKind::kLwd;
  std::string preset = "custom";
  SpecimenDef specimen;
  CompactionDef compaction;
  LwdDef lwd;
  DcpDef dcp;
  // Laws and numerics (materials, moisture, friction, damping, step, threads, health); the
  // procedure supplies particles, container radius and bodies. The dry drop uses these with
  // no moisture and the default friction, so one specimen serves every sweep point; the
  // moisture law and the friction given here act from the compaction on.
  SceneDef laws;
  std::string moisture_model = "none";
  // Model I: liquid bridges sized from the settled specimen when moisture is switched on
  // (laws.moisture is then replaced); empty for the other models.
  std::optional<LiquidBridgeSpec> liquid_bridge;
  // The moisture inputs as the user gave them (a JSON object, echoed in results and written
  // back to procedure.json); empty when the definition was built in code.
  std::string moisture_inputs;
  SettleCriterion settle;
  double history_interval_s = 5e-4;
  // Long-run check (issue [accuracy]): after the last cycle or blow the specimen rests, the
  // instrument on it unloaded, until this total simulated time (0 = no hold), in segments of
  // kHoldSegmentS with a checkpoint after each. TestResult::hold summarises it.
  double hold_until_s = 0.0;
};

constexpr double kHoldSegmentS = 0.5;

// The presets: "report" (Tables 11 / 12), "quick" (a small scene; docs/validation.md says how
// it differs) and "standard" (quick at the report's cylinder and plate). Throws
// std::invalid_argument for other names.
ProcedureDef procedure_preset(TestKind kind, const std::string& preset);
// Specimen size x s: the cylinder's radius times s and the particle count times s^3 (the same
// depth in cylinder diameters); the LWD plate scales with the cylinder (their ratio stays, as
// in the set-ups of report appendix B), its mass, peak force and the lid's mass with the area
// (the same stresses), the drop cap with the fall's height. The DCP's cone keeps its size and
// the surcharge its depth.
void scale_specimen(ProcedureDef& def, double s);
// What one run of a preset is worth, as measured with `wetbase study accuracy` and the report
// runs on this machine (docs/accuracy.md, "The presets"; the files named in `source`). Results
// of an unmodified preset carry them, so that one run is not read more precisely than it is.
// NaN: not measured yet. Measured dry at the default friction.
struct PresetFigures {
  std::string quantity;  // the headline result they describe: deflection_um or dpi_mm_per_blow
  double mean = std::nan("");             // of the headline over `seeds` seeds
  double seed_sd_percent = std::nan("");  // sd of one run over those seeds, % of the mean
  int seeds = 0;
  // The automatic step against a quarter of it, and the report's settle tolerance against half
  // of it (means of 3 seeds per setting, %), each with its size in standard errors of the
  // difference: below about 2 it is not resolved from the seed spread.
  double step_error_percent = std::nan(""), step_error_standard_errors = std::nan("");
  double settle_error_percent = std::nan(""), settle_error_standard_errors = std::nan("");
  double wall_s_min = std::nan(""), wall_s_max = std::nan("");  // one run, 1 thread
  std::string source;
};
// std::nullopt for names that are not presets.
std::optional<PresetFigures> preset_figures(TestKind kind, const std::string& preset);
// Surcharge mass of a DCP definition for its cylinder (16.9 kg for the report's).
double surcharge_mass_kg(const DcpDef& dcp, double cylinder_radius_m);
// Eq 3 / 6: E_LWD in MPa from the mean peak deflection in um.
double lwd_modulus_MPa(const LwdDef& lwd, double deflection_um);
// Downward load of a triangular pulse that starts at start_s, as load points.
std::vector<LoadPoint> pulse_load(const TriangularPulse& p, double start_s);

struct PhaseRecord {
  std::string name;
  // "settled", "cap", "duration" (fixed length), "instant"; the phase that ends a series adds
  // ", compaction converged" / ", deflection converged".
  std::string ended;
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
  int stage = 0;    // see the stage lists in procedures.cpp
  int counter = 0;  // impacts / cycles / blows done in the stage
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
  std::string checkpoint_file;  // state file in RunControl::checkpoint_dir matching this
  double wall_s = 0.0;          // before the interruption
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

// Whether a phase (PhaseRecord::name, HistoryRow::phase) is a segment of the hold.
bool is_hold_phase(const std::string& phase_name);
// Summary of the rows of `history` in hold phases (std::nullopt without any).
std::optional<HoldSummary> summarize_hold(const std::vector<HistoryRow>& history);

struct TestResult {
  TestKind kind = TestKind::kLwd;
  std::string preset;
  // LWD
  double deflection_um = 0.0;
  double modulus_MPa = 0.0;
  std::vector<double> peak_deflections_um;
  // Report eq 3 reads Delta as "the peak deflection during loading": the plate's lowest point
  // from the cycle's start to one settle window after the pulse, without the sinking under its
  // own weight that can follow (docs/decisions.md#loading-deflection). Mean of the same cycles
  // and eq 3 with it.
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

// Checks a definition; throws std::invalid_argument naming the field and its allowed range.
void validate_procedure(const ProcedureDef& def);

}  // namespace wetbase::sim
