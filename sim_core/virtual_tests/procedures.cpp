#include "sim_core/virtual_tests/procedures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "sim_core/version.hpp"
#include "sim_core/virtual_tests/phase_runner.hpp"

namespace wetbase::sim {

namespace {

using detail::kCompactor;
using detail::kInstrument;
using detail::PhaseRunner;

void require(bool ok, const std::string& field, const std::string& range, double value) {
  if (!ok) {
    char got[48];
    std::snprintf(got, sizeof got, "%g", value);
    throw SceneError(field, "must be " + range + " (got " + got + ")");
  }
}

double mean_of_last(const std::vector<double>& v, std::size_t n) {
  n = std::min(n, v.size());
  double sum = 0.0;
  for (std::size_t k = v.size() - n; k < v.size(); ++k)
    sum += v[k];
  return n ? sum / static_cast<double>(n) : 0.0;
}

// Delta of eq 3 from per-cycle values (seating first): the mean of the last 3 measured cycles.
double mean_of_measured_cycles(const std::vector<double>& per_cycle, int seating_cycles) {
  const std::size_t seating =
      std::min(per_cycle.size(), static_cast<std::size_t>(std::max(0, seating_cycles)));
  return mean_of_last({per_cycle.begin() + static_cast<std::ptrdiff_t>(seating), per_cycle.end()},
                      3);
}

// A resumed run: the wet world from the run's checkpoint (Model I: with the bridges as sized
// when moisture went on).
void resume_wet(const ProcedureDef& def, const RunControl& control, World& w,
                const ProcedureProgress& progress) {
#ifndef WETBASE_DRY_ONLY
  if (def.liquid_bridge) {
    const auto [lo, hi] = std::minmax_element(w.model().radius_m.begin(), w.model().radius_m.end());
    w.set_moisture(liquid_bridge_law(def.liquid_bridge->surface_tension_N_per_m,
                                     progress.bridges.bridge_volume_m3,
                                     def.liquid_bridge->contact_angle_rad, *lo, *hi));
  }
#else
  (void)def;
#endif
  w.load_checkpoint(control.checkpoint_dir + "/" + checkpoint_file_name(progress.checkpoint));
}

// Model I: the bridges sized for the settled specimen.
void size_liquid_bridges([[maybe_unused]] const ProcedureDef& def,
                         [[maybe_unused]] const RunControl& control, [[maybe_unused]] World& w,
                         [[maybe_unused]] ProcedureProgress& progress) {
#ifndef WETBASE_DRY_ONLY
  if (!def.liquid_bridge)
    return;
  w.set_moisture(liquid_bridge_law(*def.liquid_bridge, w.state().position_m, w.model().radius_m,
                                   w.model().mass_kg, progress.bridges));
  if (control.on_log) {
    char line[200];
    std::snprintf(
        line, sizeof line, "liquid bridges: V_br %.4g mm^3, S_cr %.4g mm, N_b %zu (%d iterations)",
        1e9 * progress.bridges.bridge_volume_m3, 1e3 * progress.bridges.critical_half_separation_m,
        progress.bridges.bridges, progress.bridges.iterations);
    control.on_log(line);
  }
#endif
}

// A new run (or one interrupted in its drop): the dry specimen, then moisture and the sweep
// point's friction, which act from here on (the wet world's laws); the forces are re-evaluated
// with them before the first wet step.
void start_wet(const ProcedureDef& def, const RunControl& control, PhaseRunner& runner, World& w,
               ProcedureProgress& progress, bool resume_drop) {
  detail::prepare_specimen(def, control, runner, w, progress, resume_drop);
  size_liquid_bridges(def, control, w, progress);
  w.refresh_forces();
  progress.phases.push_back(
      {std::string("moisture on (") + moisture_model_name(def.moisture_model) + ")",
       PhaseKind::kMoistureOn, PhaseEnd::kInstant, SeriesEnd::kNone, w.time_s(), 0.0, 0.0});
  progress.stage = Stage::kCompaction;
  progress.counter = 0;
  runner.save(w);
}

// Sets the next stage and checkpoints at its start.
void enter(Stage stage, PhaseRunner& runner, const World& w, ProcedureProgress& progress,
           bool reset_counter) {
  progress.stage = stage;
  if (reset_counter)
    progress.counter = 0;
  runner.save(w);
}

void run_lwd_stages(const ProcedureDef& def, PhaseRunner& runner, World& w,
                    ProcedureProgress& progress) {
  if (progress.stage == Stage::kCompaction) {
    detail::compact(def, runner, w, progress);
    detail::park(w, kCompactor);
    enter(Stage::kLidRemoval, runner, w, progress, true);
  }
  if (progress.stage == Stage::kLidRemoval) {
    detail::lwd_lid_removal(def, runner, w);
    enter(Stage::kPlatePlacement, runner, w, progress, false);
  }
  if (progress.stage == Stage::kPlatePlacement) {
    detail::lwd_plate_placement(def, runner, w);
    enter(Stage::kLoadCycles, runner, w, progress, true);
  }
  if (progress.stage == Stage::kLoadCycles) {
    detail::lwd_load_cycles(def, runner, w, progress);
    enter(Stage::kHold, runner, w, progress, false);
  }
}

void run_dcp_stages(const ProcedureDef& def, PhaseRunner& runner, World& w,
                    ProcedureProgress& progress) {
  if (progress.stage == Stage::kCompaction) {
    detail::compact(def, runner, w, progress);
    enter(Stage::kConePlacement, runner, w, progress, true);
  }
  if (progress.stage == Stage::kConePlacement) {
    detail::dcp_cone_placement(def, runner, w, progress);
    enter(Stage::kBlows, runner, w, progress, true);
  }
  if (progress.stage == Stage::kBlows) {
    detail::dcp_blows(def, runner, w, progress);
    enter(Stage::kHold, runner, w, progress, false);
  }
}

void lwd_results(const ProcedureDef& def, const ProcedureProgress& progress, TestResult& r) {
  for (std::size_t k = 0; k < progress.peak_deflections_m.size(); ++k) {
    r.peak_deflections_um.push_back(1e6 * progress.peak_deflections_m[k]);
    r.permanent_set_um.push_back(1e6 * progress.permanent_sets_m[k]);
  }
  r.deflection_um =
      1e6 * mean_of_measured_cycles(progress.peak_deflections_m, def.lwd.seating_cycles);
  r.modulus_MPa = lwd_modulus_MPa(def.lwd, r.deflection_um);
  for (double d : progress.loading_peak_deflections_m)
    r.loading_peak_deflections_um.push_back(1e6 * d);
  r.loading_deflection_um =
      1e6 * mean_of_measured_cycles(progress.loading_peak_deflections_m, def.lwd.seating_cycles);
  r.loading_modulus_MPa = lwd_modulus_MPa(def.lwd, r.loading_deflection_um);
  const auto last_cycle =
      std::find_if(r.phases.rbegin(), r.phases.rend(),
                   [](const PhaseRecord& p) { return p.kind != PhaseKind::kHold; });
  r.converged = last_cycle != r.phases.rend() && last_cycle->series != SeriesEnd::kNone;
}

void dcp_results(const ProcedureDef& def, const World& w, const ProcedureProgress& progress,
                 TestResult& r) {
  for (double p : progress.penetrations_m)
    r.penetrations_mm.push_back(1e3 * p);
  r.initial_penetration_mm = 1e3 * progress.initial_penetration_m;
  r.dpi_mm_per_blow = 1e3 * mean_of_last(progress.penetrations_m, progress.penetrations_m.size());
  r.boundary_affected =
      progress.lowest_tip_above_floor_m < def.dcp.boundary_diameters * 2.0 * w.model().max_radius_m;
}

TestResult result_of(const ProcedureDef& def, const World& w, const ProcedureProgress& progress) {
  TestResult r;
  r.kind = def.kind;
  r.preset = def.preset;
  r.particles = w.particle_count();
  r.dt_s = w.time_step_s();
  r.simulated_s = w.time_s();
  r.wall_s = progress.wall_s;
  r.phases = progress.phases;
  r.seed = def.specimen.seed;
  r.threads = def.laws.threads;
  r.state_hash = w.state_hash();
  r.engine_version = kVersion;
  r.specimen_from_cache = progress.specimen_from_cache;
  if (def.liquid_bridge)
    r.bridges = progress.bridges;
#ifndef WETBASE_DRY_ONLY
  if (const auto* e = std::get_if<ExponentialMoisture>(&w.model().scene.moisture))
    r.exponential_decay_length_m = e->bulk_radius_m;
#endif
  r.hold = summarize_hold(progress.history);
  r.compaction_solid_fractions = progress.compaction_solid_fractions;
  r.solid_fraction = progress.compacted_solid_fraction;
  r.fill_height_mm = 1e3 * progress.compacted_fill_height_m;
  r.gradation = mixture_gradation(def.specimen.mixture, def.specimen.fines_fraction,
                                  def.specimen.fines_passing_fraction);
  if (def.kind == TestKind::kLwd)
    lwd_results(def, progress, r);
  else
    dcp_results(def, w, progress, r);
  return r;
}

}  // namespace

std::optional<HoldSummary> summarize_hold(const std::vector<HistoryRow>& history) {
  std::vector<const HistoryRow*> rows;
  for (const HistoryRow& h : history) {
    if (h.phase_kind == PhaseKind::kHold)
      rows.push_back(&h);
  }
  if (rows.empty())
    return std::nullopt;
  HoldSummary s;
  s.rows = rows.size();
  s.start_s = rows.front()->time_s;
  s.end_s = rows.back()->time_s;
  s.kinetic_energy_start_J = rows.front()->kinetic_energy_J;
  const std::size_t quarter = std::max<std::size_t>(1, rows.size() / 4);
  double first = 0.0, last = 0.0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const HistoryRow& h = *rows[k];
    s.finite = s.finite && std::isfinite(h.kinetic_energy_J) && std::isfinite(h.mean_height_m) &&
               std::isfinite(h.mean_speed_m_per_s) && !std::isinf(h.instrument_z_m);
    s.kinetic_energy_max_J = std::max(s.kinetic_energy_max_J, h.kinetic_energy_J);
    s.largest_mean_speed_m_per_s = std::max(s.largest_mean_speed_m_per_s, h.mean_speed_m_per_s);
    if (k < quarter)
      first += h.kinetic_energy_J;
    if (k >= rows.size() - quarter)
      last += h.kinetic_energy_J;
  }
  s.kinetic_energy_first_quarter_J = first / static_cast<double>(quarter);
  s.kinetic_energy_last_quarter_J = last / static_cast<double>(quarter);
  s.mean_height_change_mm = 1e3 * (rows.back()->mean_height_m - rows.front()->mean_height_m);
  s.instrument_height_change_mm =
      1e3 * (rows.back()->instrument_z_m - rows.front()->instrument_z_m);
  return s;
}

TestResult run_procedure(const ProcedureDef& def, const RunControl& control,
                         const ProcedureProgress* resume) {
  validate_procedure(def);
  ProcedureProgress progress = resume ? *resume : ProcedureProgress{};
  PhaseRunner runner(def, control, progress);
  World w(detail::procedure_scene(def, false));
  runner.set_history_every(
      static_cast<std::uint64_t>(std::llround(def.history_interval_s / w.time_step_s())));
  const bool resume_drop = resume && progress.stage == Stage::kDrop;
  if (resume && (control.checkpoint_dir.empty() || progress.checkpoint == CheckpointSlot::kNone))
    throw std::invalid_argument("resume: no checkpoint recorded in the progress");
  if (resume && !resume_drop)
    resume_wet(def, control, w, progress);
  else
    start_wet(def, control, runner, w, progress, resume_drop);
  if (def.kind == TestKind::kLwd)
    run_lwd_stages(def, runner, w, progress);
  else
    run_dcp_stages(def, runner, w, progress);
  // A finished run (stage done) given a later hold_until_s continues into the hold as well.
  if (progress.stage == Stage::kHold || progress.stage == Stage::kDone) {
    detail::hold(def, runner, w, progress);
    progress.stage = Stage::kDone;
  }
  runner.add_leg_wall_time();
  runner.save(w);
  return result_of(def, w, progress);
}

double surcharge_mass_kg(const DcpDef& dcp, double cylinder_radius_m) {
  return dcp.surcharge_depth_m * dcp.surcharge_solid_fraction * dcp.surcharge_density_kg_per_m3 *
         std::numbers::pi * cylinder_radius_m * cylinder_radius_m;
}

double lwd_modulus_MPa(const LwdDef& lwd, double deflection_um) {
  const double sigma_MPa =
      lwd.pulse.peak_force_N / (std::numbers::pi * lwd.plate_radius_m * lwd.plate_radius_m) / 1e6;
  return 2.0 * lwd.plate_radius_m * sigma_MPa *
         (1.0 - lwd.soil_poisson_ratio * lwd.soil_poisson_ratio) * 1e6 * lwd.plate_rigidity_factor /
         deflection_um;
}

std::vector<LoadPoint> pulse_load(const TriangularPulse& p, double start_s) {
  return {
      {start_s, 0.0}, {start_s + p.rise_s, p.peak_force_N}, {start_s + p.rise_s + p.fall_s, 0.0}};
}

void validate_procedure(const ProcedureDef& def) {
  const SpecimenDef& s = def.specimen;
  require(s.particle_count >= 10 && s.particle_count <= 2000000, "particles", "in [10, 2000000]",
          s.particle_count);
  require(s.cylinder_radius_m > 0 && s.cylinder_radius_m <= 1.0, "cylinder_diameter_mm",
          "in (0, 2000]", 2e3 * s.cylinder_radius_m);
  require(s.start_solid_fraction > 0 && s.start_solid_fraction <= 0.5, "start_solid_fraction",
          "in (0, 0.5]", s.start_solid_fraction);
  require(s.fines_fraction >= 0 && s.fines_fraction < 1, "fines_fraction", "in [0, 1)",
          s.fines_fraction);
  require(s.drop_cap_s > 0 && s.drop_cap_s <= 100, "drop_cap_s", "in (0, 100]", s.drop_cap_s);
  if (const auto& lb = def.liquid_bridge) {
    // The report ran 5-14 %; beyond about 30 % the water no longer forms pendular bridges.
    require(lb->moisture_fraction > 0 && lb->moisture_fraction <= 0.3, "moisture_pct",
            "in (0, 30] % of the dry mass", 100.0 * lb->moisture_fraction);
    require(lb->surface_tension_N_per_m >= 0 && lb->surface_tension_N_per_m <= 1e4,
            "surface_tension_N_per_m", "in [0, 1e4] (gamma* = 7.56)", lb->surface_tension_N_per_m);
    require(lb->contact_angle_rad >= 0 && lb->contact_angle_rad <= 50 * std::numbers::pi / 180,
            "contact_angle_deg", "in [0, 50] (the closed forms the law is checked against)",
            lb->contact_angle_rad * 180 / std::numbers::pi);
  }
  const CompactionDef& c = def.compaction;
  require(c.mass_kg > 0 && std::isfinite(c.mass_kg), "compaction.mass_kg", "> 0", c.mass_kg);
  require(c.lift_height_m >= 0 && c.lift_height_m <= 1, "compaction.lift_height_mm", "in [0, 1000]",
          1e3 * c.lift_height_m);
  require(c.max_impacts >= 1 && c.max_impacts <= 100, "compaction.impacts", "in [1, 100]",
          c.max_impacts);
  require(c.impact_cap_s > 0 && c.impact_cap_s <= 100, "compaction.impact_s", "in (0, 100]",
          c.impact_cap_s);
  require(def.laws.particle_friction >= 0 && def.laws.particle_friction <= 2, "friction",
          "in [0, 2]", def.laws.particle_friction);
  require(def.laws.threads >= 1 && def.laws.threads <= 256, "threads", "in [1, 256]",
          def.laws.threads);
  require(def.laws.materials.size() >= 2, "materials",
          "at least 2 (0: particles, 1: steel of the container and instruments)",
          static_cast<double>(def.laws.materials.size()));
  require(def.history_interval_s > 0, "history_interval_s", "> 0", def.history_interval_s);
  require(def.hold_until_s >= 0 && def.hold_until_s <= 100, "hold_until_s", "in [0, 100] s",
          def.hold_until_s);
  if (def.kind == TestKind::kLwd) {
    const LwdDef& l = def.lwd;
    require(l.plate_radius_m > 0 && l.plate_radius_m < s.cylinder_radius_m, "plate_diameter_mm",
            "in (0, cylinder diameter)", 2e3 * l.plate_radius_m);
    require(l.plate_mass_kg > 0, "plate_mass_kg", "> 0", l.plate_mass_kg);
    require(l.pulse.peak_force_N > 0 && l.pulse.rise_s > 0 && l.pulse.fall_s > 0,
            "lwd.peak_force_kN", "> 0 with rise and fall > 0", l.pulse.peak_force_N / 1e3);
    require(l.seating_cycles >= 0 && l.seating_cycles <= 20, "lwd.seating_cycles", "in [0, 20]",
            l.seating_cycles);
    require(l.min_measured_cycles >= 1 && l.min_measured_cycles <= l.max_measured_cycles,
            "lwd.min_measured_cycles", "in [1, max_measured_cycles]", l.min_measured_cycles);
    require(l.max_measured_cycles <= 100, "lwd.max_measured_cycles", "<= 100",
            l.max_measured_cycles);
  } else {
    const DcpDef& d = def.dcp;
    require(d.cone_mass_kg > 0, "cone_mass_kg", "> 0", d.cone_mass_kg);
    require(d.blows >= 1 && d.blows <= 100, "dcp.blows", "in [1, 100]", d.blows);
    require(d.pulse.peak_force_N > 0 && d.pulse.rise_s > 0 && d.pulse.fall_s > 0,
            "dcp.peak_force_kN", "> 0 with rise and fall > 0", d.pulse.peak_force_N / 1e3);
    require(d.surcharge_depth_m >= 0, "surcharge_depth_mm", ">= 0", 1e3 * d.surcharge_depth_m);
  }
}

}  // namespace wetbase::sim
