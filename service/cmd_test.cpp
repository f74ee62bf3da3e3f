// `wetbase lwd` and `wetbase dcp`: the virtual field tests as commands.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "service/commands.hpp"
#include "service/scene_json.hpp"
#include "service/summary.hpp"
#include "sim_core/virtual_tests/named_scenes.hpp"
#include "sim_core/virtual_tests/procedures.hpp"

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
                   {"ended", p.ended},
                   {"start_s", p.start_s},
                   {"simulated_s", p.simulated_s},
                   {"wall_s", p.wall_s}});
  }
  return out;
}

// The moisture inputs as given and the model parameters derived from them (issue [moisture]:
// gamma, V_br, S_cr, N_b for Model I; the suction and F_max for the suction laws; mu).
json moisture_echo(const sim::TestResult& r, const sim::ProcedureDef& def) {
  json inputs = def.moisture_inputs.empty() ? json{{"law", def.moisture_model}}
                                            : json::parse(def.moisture_inputs);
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
  return {{"model", def.moisture_model}, {"inputs", inputs}, {"derived", derived}};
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
std::string preset_figures_line(const sim::PresetFigures& f, const std::string& preset) {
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
      "  preset " + preset + ": one run's " + (f.quantity == "deflection_um" ? "Delta" : "DPI");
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
  out["test"] = r.kind == sim::TestKind::kLwd ? "lwd" : "dcp";
  out["preset"] = r.preset;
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
  out["moisture_model"] = def.moisture_model;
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
  out["coarse_grading_number"] = r.gradation.coarse_grading_number;
  out["grading_number"] = number_or_null(r.gradation.grading_number);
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

// Progress file (out/progress.json): everything a resumed run needs besides state-?.ckpt.
json progress_json(const sim::ProcedureProgress& p) {
  json rows = json::array();
  for (const sim::HistoryRow& h : p.history) {
    rows.push_back({h.time_s, h.mean_height_m, h.mean_speed_m_per_s,
                    number_or_null(h.solid_fraction), number_or_null(h.compactor_z_m),
                    h.compactor_velocity_m_per_s, number_or_null(h.instrument_z_m),
                    h.instrument_velocity_m_per_s, h.load_N, h.phase,
                    number_or_null(h.kinetic_energy_J)});
  }
  json frames = json::array();
  for (const sim::VtkFrame& f : p.vtk_frames)
    frames.push_back({f.time_s, f.file});
  const sim::SettleMonitor::Memory& m = p.phase.monitor;
  return {{"format", 1},
          {"stage", p.stage},
          {"counter", p.counter},
          {"phase",
           {{"active", p.phase.active},
            {"name", p.phase.name},
            {"start_s", p.phase.start_s},
            {"wall_s", p.phase.wall_s},
            {"reference_z_m", p.phase.reference_z_m},
            {"lowest_z_m", p.phase.lowest_z_m},
            {"lowest_in_loading_z_m", number_or_null(p.phase.lowest_in_loading_z_m)},
            {"monitor",
             {{"settled", m.settled},
              {"started", m.started},
              {"has_previous", m.has_previous},
              {"window_start", m.window_start},
              {"next_subsample", m.next_subsample},
              {"count", m.count},
              {"sums", {m.sum_height, m.sum_speed, m.sum_body_z}},
              {"previous", {m.previous_height, m.previous_speed, m.previous_body_z}},
              {"rates", {m.height_rate, m.speed_rate, m.body_rate}},
              {"mean_speed", m.mean_speed}}}}},
          {"phases", phases_json(p.phases)},
          {"compaction_solid_fractions", p.compaction_solid_fractions},
          {"compacted_fill_height_m", p.compacted_fill_height_m},
          {"compacted_solid_fraction", p.compacted_solid_fraction},
          {"peak_deflections_m", p.peak_deflections_m},
          {"loading_peak_deflections_m", numbers_or_null(p.loading_peak_deflections_m)},
          {"permanent_sets_m", p.permanent_sets_m},
          {"initial_penetration_m", p.initial_penetration_m},
          {"penetrations_m", p.penetrations_m},
          {"lowest_tip_above_floor_m", p.lowest_tip_above_floor_m},
          {"history", rows},
          {"vtk_frames", frames},
          {"specimen_from_cache", p.specimen_from_cache},
          {"bridges",
           {{"water_volume_m3", p.bridges.water_volume_m3},
            {"bridge_volume_m3", p.bridges.bridge_volume_m3},
            {"critical_half_separation_m", p.bridges.critical_half_separation_m},
            {"bridges", p.bridges.bridges},
            {"iterations", p.bridges.iterations}}},
          {"specimen_checkpoint", p.specimen_checkpoint},
          {"checkpoint_file", p.checkpoint_file},
          {"wall_s", p.wall_s}};
}

double num(const json& v) {
  return v.is_null() ? NAN : v.get<double>();
}

sim::ProcedureProgress progress_from_json(const json& j) {
  if (j.value("format", 0) != 1)
    throw std::runtime_error("progress.json: unknown format");
  sim::ProcedureProgress p;
  p.stage = j.at("stage").get<int>();
  p.counter = j.at("counter").get<int>();
  const json& ph = j.at("phase");
  p.phase.active = ph.at("active").get<bool>();
  p.phase.name = ph.at("name").get<std::string>();
  p.phase.start_s = ph.at("start_s").get<double>();
  p.phase.wall_s = ph.at("wall_s").get<double>();
  p.phase.reference_z_m = ph.at("reference_z_m").get<double>();
  p.phase.lowest_z_m = ph.at("lowest_z_m").get<double>();
  // Runs saved before the loading window existed: NaN, so their cycle reads as not measured.
  // NaN (saved as null) when the phase was itself resumed from such a run.
  p.phase.lowest_in_loading_z_m =
      ph.contains("lowest_in_loading_z_m") ? num(ph.at("lowest_in_loading_z_m")) : NAN;
  const json& m = ph.at("monitor");
  sim::SettleMonitor::Memory& mm = p.phase.monitor;
  mm.settled = m.at("settled").get<bool>();
  mm.started = m.at("started").get<bool>();
  mm.has_previous = m.at("has_previous").get<bool>();
  mm.window_start = m.at("window_start").get<double>();
  mm.next_subsample = m.at("next_subsample").get<double>();
  mm.count = m.at("count").get<int>();
  mm.sum_height = m.at("sums").at(0).get<double>();
  mm.sum_speed = m.at("sums").at(1).get<double>();
  mm.sum_body_z = m.at("sums").at(2).get<double>();
  mm.previous_height = m.at("previous").at(0).get<double>();
  mm.previous_speed = m.at("previous").at(1).get<double>();
  mm.previous_body_z = m.at("previous").at(2).get<double>();
  mm.height_rate = m.at("rates").at(0).get<double>();
  mm.speed_rate = m.at("rates").at(1).get<double>();
  mm.body_rate = m.at("rates").at(2).get<double>();
  mm.mean_speed = m.at("mean_speed").get<double>();
  for (const json& r : j.at("phases")) {
    p.phases.push_back({r.at("name").get<std::string>(), r.at("ended").get<std::string>(),
                        r.at("start_s").get<double>(), r.at("simulated_s").get<double>(),
                        r.at("wall_s").get<double>()});
  }
  p.compaction_solid_fractions = j.at("compaction_solid_fractions").get<std::vector<double>>();
  p.compacted_fill_height_m = j.at("compacted_fill_height_m").get<double>();
  p.compacted_solid_fraction = j.at("compacted_solid_fraction").get<double>();
  p.peak_deflections_m = j.at("peak_deflections_m").get<std::vector<double>>();
  p.permanent_sets_m = j.at("permanent_sets_m").get<std::vector<double>>();
  if (j.contains("loading_peak_deflections_m")) {
    for (const json& d : j.at("loading_peak_deflections_m"))
      p.loading_peak_deflections_m.push_back(num(d));
  }
  p.loading_peak_deflections_m.resize(p.peak_deflections_m.size(), NAN);  // older runs
  p.initial_penetration_m = j.at("initial_penetration_m").get<double>();
  p.penetrations_m = j.at("penetrations_m").get<std::vector<double>>();
  if (j.contains("bridges")) {
    const json& b = j.at("bridges");
    p.bridges.water_volume_m3 = b.at("water_volume_m3").get<double>();
    p.bridges.bridge_volume_m3 = b.at("bridge_volume_m3").get<double>();
    p.bridges.critical_half_separation_m = b.at("critical_half_separation_m").get<double>();
    p.bridges.bridges = b.at("bridges").get<std::size_t>();
    p.bridges.iterations = b.at("iterations").get<int>();
  }
  p.lowest_tip_above_floor_m = j.at("lowest_tip_above_floor_m").get<double>();
  for (const json& r : j.at("history")) {
    p.history.push_back({r.at(0).get<double>(), r.at(1).get<double>(), r.at(2).get<double>(),
                         num(r.at(3)), num(r.at(4)), r.at(5).get<double>(), num(r.at(6)),
                         r.at(7).get<double>(), r.at(8).get<double>(), r.at(9).get<std::string>(),
                         r.size() > 10 ? num(r.at(10)) : NAN});  // older runs: no energy
  }
  for (const json& f : j.at("vtk_frames"))
    p.vtk_frames.push_back({f.at(0).get<double>(), f.at(1).get<std::string>()});
  p.specimen_from_cache = j.at("specimen_from_cache").get<bool>();
  p.specimen_checkpoint = j.at("specimen_checkpoint").get<std::string>();
  p.checkpoint_file = j.at("checkpoint_file").get<std::string>();
  p.wall_s = j.at("wall_s").get<double>();
  return p;
}

void write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << text;
    out.flush();
    if (!out)
      throw std::runtime_error("cannot write " + tmp);
  }
  std::filesystem::rename(tmp, path);
}

std::string history_csv(const std::vector<sim::HistoryRow>& rows) {
  std::ostringstream out;
  out.precision(9);
  out << "time_s,phase,mean_height_m,mean_speed_m_per_s,solid_fraction,compactor_z_m,"
         "compactor_velocity_m_per_s,instrument_z_m,instrument_velocity_m_per_s,load_N,"
         "kinetic_energy_J\n";
  const auto cell = [&](double v) {
    if (std::isfinite(v))
      out << v;
  };
  for (const sim::HistoryRow& h : rows) {
    out << h.time_s << ',' << h.phase << ',' << h.mean_height_m << ',' << h.mean_speed_m_per_s
        << ',';
    cell(h.solid_fraction);
    out << ',';
    cell(h.compactor_z_m);
    out << ',' << h.compactor_velocity_m_per_s << ',';
    cell(h.instrument_z_m);
    out << ',' << h.instrument_velocity_m_per_s << ',' << h.load_N << ',';
    cell(h.kinetic_energy_J);
    out << '\n';
  }
  return out.str();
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

int test_command(sim::TestKind kind, const std::vector<std::string>& raw) {
  const char* name = kind == sim::TestKind::kLwd ? "lwd" : "dcp";
  Args args(raw);
  bool json_out = false;
  std::string preset = "quick", scene_file, model, friction_text, seed_text, threads_text, out_dir,
              vtk_text, resume_dir, cache_dir = sim::default_cache_dir(), stop_text, hold_text;
  std::map<std::string, std::string> moisture_text;  // by field of the moisture object
  bool include_suspect = false;
  sim::ProcedureDef def;
  std::uint64_t vtk_every = 0;
  const auto fail_input = [&](const std::string& field, const std::string& message) {
    if (json_out) {
      std::printf("%s\n", json{{"error", {{"field", field}, {"message", message}}}}.dump().c_str());
    }
    std::fprintf(stderr, "wetbase %s: %s: %s\n%s", name, field.c_str(), message.c_str(),
                 usage(name).c_str());
    return 2;
  };
  try {
    json_out = args.flag("--json");
    args.value("--preset", preset);
    args.value("--scene", scene_file);
    args.value("--moisture-model", model);
    for (const auto& [option, key] : kMoistureOptions)
      args.value(option, moisture_text[key]);
    include_suspect = args.flag("--include-suspect-rows");
    args.value("--friction", friction_text);
    args.value("--seed", seed_text);
    args.value("--threads", threads_text);
    args.value("--out", out_dir);
    args.value("--vtk", vtk_text);
    args.value("--resume", resume_dir);
    args.value("--cache-dir", cache_dir);
    args.value("--stop-at-step", stop_text);
    args.value("--hold-until", hold_text);
    if (!args.positional().empty())
      throw std::invalid_argument("unexpected argument");
  } catch (const std::invalid_argument& e) {
    return fail_input("(arguments)", e.what());
  }

  sim::ProcedureProgress resumed;
  const bool resuming = !resume_dir.empty();
  try {
    check_preset_option(preset);
    if (resuming) {
      // The saved definition is the run's; options that would change it are refused.
      bool moisture_option = include_suspect;
      for (const auto& [option, key] : kMoistureOptions)
        moisture_option = moisture_option || !moisture_text[key].empty();
      if (!scene_file.empty() || !model.empty() || moisture_option || !friction_text.empty() ||
          !seed_text.empty()) {
        return fail_input("--resume",
                          "continues the saved definition; drop the options "
                          "that change it (--scene, --moisture-model, ...)");
      }
      out_dir = resume_dir;
      def =
          parse_procedure_spec_text(read_input_file(resume_dir + "/procedure.json"), kind, preset);
      const json saved = json::parse(read_input_file(resume_dir + "/progress.json"));
      resumed = progress_from_json(saved);
      // Output settings carry over unless given again.
      if (vtk_text.empty() && saved.value("vtk_every_steps", 0) > 0)
        vtk_text = std::to_string(saved.value("vtk_every_steps", 0));
    } else if (!scene_file.empty()) {
      def = parse_procedure_spec_text(read_input_file(scene_file), kind, preset);
    } else {
      def = sim::procedure_preset(kind, preset);
    }
    // Moisture options become the scene format's "moisture" object, parsed by the same code;
    // its errors name the option.
    json moisture_doc = {{"law", model}};
    for (const auto& [option, key] : kMoistureOptions) {
      if (moisture_text[key].empty())
        continue;
      if (model.empty())
        return fail_input(option, "needs --moisture-model");
      moisture_doc[key] = parse_number(option, moisture_text[key]);
    }
    if (include_suspect) {
      if (model.empty())
        return fail_input("--include-suspect-rows", "needs --moisture-model composition");
      moisture_doc["include_suspect_rows"] = true;
    }
    if (!model.empty()) {
      // The exponential law's options are in mm; the format's fields in m.
      for (const char* key : {"bulk_radius_m", "critical_half_separation_m"}) {
        if (moisture_doc.contains(key))
          moisture_doc[key] = 1e-3 * moisture_doc[key].get<double>();
      }
      MoistureInput in;
      try {
        in = parse_moisture_input(moisture_doc, kind);
      } catch (const InputError& e) {
        std::string field = e.field();
        for (const auto& [option, key] : kMoistureOptions) {
          if (field == std::string("moisture.") + key)
            field = option;
        }
        if (field == "moisture.law")
          field = "--moisture-model";
        return fail_input(field, e.what() + e.field().size() + 2);
      }
      def.laws.moisture = in.law;
      def.liquid_bridge = in.bridge;
      def.moisture_model = in.model;
      def.moisture_inputs = moisture_doc.dump();
      if (in.friction) {
        if (!friction_text.empty())
          return fail_input("--friction", "conflicts with --grading-number (which sets it)");
        def.laws.particle_friction = *in.friction;
      }
    }
    if (!friction_text.empty() &&
        def.moisture_inputs.find("\"grading_number\"") != std::string::npos)
      return fail_input("--friction", "conflicts with the scene's moisture.grading_number");
    if (!friction_text.empty())
      def.laws.particle_friction = parse_number("--friction", friction_text, 0.0, 2.0);
    if (!seed_text.empty())
      def.specimen.seed =
          static_cast<std::uint64_t>(parse_count("--seed", seed_text, 0, 9007199254740991LL));
    if (!threads_text.empty())
      def.laws.threads = static_cast<int>(parse_count("--threads", threads_text, 1, 256));
    else if (!resuming && scene_file.empty())
      // One thread by default: the presets have a few hundred particles, where the second
      // thread's barriers cost more than it computes (quick LWD, seed 1: 34 s on 1 thread,
      // 57 s on 2, same state hash; docs/virtual-tests.md). Sweeps run points side by side.
      def.laws.threads = 1;
    // The hold only extends the run's end, so a resumed (even a finished) run may be given one.
    if (!hold_text.empty())
      def.hold_until_s = parse_number("--hold-until", hold_text, 0.0, 100.0);
    if (!vtk_text.empty()) {
      vtk_every = static_cast<std::uint64_t>(parse_count("--vtk", vtk_text, 1, 1000000000));
      if (out_dir.empty())
        return fail_input("--vtk", "needs --out DIR");
    }
    sim::validate_procedure(def);
  } catch (const InputError& e) {
    return fail_input(e.field(), e.what() + e.field().size() + 2);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    return fail_input(what.substr(0, what.find(' ')), what);
  } catch (const std::exception& e) {
    return fail_input("--resume", e.what());
  }

  const bool tty = isatty(STDERR_FILENO) != 0;
  sim::RunControl control;
  control.cache_dir = cache_dir;
  control.stop_requested = &g_stop;
  try {
    if (!stop_text.empty())
      control.stop_at_step =
          static_cast<std::uint64_t>(parse_count("--stop-at-step", stop_text, 1, 1LL << 53));
  } catch (const InputError& e) {
    return fail_input(e.field(), e.what() + e.field().size() + 2);
  }
  auto last_plain = std::chrono::steady_clock::now();
  control.on_progress = [&](const sim::ProgressInfo& p) {
    const double remaining_sim = std::max(0.0, p.phase_cap_s - p.phase_elapsed_s);
    char line[200];
    std::snprintf(line, sizeof line,
                  "%-26s %7.3f / %.3f s simulated (t = %.3f s), %8.0f steps/s, ETA <= %.0f s",
                  p.phase.c_str(), p.phase_elapsed_s, p.phase_cap_s, p.time_s, p.steps_per_s,
                  p.steps_per_s > 0 ? remaining_sim / p.time_step_s / p.steps_per_s : 0.0);
    if (tty) {
      std::fprintf(stderr, "\r%s\033[K", line);
    } else if (std::chrono::steady_clock::now() - last_plain > std::chrono::seconds(10)) {
      std::fprintf(stderr, "%s\n", line);
      last_plain = std::chrono::steady_clock::now();
    }
  };
  control.on_log = [&](const std::string& line) {
    std::fprintf(stderr, tty ? "\r%s\033[K\n" : "%s\n", line.c_str());
  };
  if (!out_dir.empty()) {
    try {
      std::filesystem::create_directories(out_dir);
      if (!resuming || !hold_text.empty())
        write_atomically(out_dir + "/procedure.json", procedure_to_json(def).dump(2) + "\n");
    } catch (const std::exception& e) {
      return fail_input("--out", e.what());
    }
    control.checkpoint_dir = out_dir;
    // Runs of hours would otherwise lose a whole phase (the report's drop: 40 min) when killed
    // without warning; a checkpoint of the report bed takes well under a second.
    control.checkpoint_every_wall_s = kCheckpointEveryWallS;
    if (vtk_every > 0) {
      control.vtk_dir = out_dir + "/vtk";
      control.vtk_every_steps = vtk_every;
    }
    control.save_progress = [&](const sim::ProcedureProgress& p) {
      write_atomically(out_dir + "/history.csv", history_csv(p.history));
      json doc = progress_json(p);
      doc["vtk_every_steps"] = vtk_every;
      write_atomically(out_dir + "/progress.json", doc.dump() + "\n");
    };
  }
  std::signal(SIGINT, on_interrupt);
  std::fprintf(stderr, "wetbase %s: preset %s, %u particles (%s) in a %.0f mm cylinder, %s%s\n",
               name, def.preset.c_str(), def.specimen.particle_count,
               def.specimen.mixture_name.c_str(), 2e3 * def.specimen.cylinder_radius_m,
               def.moisture_model.c_str(), resuming ? ", resuming" : "");
  try {
    const sim::TestResult result = sim::run_procedure(def, control, resuming ? &resumed : nullptr);
    std::signal(SIGINT, SIG_DFL);
    const std::optional<sim::PresetFigures> figures = applicable_preset_figures(def);
    const json out = test_result_json(result, def, figures);
    if (!out_dir.empty())
      write_atomically(out_dir + "/result.json", out.dump(2) + "\n");
    if (json_out) {
      std::printf("%s\n", out.dump().c_str());
    } else if (kind == sim::TestKind::kLwd) {
      std::printf("LWD (%s): deflection %.1f um, E_LWD %.1f MPa%s\n", def.preset.c_str(),
                  result.deflection_um, result.modulus_MPa,
                  result.converged ? "" : " (peak deflection not converged by the cap)");
      std::printf("  peak deflections (um):");
      for (double d : result.peak_deflections_um)
        std::printf(" %.1f", d);
      std::printf("\n  after compaction: fill height %.1f mm, solid fraction %.3f\n",
                  result.fill_height_mm, result.solid_fraction);
    } else {
      std::printf("DCP (%s): DPI %.2f mm/blow%s\n", def.preset.c_str(), result.dpi_mm_per_blow,
                  result.boundary_affected ? " (boundary affected: tip near the floor)" : "");
      std::printf("  initial penetration %.2f mm; per blow (mm):", result.initial_penetration_mm);
      for (double d : result.penetrations_mm)
        std::printf(" %.2f", d);
      std::printf("\n  after compaction: fill height %.1f mm, solid fraction %.3f\n",
                  result.fill_height_mm, result.solid_fraction);
    }
    if (!json_out) {
      if (figures)
        std::printf("%s", preset_figures_line(*figures, def.preset).c_str());
      std::printf("  %zu particles, dt %.3g s, %.3f s simulated in %.1f s wall, state hash %s\n",
                  result.particles, result.dt_s, result.simulated_s, result.wall_s,
                  hex64(result.state_hash).c_str());
    }
    return 0;
  } catch (const sim::Interrupted& e) {
    std::fprintf(
        stderr, "\nwetbase %s: %s%s\n", name, e.what(),
        out_dir.empty()
            ? " (no --out DIR: nothing was saved)"
            : ("; continue with: wetbase " + std::string(name) + " --resume " + out_dir).c_str());
    return 130;
  } catch (const sim::SceneError& e) {
    return fail_input(e.field(), e.what() + e.field().size() + 2);
  } catch (const sim::SimulationError& e) {
    if (json_out)
      std::printf("%s\n", json{{"error", {{"message", e.what()}}}}.dump().c_str());
    std::fprintf(stderr, "wetbase %s: simulation stopped: %s\n", name, e.what());
    return 1;
  } catch (const std::exception& e) {
    if (json_out)
      std::printf("%s\n", json{{"error", {{"message", e.what()}}}}.dump().c_str());
    std::fprintf(stderr, "wetbase %s: %s\n", name, e.what());
    return 1;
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
