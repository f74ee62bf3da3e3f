// The phases of the virtual tests after the drop (specimen_cache.cpp): compaction, the LWD's
// lid removal, plate placement and load cycles, the DCP's cone placement and blows, the hold.
#include <algorithm>
#include <cmath>

#include "sim_core/virtual_tests/measure.hpp"
#include "sim_core/virtual_tests/phase_runner.hpp"

namespace wetbase::sim::detail {

namespace {

// Whether the LWD's peak deflection has settled: the last two measured cycles differ by less
// than the tolerance.
bool deflection_converged(const LwdDef& l, const ProcedureProgress& progress) {
  const int measured = progress.counter - l.seating_cycles;
  if (measured < l.min_measured_cycles)
    return false;
  const auto& d = progress.peak_deflections_m;
  const double change = std::abs(d.back() - d[d.size() - 2]) / d[d.size() - 2];
  return change < l.peak_change_tolerance;
}

// One LWD cycle (seating or load) with the plate's deflections it leaves in the progress.
void lwd_cycle(const ProcedureDef& def, PhaseRunner& runner, World& w,
               ProcedureProgress& progress) {
  const LwdDef& l = def.lwd;
  const double loaded_s = l.pulse.rise_s + l.pulse.fall_s + def.settle.window_s;
  const int c = progress.counter;
  const bool seating = c < l.seating_cycles;
  const std::string name = (seating ? "seating cycle " + std::to_string(c + 1)
                                    : "load cycle " + std::to_string(c + 1 - l.seating_cycles));
  runner.run_phase(
      w,
      {name, seating ? PhaseKind::kSeatingCycle : PhaseKind::kLoadCycle, l.cycle_cap_s, loaded_s,
       l.cycle_ends_when_settled, static_cast<int>(kInstrument), loaded_s},
      nullptr,
      [&] { w.mutable_body_def(kInstrument).load = pulse_load(l.pulse, progress.phase.start_s); });
  const BodyState& plate = w.state().bodies[kInstrument];
  // run_phase keeps the reference and lowest height of the finished phase.
  const PhaseProgress& p = progress.phase;
  progress.peak_deflections_m.push_back(p.reference_z_m - p.lowest_z_m);
  progress.loading_peak_deflections_m.push_back(p.reference_z_m - p.lowest_in_loading_z_m);
  progress.permanent_sets_m.push_back(p.reference_z_m - plate.z_m);
  ++progress.counter;
}

}  // namespace

void compact(const ProcedureDef& def, PhaseRunner& runner, World& w, ProcedureProgress& progress) {
  const CompactionDef& c = def.compaction;
  const double floor = w.model().scene.container.floor_z_m;
  while (progress.counter < c.max_impacts) {
    const int k = progress.counter + 1;
    const PhaseSpec spec{"compaction impact " + std::to_string(k),
                         PhaseKind::kCompactionImpact,
                         c.impact_cap_s,
                         c.impact_min_s,
                         c.impact_ends_when_settled,
                         static_cast<int>(kCompactor)};
    runner.run_phase(
        w, spec, [&] { release_at(w, kCompactor, highest_top_m(w, 0.0) + c.lift_height_m); },
        nullptr);
    const double height = w.state().bodies[kCompactor].z_m - floor;
    progress.compaction_solid_fractions.push_back(solid_fraction_below(w, height));
    progress.compacted_fill_height_m = height;
    progress.compacted_solid_fraction = progress.compaction_solid_fractions.back();
    ++progress.counter;
    const auto& phi = progress.compaction_solid_fractions;
    const bool steady = phi.size() >= 2 && progress.counter >= c.min_impacts &&
                        std::abs(phi.back() - phi[phi.size() - 2]) < c.solid_fraction_tolerance;
    if (steady) {
      progress.phases.back().series = SeriesEnd::kCompactionConverged;
      break;
    }
    runner.save(w);
  }
}

void lwd_lid_removal(const ProcedureDef& def, PhaseRunner& runner, World& w) {
  runner.run_phase(w,
                   {"settle after lid removal", PhaseKind::kLidRemoval,
                    def.compaction.settle_after_removal_cap_s, 0.02, true, -1},
                   nullptr, nullptr);
}

void lwd_plate_placement(const ProcedureDef& def, PhaseRunner& runner, World& w) {
  const LwdDef& l = def.lwd;
  runner.run_phase(
      w,
      {"plate placement", PhaseKind::kPlatePlacement, l.placement_cap_s, 0.02, true,
       static_cast<int>(kInstrument)},
      [&] { release_at(w, kInstrument, highest_top_m(w, l.plate_radius_m) + l.placement_gap_m); },
      nullptr);
}

void lwd_load_cycles(const ProcedureDef& def, PhaseRunner& runner, World& w,
                     ProcedureProgress& progress) {
  const LwdDef& l = def.lwd;
  while (true) {
    lwd_cycle(def, runner, w, progress);
    if (deflection_converged(l, progress)) {
      progress.phases.back().series = SeriesEnd::kDeflectionConverged;
      break;
    }
    if (progress.counter - l.seating_cycles >= l.max_measured_cycles)
      break;
    runner.save(w);
  }
}

void dcp_cone_placement(const ProcedureDef& def, PhaseRunner& runner, World& w,
                        ProcedureProgress& progress) {
  runner.run_phase(
      w,
      {"cone placement", PhaseKind::kConePlacement, def.dcp.placement_cap_s, 0.02, true,
       static_cast<int>(kInstrument)},
      [&] { release_at(w, kInstrument, w.state().bodies[kCompactor].z_m); }, nullptr);
  const double floor = w.model().scene.container.floor_z_m;
  progress.initial_penetration_m = progress.phase.reference_z_m - w.state().bodies[kInstrument].z_m;
  progress.lowest_tip_above_floor_m = progress.phase.lowest_z_m - floor;
}

void dcp_blows(const ProcedureDef& def, PhaseRunner& runner, World& w,
               ProcedureProgress& progress) {
  const DcpDef& d = def.dcp;
  const double floor = w.model().scene.container.floor_z_m;
  while (progress.counter < d.blows) {
    runner.run_phase(
        w,
        {"blow " + std::to_string(progress.counter + 1), PhaseKind::kBlow, d.blow_cap_s,
         std::max(d.blow_min_s, d.pulse.rise_s + d.pulse.fall_s + def.settle.window_s), true,
         static_cast<int>(kInstrument)},
        nullptr, [&] {
          w.mutable_body_def(kInstrument).load = pulse_load(d.pulse, progress.phase.start_s);
        });
    progress.penetrations_m.push_back(progress.phase.reference_z_m -
                                      w.state().bodies[kInstrument].z_m);
    progress.lowest_tip_above_floor_m =
        std::min(progress.lowest_tip_above_floor_m, progress.phase.lowest_z_m - floor);
    ++progress.counter;
    if (progress.counter < d.blows)
      runner.save(w);
  }
}

void hold(const ProcedureDef& def, PhaseRunner& runner, World& w, ProcedureProgress& progress) {
  // Segments end on a checkpoint each, so a killed long run loses at most one. They are
  // counted from the phase records, not progress.counter: a run finished before the hold
  // existed resumes here with its cycle counter.
  const double dt = w.time_step_s();
  while (w.time_s() < def.hold_until_s - 0.5 * dt) {
    const auto done =
        std::count_if(progress.phases.begin(), progress.phases.end(),
                      [](const PhaseRecord& r) { return r.kind == PhaseKind::kHold; });
    const std::string name = "hold " + std::to_string(done + 1);
    // A resumed segment keeps its start, hence its end.
    const bool resumed = progress.phase.active && progress.phase.name == name;
    const double start_s = resumed ? progress.phase.start_s : w.time_s();
    runner.run_phase(w,
                     {name, PhaseKind::kHold, std::min(kHoldSegmentS, def.hold_until_s - start_s),
                      0.0, false, static_cast<int>(kInstrument)},
                     nullptr, nullptr);
    runner.save(w);
  }
}

}  // namespace wetbase::sim::detail
