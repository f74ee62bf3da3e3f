#pragma once

// Internal to the procedures (procedures.cpp, specimen_cache.cpp, the phase files): the scene
// a procedure runs, its two bodies, and the runner of one phase.

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

#include "sim_core/virtual_tests/procedures.hpp"

namespace wetbase::sim::detail {

constexpr std::size_t kCompactor = 0;      // lid (LWD) or surcharge (DCP)
constexpr std::size_t kInstrument = 1;     // plate (LWD) or cone-rod (DCP)
constexpr double kParkedHeightM = 10.0;    // far above any bed: a parked body touches nothing
constexpr double kRimClearanceM = 0.5e-3;  // lid / surcharge radius = cylinder radius - this

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t);

// The scene of a procedure: the generated loose particles and both bodies, parked. The dry drop
// and the wet test use the same particles and bodies, so the dry checkpoint loads into both.
SceneDef procedure_scene(const ProcedureDef& def, bool dry);

// Parks a body far above the bed, held; releases it from rest at z_m.
void park(World& w, std::size_t body);
void release_at(World& w, std::size_t body, double z_m);

struct PhaseSpec {
  std::string name;
  PhaseKind kind = PhaseKind::kDrop;
  double cap_s = 1.0;
  double min_s = 0.0;
  bool ends_when_settled = true;
  int watched_body = -1;          // must also be at rest; its lowest height is tracked
  double loading_window_s = 0.0;  // ... and its lowest height up to this time into the phase
};

// Runs the phases of one call of run_procedure: steps until a phase ends, records its history
// rows, frames and progress, and writes the checkpoints.
class PhaseRunner {
 public:
  PhaseRunner(const ProcedureDef& def, const RunControl& control, ProcedureProgress& progress)
      : def_(def), control_(control), progress_(progress) {}

  // Runs (or continues) one phase and records it. `start` changes the state once at the phase's
  // beginning; `model` re-applies what lives in the model (load histories), also after a resume.
  PhaseEnd run_phase(World& w, const PhaseSpec& spec, const std::function<void()>& start,
                     const std::function<void()>& model);

  // Boundary checkpoint: world state, then the progress naming it (two generations, so a crash
  // between the two writes leaves the previous pair intact).
  void save(const World& w);

  // Adds this call of run_procedure's wall time to the progress, once, as it ends or is
  // interrupted, so that a resumed run reports the sum of its legs.
  void add_leg_wall_time() { progress_.wall_s += seconds_since(leg_start_); }
  // The same where the leg may go on (a checkpoint within a phase): counted once, from here on.
  void bank_leg_wall_time() {
    add_leg_wall_time();
    leg_start_ = Clock::now();
  }

  void set_history_every(std::uint64_t steps);
  void record_history(const World& w, const PhaseSpec& spec);

 private:
  struct Timers;
  void begin_phase(World& w, const PhaseSpec& spec, const std::function<void()>& start,
                   SettleMonitor& monitor);
  // Whether the phase ends before the next step, and how.
  bool phase_ends(const World& w, const PhaseSpec& spec, SettleMonitor& monitor, PhaseEnd& end);
  void step_once(World& w, const PhaseSpec& spec);
  void after_step(World& w, const PhaseSpec& spec, const SettleMonitor& monitor, Timers& t);
  void save_in_phase(const World& w, const SettleMonitor& monitor, Timers& t);
  void end_phase(const World& w, const PhaseSpec& spec, PhaseEnd end, const Timers& t);
  void write_frame(const World& w);

  const ProcedureDef& def_;
  const RunControl& control_;
  ProcedureProgress& progress_;
  std::uint64_t history_every_ = 1;
  Clock::time_point leg_start_ = Clock::now();  // this call of run_procedure, or its last banking
};

// The phases of the tests, in the order they run (procedure_phases.cpp). Each returns when its
// stage is done; the stage counter (ProcedureProgress::counter) advances as impacts, cycles or
// blows finish, so a resumed run continues where it stopped.
void prepare_specimen(const ProcedureDef& def, const RunControl& control, PhaseRunner& runner,
                      World& wet, ProcedureProgress& progress, bool resume_drop);
void compact(const ProcedureDef& def, PhaseRunner& runner, World& w, ProcedureProgress& progress);
void lwd_lid_removal(const ProcedureDef& def, PhaseRunner& runner, World& w);
void lwd_plate_placement(const ProcedureDef& def, PhaseRunner& runner, World& w);
void lwd_load_cycles(const ProcedureDef& def, PhaseRunner& runner, World& w,
                     ProcedureProgress& progress);
void dcp_cone_placement(const ProcedureDef& def, PhaseRunner& runner, World& w,
                        ProcedureProgress& progress);
void dcp_blows(const ProcedureDef& def, PhaseRunner& runner, World& w, ProcedureProgress& progress);
void hold(const ProcedureDef& def, PhaseRunner& runner, World& w, ProcedureProgress& progress);

}  // namespace wetbase::sim::detail
