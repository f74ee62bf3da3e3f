// `wetbase lwd` and `wetbase dcp`: the virtual field tests as commands.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <map>
#include <memory>
#include <numbers>

#include "service/commands.hpp"
#include "service/scene_json.hpp"
#include "service/summary.hpp"
#include "sim_core/virtual_tests/named_scenes.hpp"
#include "sim_core/virtual_tests/procedures.hpp"
#include "sim_core/virtual_tests/run_directory.hpp"

namespace wetbase::service {

namespace {

using nlohmann::json;

std::atomic<bool> g_stop{false};

// With --out, a checkpoint within a phase every 10 minutes of wall time (besides those at the
// phase ends and on Ctrl-C).
constexpr double kCheckpointEveryWallS = 600.0;

extern "C" void on_interrupt(int) {
  g_stop.store(true);
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the process at once
}

json phases_json(const std::vector<sim::PhaseRecord>& phases) {
  json out = json::array();
  for (const sim::PhaseRecord& p : phases) {
    out.push_back({{"name", p.name},
                   {"ended", sim::ended_text(p.ended, p.series)},
                   {"start_s", p.start_s},
                   {"simulated_s", p.simulated_s},
                   {"wall_s", p.wall_s}});
  }
  return out;
}

// The moisture inputs as given and the model parameters derived from them (issue [moisture]:
// gamma, V_br, S_cr, N_b for Model I; the suction and F_max for the suction laws; mu).
json moisture_echo(const sim::TestResult& r, const sim::ProcedureDef& def) {
  const char* model = sim::moisture_model_name(def.moisture_model);
  json inputs =
      def.moisture_inputs.empty() ? json{{"law", model}} : json::parse(def.moisture_inputs);
  json derived = json::object();
  if (!def.moisture_inputs.empty())
    derived = parse_moisture_input(inputs, def.kind).derived;
  derived["friction"] = def.laws.particle_friction;
#ifndef WETBASE_DRY_ONLY
  if (const auto* su = std::get_if<sim::SuctionMoisture>(&def.laws.moisture)) {
    // F_max = tau pi R0^2 (eq 19) for a pair of the mixture's volume-weighted mean radius.
    double mean_radius = 0.0;
    for (const sim::SizeClass& k : def.specimen.mixture)
      mean_radius += k.volume_fraction * k.mean_radius_m;
    derived["suction_kPa"] = su->suction_Pa / 1e3;
    derived["max_force_N_at_mean_radius"] =
        su->suction_Pa * std::numbers::pi * mean_radius * mean_radius;
  }
#endif
  if (r.exponential_decay_length_m)
    derived["decay_length_mm"] = 1e3 * *r.exponential_decay_length_m;
  if (r.bridges) {
    derived["water_volume_cm3"] = 1e6 * r.bridges->water_volume_m3;
    derived["bridge_volume_mm3"] = 1e9 * r.bridges->bridge_volume_m3;
    derived["critical_half_separation_mm"] = 1e3 * r.bridges->critical_half_separation_m;
    derived["bridges"] = r.bridges->bridges;
    derived["distribution_iterations"] = r.bridges->iterations;
  }
  return {{"model", model}, {"inputs", inputs}, {"derived", derived}};
}

json preset_figures_json(const sim::PresetFigures& f) {
  return {{"quantity", f.quantity},
          {"mean", number_or_null(f.mean)},
          {"seed_sd_percent", number_or_null(f.seed_sd_percent)},
          {"seeds", f.seeds},
          {"step_error_percent", number_or_null(f.step_error_percent)},
          {"step_error_standard_errors", number_or_null(f.step_error_standard_errors)},
          {"settle_error_percent", number_or_null(f.settle_error_percent)},
          {"settle_error_standard_errors", number_or_null(f.settle_error_standard_errors)},
          {"wall_s_min", number_or_null(f.wall_s_min)},
          {"wall_s_max", number_or_null(f.wall_s_max)},
          {"measured_for", "dry, friction 0.4, 1 thread"},
          {"source", f.source}};
}

// One line a reader of a plain result sees under it: how far one run of the preset can be
// trusted (docs/accuracy.md).
std::string preset_figures_line(const sim::PresetFigures& f, sim::TestKind kind,
                                sim::Preset preset_id) {
  const std::string preset = sim::preset_name(preset_id);
  char line[400];
  if (std::isnan(f.seed_sd_percent)) {
    if (f.seeds > 0)
      std::snprintf(line, sizeof line, "  preset %s: %d seed measured (%s %.4g in %.0f s); %s\n",
                    preset.c_str(), f.seeds, f.quantity.c_str(), f.mean, f.wall_s_min,
                    f.source.c_str());
    else
      std::snprintf(line, sizeof line, "  preset %s: error and seed spread %s\n", preset.c_str(),
                    f.source.c_str());
    return line;
  }
  std::string text =
      "  preset " + preset + ": one run's " + (kind == sim::TestKind::kLwd ? "Delta" : "DPI");
  std::snprintf(line, sizeof line, " varies by %.1f %% between seeds (sd over %d seeds); ",
                f.seed_sd_percent, f.seeds);
  text += line;
  if (std::isnan(f.step_error_percent)) {
    text += "step and settle errors of the whole protocol not measured at this size";
  } else {
    std::snprintf(line, sizeof line,
                  "step %+.1f %% and settle tolerance %+.1f %% (%.1f and %.1f standard errors, "
                  "dry)",
                  f.step_error_percent, f.settle_error_percent, f.step_error_standard_errors,
                  f.settle_error_standard_errors);
    text += line;
  }
  return text + "; average seeds before reading smaller differences (docs/accuracy.md)\n";
}

// The preset's measured figures, when they describe this definition.
std::optional<sim::PresetFigures> applicable_preset_figures(const sim::ProcedureDef& def) {
  auto figures = sim::preset_figures(def.kind, def.preset);
  if (figures && !is_unmodified_preset(def))
    figures.reset();
  return figures;
}

json test_result_json(const sim::TestResult& r, const sim::ProcedureDef& def,
                      const std::optional<sim::PresetFigures>& figures) {
  json out;
  out["test"] = sim::test_name(r.kind);
  out["preset"] = sim::preset_name(r.preset);
  if (r.kind == sim::TestKind::kLwd) {
    out["deflection_um"] = r.deflection_um;
    out["modulus_MPa"] = r.modulus_MPa;
    out["peak_deflections_um"] = r.peak_deflections_um;
    out["loading_peak_deflections_um"] = numbers_or_null(r.loading_peak_deflections_um);
    out["loading_deflection_um"] = number_or_null(r.loading_deflection_um);
    out["loading_modulus_MPa"] = number_or_null(r.loading_modulus_MPa);
    out["permanent_set_um"] = r.permanent_set_um;
    out["seating_cycles"] = def.lwd.seating_cycles;
    out["converged"] = r.converged;
    out["plate_diameter_mm"] = 2e3 * def.lwd.plate_radius_m;
    out["peak_stress_MPa"] = def.lwd.pulse.peak_force_N /
                             (std::numbers::pi * def.lwd.plate_radius_m * def.lwd.plate_radius_m) /
                             1e6;
  } else {
    out["dpi_mm_per_blow"] = r.dpi_mm_per_blow;
    out["penetrations_mm"] = r.penetrations_mm;
    out["initial_penetration_mm"] = r.initial_penetration_mm;
    out["boundary_affected"] = r.boundary_affected;
    out["surcharge_kg"] = sim::surcharge_mass_kg(def.dcp, def.specimen.cylinder_radius_m);
  }
  out["solid_fraction"] = r.solid_fraction;
  out["fill_height_mm"] = r.fill_height_mm;
  out["compaction_solid_fractions"] = r.compaction_solid_fractions;
  out["moisture_model"] = sim::moisture_model_name(def.moisture_model);
  double suction_kPa = 0.0;
#ifndef WETBASE_DRY_ONLY
  if (const auto* s = std::get_if<sim::SuctionMoisture>(&def.laws.moisture))
    suction_kPa = s->suction_Pa / 1e3;
#endif
  out["suction_kPa"] = suction_kPa;
  out["friction"] = def.laws.particle_friction;
  out["moisture"] = moisture_echo(r, def);
  out["mixture"] = def.specimen.mixture_name;
  out["cylinder_diameter_mm"] = 2e3 * def.specimen.cylinder_radius_m;
  out["fines_fraction"] = def.specimen.fines_fraction;
  const calib::GradingNumbers grading = mixture_grading_numbers(r.gradation);
  out["coarse_grading_number"] = grading.coarse;
  out["grading_number"] = number_or_null(grading.grading_number);
  out["particles"] = r.particles;
  out["dt_s"] = r.dt_s;
  out["simulated_s"] = r.simulated_s;
  out["wall_s"] = r.wall_s;
  out["phases"] = phases_json(r.phases);
  if (r.hold) {
    const sim::HoldSummary& h = *r.hold;
    out["hold"] = {{"start_s", h.start_s},
                   {"end_s", h.end_s},
                   {"rows", h.rows},
                   {"finite", h.finite},
                   {"kinetic_energy_start_J", h.kinetic_energy_start_J},
                   {"kinetic_energy_max_J", h.kinetic_energy_max_J},
                   {"kinetic_energy_first_quarter_J", h.kinetic_energy_first_quarter_J},
                   {"kinetic_energy_last_quarter_J", h.kinetic_energy_last_quarter_J},
                   {"mean_height_change_mm", h.mean_height_change_mm},
                   {"instrument_height_change_mm", number_or_null(h.instrument_height_change_mm)},
                   {"largest_mean_speed_m_per_s", h.largest_mean_speed_m_per_s}};
  }
  if (figures)
    out["preset_figures"] = preset_figures_json(*figures);
  out["seed"] = r.seed;
  out["threads"] = r.threads;
  out["state_hash"] = hex64(r.state_hash);
  out["engine_version"] = r.engine_version;
  out["specimen_from_cache"] = r.specimen_from_cache;
  return out;
}

// Command-line options of the moisture models and the fields of the scene format's "moisture"
// object they set (docs/moisture.md).
constexpr std::pair<const char*, const char*> kMoistureOptions[] = {
    {"--suction-kPa", "suction_kPa"},
    {"--exp-force-N", "max_force_N"},
    {"--exp-decay-mm", "bulk_radius_m"},
    {"--exp-cutoff-mm", "critical_half_separation_m"},
    {"--moisture-pct", "moisture_pct"},
    {"--surface-tension-factor", "surface_tension_factor"},
    {"--surface-tension-N-per-m", "surface_tension_N_per_m"},
    {"--prototype-diameter-mm", "prototype_diameter_mm"},
    {"--contact-angle-deg", "contact_angle_deg"},
    {"--moisture-vol-pct", "moisture_vol_pct"},
    {"--silt-pct", "silt_pct"},
    {"--clay-pct", "clay_pct"},
    {"--bulk-density", "bulk_density_g_per_cm3"},
    {"--grading-number", "grading_number"},
};

std::string usage(const char* name) {
  return std::string("usage: wetbase ") + name +
         " [--preset quick|standard|report] [--scene FILE]\n"
         "         [--moisture-model none|suction|exponential|liquid-bridge|composition|hybrid]\n"
         "         [--suction-kPa T] [--exp-force-N F --exp-cutoff-mm S [--exp-decay-mm R]]\n"
         "                              (exponential; R default: volume-averaged radius)\n"
         "         [--moisture-pct W] [--surface-tension-factor G | --surface-tension-N-per-m G |\n"
         "          --prototype-diameter-mm D] [--contact-angle-deg A]      (liquid-bridge)\n"
         "         [--moisture-vol-pct W --silt-pct S] [--clay-pct C] [--bulk-density RHO]\n"
         "         [--include-suspect-rows]                                 (composition)\n"
         "         [--suction-kPa T | --moisture-pct W] [--grading-number GN]  (hybrid)\n"
         "         [--friction MU] [--seed N] [--threads T (default 1)] [--out DIR] [--vtk N] "
         "[--resume DIR]\n"
         "         [--cache-dir DIR] [--stop-at-step N] [--hold-until SECONDS] [--json]\n";
}

// The command's options as given (text; parsed where they are used).
struct TestOptions {
  bool json_out = false;
  std::string preset = "quick", scene_file, model, friction, seed, threads, out_dir, vtk,
              resume_dir, cache_dir = sim::default_cache_dir(), stop, hold;
  std::map<std::string, std::string> moisture;  // by field of the moisture object
  bool include_suspect = false;
};

// A bad option or input: reported with the field it concerns and the usage (exit code 2).
struct OptionError {
  std::string field, message;
};

OptionError from_input_error(const InputError& e) {
  return {e.field(), e.what() + e.field().size() + 2};
}

// Throws std::invalid_argument for a missing value or an unknown option.
void read_options(Args& args, TestOptions& o) {
  o.json_out = args.flag("--json");
  args.value("--preset", o.preset);
  args.value("--scene", o.scene_file);
  args.value("--moisture-model", o.model);
  for (const auto& [option, key] : kMoistureOptions)
    args.value(option, o.moisture[key]);
  o.include_suspect = args.flag("--include-suspect-rows");
  args.value("--friction", o.friction);
  args.value("--seed", o.seed);
  args.value("--threads", o.threads);
  args.value("--out", o.out_dir);
  args.value("--vtk", o.vtk);
  args.value("--resume", o.resume_dir);
  args.value("--cache-dir", o.cache_dir);
  args.value("--stop-at-step", o.stop);
  args.value("--hold-until", o.hold);
  if (!args.positional().empty())
    throw std::invalid_argument("unexpected argument");
}

// --resume DIR: the saved definition is the run's; options that would change it are refused.
// Output settings carry over unless given again.
sim::ProcedureDef resumed_definition(sim::TestKind kind, TestOptions& o, sim::SavedRun& saved) {
  bool moisture_option = o.include_suspect;
  for (const auto& [option, key] : kMoistureOptions)
    moisture_option = moisture_option || !o.moisture[key].empty();
  if (!o.scene_file.empty() || !o.model.empty() || moisture_option || !o.friction.empty() ||
      !o.seed.empty()) {
    throw OptionError{"--resume",
                      "continues the saved definition; drop the options "
                      "that change it (--scene, --moisture-model, ...)"};
  }
  o.out_dir = o.resume_dir;
  sim::ProcedureDef def = parse_procedure_spec_text(
      read_input_file(o.resume_dir + "/" + sim::kProcedureFile), kind, o.preset);
  saved = sim::parse_saved_run(read_input_file(o.resume_dir + "/" + sim::kProgressFile), kind);
  if (o.vtk.empty() && saved.vtk_every_steps > 0)
    o.vtk = std::to_string(saved.vtk_every_steps);
  return def;
}

// The moisture options as the scene format's "moisture" object, parsed by the same code (the
// exponential law's options are in mm, the format's fields in m).
json moisture_document(const TestOptions& o) {
  json doc = {{"law", o.model}};
  for (const auto& [option, key] : kMoistureOptions) {
    const std::string& text = o.moisture.at(key);
    if (text.empty())
      continue;
    if (o.model.empty())
      throw OptionError{option, "needs --moisture-model"};
    doc[key] = parse_number(option, text);
  }
  if (o.include_suspect) {
    if (o.model.empty())
      throw OptionError{"--include-suspect-rows", "needs --moisture-model composition"};
    doc["include_suspect_rows"] = true;
  }
  for (const char* key : {"bulk_radius_m", "critical_half_separation_m"}) {
    if (doc.contains(key))
      doc[key] = 1e-3 * doc[key].get<double>();
  }
  return doc;
}

// --moisture-model and its options replace the definition's moisture; errors name the option.
void apply_moisture_options(sim::TestKind kind, const TestOptions& o, sim::ProcedureDef& def) {
  const json doc = moisture_document(o);
  if (o.model.empty())
    return;
  MoistureInput in;
  try {
    in = parse_moisture_input(doc, kind);
  } catch (const InputError& e) {
    OptionError error = from_input_error(e);
    for (const auto& [option, key] : kMoistureOptions) {
      if (e.field() == std::string("moisture.") + key)
        error.field = option;
    }
    if (e.field() == "moisture.law")
      error.field = "--moisture-model";
    throw error;
  }
  def.laws.moisture = in.law;
  def.liquid_bridge = in.bridge;
  def.moisture_model = in.model;
  def.moisture_inputs = doc.dump();
  def.friction_from_moisture = in.friction.has_value();
  if (in.friction) {
    if (!o.friction.empty())
      throw OptionError{"--friction", "conflicts with --grading-number (which sets it)"};
    def.laws.particle_friction = *in.friction;
  }
}

// Friction, seed, threads and hold.
void apply_run_options(const TestOptions& o, bool resuming, sim::ProcedureDef& def) {
  if (!o.friction.empty() && def.friction_from_moisture)
    throw OptionError{"--friction", "conflicts with the scene's moisture.grading_number"};
  if (!o.friction.empty())
    def.laws.particle_friction = parse_number("--friction", o.friction, 0.0, 2.0);
  if (!o.seed.empty())
    def.specimen.seed =
        static_cast<std::uint64_t>(parse_count("--seed", o.seed, 0, 9007199254740991LL));
  if (!o.threads.empty())
    def.laws.threads = static_cast<int>(parse_count("--threads", o.threads, 1, 256));
  else if (!resuming && o.scene_file.empty())
    // One thread by default: the presets have a few hundred particles, where the second
    // thread's barriers cost more than it computes (quick LWD, seed 1: 34 s on 1 thread,
    // 57 s on 2, same state hash; docs/virtual-tests.md). Sweeps run points side by side.
    def.laws.threads = 1;
  // The hold only extends the run's end, so a resumed (even a finished) run may be given one.
  if (!o.hold.empty())
    def.hold_until_s = parse_number("--hold-until", o.hold, 0.0, 100.0);
}

// Options -> the definition to run (and, with --resume, the progress to continue).
sim::ProcedureDef definition_from_options(sim::TestKind kind, TestOptions& o, sim::SavedRun& saved,
                                          std::uint64_t& vtk_every) {
  const bool resuming = !o.resume_dir.empty();
  check_preset_option(o.preset);
  sim::ProcedureDef def =
      resuming ? resumed_definition(kind, o, saved)
      : !o.scene_file.empty()
          ? parse_procedure_spec_text(read_input_file(o.scene_file), kind, o.preset)
          : sim::procedure_preset(kind, o.preset);
  apply_moisture_options(kind, o, def);
  apply_run_options(o, resuming, def);
  if (!o.vtk.empty()) {
    vtk_every = static_cast<std::uint64_t>(parse_count("--vtk", o.vtk, 1, 1000000000));
    if (o.out_dir.empty())
      throw OptionError{"--vtk", "needs --out DIR"};
  }
  sim::validate_procedure(def);
  return def;
}

// The same, with every failure as an OptionError.
sim::ProcedureDef checked_definition(sim::TestKind kind, TestOptions& o, sim::SavedRun& saved,
                                     std::uint64_t& vtk_every) {
  try {
    return definition_from_options(kind, o, saved, vtk_every);
  } catch (const OptionError&) {
    throw;
  } catch (const InputError& e) {
    throw from_input_error(e);
  } catch (const sim::SceneError& e) {
    throw OptionError{e.field(), e.what() + e.field().size() + 2};
  } catch (const std::invalid_argument& e) {
    throw OptionError{"(definition)", e.what()};
  } catch (const std::exception& e) {
    throw OptionError{"--resume", e.what()};
  }
}

// Progress lines on stderr (overwritten on a terminal, every 10 s otherwise) and phase ends.
void attach_terminal(sim::RunControl& control) {
  const bool tty = isatty(STDERR_FILENO) != 0;
  auto last_plain =
      std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
  control.on_progress = [tty, last_plain](const sim::ProgressInfo& p) {
    const double remaining_sim = std::max(0.0, p.phase_cap_s - p.phase_elapsed_s);
    char line[200];
    std::snprintf(line, sizeof line,
                  "%-26s %7.3f / %.3f s simulated (t = %.3f s), %8.0f steps/s, ETA <= %.0f s",
                  p.phase.c_str(), p.phase_elapsed_s, p.phase_cap_s, p.time_s, p.steps_per_s,
                  p.steps_per_s > 0 ? remaining_sim / p.time_step_s / p.steps_per_s : 0.0);
    if (tty) {
      std::fprintf(stderr, "\r%s\033[K", line);
    } else if (std::chrono::steady_clock::now() - *last_plain > std::chrono::seconds(10)) {
      std::fprintf(stderr, "%s\n", line);
      *last_plain = std::chrono::steady_clock::now();
    }
  };
  control.on_log = [tty](const std::string& line) {
    std::fprintf(stderr, tty ? "\r%s\033[K\n" : "%s\n", line.c_str());
  };
}

sim::RunControl run_control(const TestOptions& o, const sim::ProcedureDef& def,
                            std::uint64_t vtk_every) {
  sim::RunControl control;
  control.cache_dir = o.cache_dir;
  control.stop_requested = &g_stop;
  try {
    if (!o.stop.empty())
      control.stop_at_step =
          static_cast<std::uint64_t>(parse_count("--stop-at-step", o.stop, 1, 1LL << 53));
  } catch (const InputError& e) {
    throw from_input_error(e);
  }
  attach_terminal(control);
  if (o.out_dir.empty())
    return control;
  try {
    // Runs of hours would otherwise lose a whole phase (the report's drop: 40 min) when killed
    // without warning; a checkpoint of the report bed takes well under a second.
    sim::attach_run_directory(control, o.out_dir, def.kind, vtk_every, kCheckpointEveryWallS);
    if (o.resume_dir.empty() || !o.hold.empty())
      sim::write_atomically(o.out_dir + "/" + sim::kProcedureFile,
                            procedure_to_json(def).dump(2) + "\n");
  } catch (const std::exception& e) {
    throw OptionError{"--out", e.what()};
  }
  return control;
}

void print_plain_result(const sim::TestResult& result, const sim::ProcedureDef& def,
                        const std::optional<sim::PresetFigures>& figures) {
  const char* preset = sim::preset_name(def.preset);
  if (def.kind == sim::TestKind::kLwd) {
    std::printf("LWD (%s): deflection %.1f um, E_LWD %.1f MPa%s\n", preset, result.deflection_um,
                result.modulus_MPa,
                result.converged ? "" : " (peak deflection not converged by the cap)");
    std::printf("  peak deflections (um):");
    for (double d : result.peak_deflections_um)
      std::printf(" %.1f", d);
  } else {
    std::printf("DCP (%s): DPI %.2f mm/blow%s\n", preset, result.dpi_mm_per_blow,
                result.boundary_affected ? " (boundary affected: tip near the floor)" : "");
    std::printf("  initial penetration %.2f mm; per blow (mm):", result.initial_penetration_mm);
    for (double d : result.penetrations_mm)
      std::printf(" %.2f", d);
  }
  std::printf("\n  after compaction: fill height %.1f mm, solid fraction %.3f\n",
              result.fill_height_mm, result.solid_fraction);
  if (figures)
    std::printf("%s", preset_figures_line(*figures, def.kind, def.preset).c_str());
  std::printf("  %zu particles, dt %.3g s, %.3f s simulated in %.1f s wall, state hash %s\n",
              result.particles, result.dt_s, result.simulated_s, result.wall_s,
              hex64(result.state_hash).c_str());
}

// Runs the test and prints (and with --out writes) the result; the exit code.
int run_and_report(const char* name, const TestOptions& o, const sim::ProcedureDef& def,
                   const sim::RunControl& control, const sim::ProcedureProgress* resumed) {
  try {
    // Read before the run, so that missing result files fail at once.
    const std::optional<sim::PresetFigures> figures = applicable_preset_figures(def);
    const sim::TestResult result = sim::run_procedure(def, control, resumed);
    std::signal(SIGINT, SIG_DFL);
    const json out = test_result_json(result, def, figures);
    if (!o.out_dir.empty())
      sim::write_atomically(o.out_dir + "/" + sim::kResultFile, out.dump(2) + "\n");
    if (o.json_out)
      std::printf("%s\n", out.dump().c_str());
    else
      print_plain_result(result, def, figures);
    return 0;
  } catch (const sim::Interrupted& e) {
    std::fprintf(
        stderr, "\nwetbase %s: %s%s\n", name, e.what(),
        o.out_dir.empty()
            ? " (no --out DIR: nothing was saved)"
            : ("; continue with: wetbase " + std::string(name) + " --resume " + o.out_dir).c_str());
    return 130;
  } catch (const sim::SceneError& e) {
    throw OptionError{e.field(), e.what() + e.field().size() + 2};
  } catch (const sim::SimulationError& e) {
    if (o.json_out)
      std::printf("%s\n", json{{"error", {{"message", e.what()}}}}.dump().c_str());
    std::fprintf(stderr, "wetbase %s: simulation stopped: %s\n", name, e.what());
    return 1;
  } catch (const std::exception& e) {
    if (o.json_out)
      std::printf("%s\n", json{{"error", {{"message", e.what()}}}}.dump().c_str());
    std::fprintf(stderr, "wetbase %s: %s\n", name, e.what());
    return 1;
  }
}

int test_command(sim::TestKind kind, const std::vector<std::string>& raw) {
  const char* name = sim::test_name(kind);
  Args args(raw);
  TestOptions o;
  try {
    try {
      read_options(args, o);
    } catch (const std::invalid_argument& e) {
      throw OptionError{"(arguments)", e.what()};
    }
    sim::SavedRun saved;
    std::uint64_t vtk_every = 0;
    const sim::ProcedureDef def = checked_definition(kind, o, saved, vtk_every);
    const sim::RunControl control = run_control(o, def, vtk_every);
    std::signal(SIGINT, on_interrupt);
    const bool resuming = !o.resume_dir.empty();
    std::fprintf(stderr, "wetbase %s: preset %s, %u particles (%s) in a %.0f mm cylinder, %s%s\n",
                 name, sim::preset_name(def.preset), def.specimen.particle_count,
                 def.specimen.mixture_name.c_str(), 2e3 * def.specimen.cylinder_radius_m,
                 sim::moisture_model_name(def.moisture_model), resuming ? ", resuming" : "");
    return run_and_report(name, o, def, control, resuming ? &saved.progress : nullptr);
  } catch (const OptionError& e) {
    if (o.json_out) {
      std::printf("%s\n",
                  json{{"error", {{"field", e.field}, {"message", e.message}}}}.dump().c_str());
    }
    std::fprintf(stderr, "wetbase %s: %s: %s\n%s", name, e.field.c_str(), e.message.c_str(),
                 usage(name).c_str());
    return 2;
  }
}

}  // namespace

int lwd_command(const std::vector<std::string>& args) {
  return test_command(sim::TestKind::kLwd, args);
}
int dcp_command(const std::vector<std::string>& args) {
  return test_command(sim::TestKind::kDcp, args);
}

}  // namespace wetbase::service
