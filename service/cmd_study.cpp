// `wetbase study accuracy`: one LWD or DCP scene at a ladder of numerical settings, each
// setting's result and wall time against the finest setting, beside the seed-to-seed spread at
// the preset's own setting (issue [accuracy]; docs/accuracy.md).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>

#include <nlohmann/json.hpp>

#include "service/commands.hpp"
#include "service/scene_json.hpp"
#include "service/summary.hpp"
#include "sim_core/virtual_tests/named_scenes.hpp"
#include "sim_core/virtual_tests/procedures.hpp"

namespace wetbase::service {
namespace {

using nlohmann::json;

struct Setting {
  std::string name;  // row label
  std::string knob;  // what it changes
  double value = 0;  // the knob's value
  std::function<void(sim::ProcedureDef&)> apply;
};

// One knob at a time against the preset: the step as a fraction of the automatic one (the
// finest, 0.25, is the reference), the neighbour skin, the settle tolerance (the report's
// 1 mm/s and 1 mm/s^2, looser and tighter) and the loose start (tall suspension vs compact);
// "history": the tangential history rotated (PFC, the reference) against summed (DEMP-3D).
std::vector<Setting> ladder(const std::string& name, const sim::ProcedureDef& base) {
  const auto step = [](double f) {
    return Setting{"dt x" + std::to_string(f).substr(0, 4), "time_step_safety", f,
                   [f](sim::ProcedureDef& d) { d.laws.time_step_safety = f; }};
  };
  const auto skin = [](double f) {
    return Setting{"skin " + std::to_string(f).substr(0, 4) + " r_min",
                   "skin_fraction_of_min_radius", f,
                   [f](sim::ProcedureDef& d) { d.laws.skin_fraction_of_min_radius = f; }};
  };
  const auto settle = [](double f) {
    return Setting{"settle tol x" + std::to_string(f).substr(0, 4), "settle_tolerance_factor", f,
                   [f](sim::ProcedureDef& d) {
                     d.settle.height_rate_tol_m_per_s *= f;
                     d.settle.speed_rate_tol_m_per_s2 *= f;
                   }};
  };
  const auto start = [](double solid_fraction) {
    return Setting{"start solid fraction " + std::to_string(solid_fraction).substr(0, 4),
                   "start_solid_fraction", solid_fraction, [solid_fraction](sim::ProcedureDef& d) {
                     d.specimen.start_solid_fraction = solid_fraction;
                   }};
  };
  const auto history = [](sim::TangentialHistory h) {
    const bool summed = h == sim::TangentialHistory::kSummed;
    return Setting{summed ? "history summed (DEMP-3D)" : "history rotated (PFC)",
                   "tangential_history", summed ? 1.0 : 0.0,
                   [h](sim::ProcedureDef& d) { d.laws.tangential_history = h; }};
  };
  // Specimen size (sim::scale_specimen); the largest specimen is the reference.
  const auto size = [](double s) {
    return Setting{"size x" + std::to_string(s).substr(0, 4) + " (particles x" +
                       std::to_string(s * s * s).substr(0, 4) + ")",
                   "specimen_scale", s, [s](sim::ProcedureDef& d) { sim::scale_specimen(d, s); }};
  };
  // The other loose start: tall suspension (the report's) for a compact preset, and back.
  const Setting other_start = start(base.specimen.start_solid_fraction >= 0.2 ? 0.1 : 0.3);
  // The settle tolerance and the loose start alone, the tightest tolerance as the reference (for
  // replicate seeds of the knobs that cost little).
  if (name == "settle")
    return {settle(0.5), settle(1.0), settle(2.0), other_start};
  if (name == "size")
    return {size(2.0), size(std::cbrt(4.0)), size(std::cbrt(2.0)), size(1.0)};
  if (name == "history")
    return {history(sim::TangentialHistory::kRotated), history(sim::TangentialHistory::kSummed)};
  if (name == "ci")
    return {step(0.5), step(1.0)};
  if (name == "step")
    return {step(0.25), step(0.5), step(1.0), step(2.0)};
  if (name == "quick")
    return {step(0.25), step(0.5),   step(1.0),   step(2.0),  skin(0.2),
            skin(0.8),  settle(0.5), settle(2.0), other_start};
  throw std::invalid_argument("--ladder must be quick, step, settle, size, history or ci (got '" +
                              name + "')");
}

struct Outcome {
  double value = NAN;  // Delta (um) or DPI (mm/blow)
  double modulus_MPa = NAN, solid_fraction = NAN, fill_height_mm = NAN, wall_s = NAN;
  std::string error;
  double value_sd = NAN;  // over the replicate seeds of a setting (NaN for one seed)
  int replicates = 1;
};

// Mean of each quantity over the replicate runs of one setting (failed runs left out; the
// setting fails when all of them do), and the standard deviation of the headline value.
Outcome average(const std::vector<Outcome>& runs) {
  Outcome mean;
  mean.value = mean.modulus_MPa = mean.solid_fraction = mean.fill_height_mm = mean.wall_s = 0.0;
  int ok = 0;
  for (const Outcome& o : runs) {
    if (!o.error.empty()) {
      mean.error = o.error;
      continue;
    }
    ++ok;
    mean.value += o.value;
    mean.modulus_MPa += o.modulus_MPa;
    mean.solid_fraction += o.solid_fraction;
    mean.fill_height_mm += o.fill_height_mm;
    mean.wall_s += o.wall_s;
  }
  mean.replicates = ok;
  if (ok == 0) {
    mean.value = mean.modulus_MPa = mean.solid_fraction = mean.fill_height_mm = NAN;
    return mean;
  }
  mean.error.clear();
  for (double* q :
       {&mean.value, &mean.modulus_MPa, &mean.solid_fraction, &mean.fill_height_mm, &mean.wall_s})
    *q /= ok;
  if (ok > 1) {
    double var = 0.0;
    for (const Outcome& o : runs) {
      if (o.error.empty())
        var += (o.value - mean.value) * (o.value - mean.value);
    }
    mean.value_sd = std::sqrt(var / (ok - 1));
  }
  return mean;
}

Outcome run_one(const sim::ProcedureDef& def, const std::string& cache_dir) {
  sim::RunControl control;
  control.cache_dir = cache_dir;
  Outcome o;
  const auto start = std::chrono::steady_clock::now();
  try {
    const sim::TestResult r = sim::run_procedure(def, control);
    o.value = def.kind == sim::TestKind::kLwd ? r.deflection_um : r.dpi_mm_per_blow;
    o.modulus_MPa = r.modulus_MPa;
    o.solid_fraction = r.solid_fraction;
    o.fill_height_mm = r.fill_height_mm;
  } catch (const std::exception& e) {
    o.error = e.what();  // an unstable setting is a result of the study, not its end
  }
  // Wall time includes the dry drop (each step size settles its own specimen).
  o.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return o;
}

json relative(double got, double reference) {
  return std::isfinite(got) && std::isfinite(reference) && reference != 0.0
             ? json((got - reference) / std::abs(reference))
             : json(nullptr);
}

}  // namespace

int study_command(const std::vector<std::string>& raw) {
  Args args(raw);
  std::string test = "lwd", preset = "quick", scene_file, ladder_name = "quick", seeds_text = "5",
              per_setting_text = "1", out_dir, cache_dir = sim::default_cache_dir();
  int seeds_per_setting = 1;
  bool json_out = false;
  std::vector<Setting> settings;
  int seeds = 5;
  sim::ProcedureDef base;
  try {
    json_out = args.flag("--json");
    args.value("--test", test);
    args.value("--preset", preset);
    args.value("--scene", scene_file);
    args.value("--ladder", ladder_name);
    args.value("--seeds", seeds_text);
    args.value("--seeds-per-setting", per_setting_text);
    args.value("--out", out_dir);
    args.value("--cache-dir", cache_dir);
    const std::vector<std::string> rest = args.positional();
    if (rest.size() != 1 || rest[0] != "accuracy")
      throw std::invalid_argument("the study to run must be: accuracy");
    if (test != "lwd" && test != "dcp")
      throw std::invalid_argument("--test must be lwd or dcp (got '" + test + "')");
    const sim::TestKind kind = test == "lwd" ? sim::TestKind::kLwd : sim::TestKind::kDcp;
    seeds = static_cast<int>(parse_count("--seeds", seeds_text, 2, 100));
    seeds_per_setting =
        static_cast<int>(parse_count("--seeds-per-setting", per_setting_text, 1, 100));
    base = scene_file.empty()
               ? sim::procedure_preset(kind, preset)
               : parse_procedure_spec_text(read_input_file(scene_file), kind, preset);
    settings = ladder(ladder_name, base);
    base.laws.threads = 1;  // study runs are small; see docs/virtual-tests.md (Threads)
  } catch (const InputError& e) {
    std::fprintf(stderr, "wetbase study: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr,
                 "wetbase study: %s\nusage: wetbase study accuracy --test lwd|dcp "
                 "[--preset quick|standard|report | --scene FILE] [--ladder "
                 "quick|step|settle|size|history|ci] [--seeds N]\n"
                 "       [--seeds-per-setting K] [--out DIR] [--cache-dir DIR] [--json]\n",
                 e.what());
    return 2;
  }

  const bool lwd = base.kind == sim::TestKind::kLwd;
  const char* value_name = lwd ? "deflection_um" : "dpi_mm_per_blow";
  // A definition runs once: the ladder's preset row (dt x1, settle tol x1) and the seed spread
  // are the same runs for the seeds they share, and a run of the report size takes hours.
  std::map<std::string, Outcome> finished;
  int reused_runs = 0;
  const auto run_once = [&](const sim::ProcedureDef& def) {
    const std::string key = procedure_to_json(def).dump();
    if (const auto hit = finished.find(key); hit != finished.end()) {
      ++reused_runs;
      return hit->second;
    }
    return finished[key] = run_one(def, cache_dir);
  };
  std::vector<Outcome> outcomes;
  for (const Setting& s : settings) {
    std::vector<Outcome> runs;
    for (int k = 0; k < seeds_per_setting; ++k) {
      sim::ProcedureDef def = base;
      s.apply(def);
      def.specimen.seed = base.specimen.seed + static_cast<std::uint64_t>(k);
      runs.push_back(run_once(def));
    }
    outcomes.push_back(average(runs));
    std::fprintf(stderr, "study: %-28s %s %10.4g  wall %7.1f s%s\n", s.name.c_str(), value_name,
                 outcomes.back().value, outcomes.back().wall_s,
                 outcomes.back().error.empty() ? "" : "  (failed)");
  }
  // The finest setting is the first of the ladder (smallest step).
  const Outcome& ref = outcomes.front();
  std::vector<Outcome> replicates;
  for (int k = 0; k < seeds; ++k) {
    sim::ProcedureDef def = base;
    def.specimen.seed = base.specimen.seed + static_cast<std::uint64_t>(k);
    replicates.push_back(run_once(def));
    std::fprintf(stderr, "study: seed %-23llu %s %10.4g  wall %7.1f s\n",
                 static_cast<unsigned long long>(def.specimen.seed), value_name,
                 replicates.back().value, replicates.back().wall_s);
  }
  const Outcome spread = average(replicates);  // the same mean and sd as a setting's
  const double mean = spread.value, sd = spread.value_sd;

  json rows = json::array();
  for (std::size_t k = 0; k < settings.size(); ++k) {
    const Outcome& o = outcomes[k];
    json row = {{"name", settings[k].name},
                {"knob", settings[k].knob},
                {"value", settings[k].value},
                {"wall_s", o.wall_s},
                {"replicates", o.replicates},
                {value_name, number_or_null(o.value)},
                {std::string(value_name) + "_sd", number_or_null(o.value_sd)},
                {"solid_fraction", number_or_null(o.solid_fraction)},
                {"fill_height_mm", number_or_null(o.fill_height_mm)},
                {"errors",
                 {{value_name, relative(o.value, ref.value)},
                  {"solid_fraction", relative(o.solid_fraction, ref.solid_fraction)},
                  {"fill_height_mm", relative(o.fill_height_mm, ref.fill_height_mm)}}}};
    if (lwd) {
      row["modulus_MPa"] = number_or_null(o.modulus_MPa);
      row["errors"]["modulus_MPa"] = relative(o.modulus_MPa, ref.modulus_MPa);
    }
    if (!o.error.empty())
      row["failure"] = o.error;
    rows.push_back(row);
  }
  // Error (|relative error| of the headline number) against wall time: the settings no other
  // setting beats in both.
  {
    std::vector<double> cost, error;
    for (const json& r : rows) {
      const json& e = r["errors"][value_name];
      cost.push_back(r["wall_s"].get<double>());
      error.push_back(e.is_null() ? NAN : std::abs(e.get<double>()));
    }
    const std::vector<bool> front = pareto_front(cost, error);
    for (std::size_t k = 0; k < rows.size(); ++k)
      rows[k]["pareto"] = static_cast<bool>(front[k]);
  }
  json seed_rows = json::array();
  for (std::size_t k = 0; k < replicates.size(); ++k) {
    seed_rows.push_back({{"seed", base.specimen.seed + k},
                         {value_name, number_or_null(replicates[k].value)},
                         {"solid_fraction", number_or_null(replicates[k].solid_fraction)},
                         {"wall_s", replicates[k].wall_s}});
  }
  const json doc = {{"study", "accuracy"},
                    {"format", 1},
                    {"test", test},
                    {"preset", sim::preset_name(base.preset)},
                    {"ladder", ladder_name},
                    {"seeds_per_setting", seeds_per_setting},
                    {"reused_runs", reused_runs},
                    {"reference", settings.front().name},
                    {"settings", rows},
                    {"seed_spread",
                     {{"setting", "preset (dt x1)"},
                      {"runs", seed_rows},
                      {"mean", number_or_null(mean)},
                      {"sd", number_or_null(sd)},
                      {"relative_sd", number_or_null(sd / std::abs(mean))}}}};
  if (!out_dir.empty()) {
    std::filesystem::create_directories(out_dir);
    const std::string stem = out_dir + "/accuracy-" + test + "-" + ladder_name;
    std::ofstream(stem + ".json") << doc.dump(2) << "\n";
    std::ofstream csv(stem + ".csv");
    csv << "name,knob,value,wall_s,replicates," << value_name << "," << value_name << "_sd,error_"
        << value_name
        << ",solid_fraction,error_solid_fraction,fill_height_mm,error_fill_height_mm,pareto\n";
    for (const json& r : rows) {
      const auto cell = [](const json& v) { return v.is_null() ? std::string() : v.dump(); };
      csv << r["name"].get<std::string>() << ',' << r["knob"].get<std::string>() << ','
          << r["value"] << ',' << r["wall_s"] << ',' << r["replicates"] << ','
          << cell(r[value_name]) << ',' << cell(r[std::string(value_name) + "_sd"]) << ','
          << cell(r["errors"][value_name]) << ',' << cell(r["solid_fraction"]) << ','
          << cell(r["errors"]["solid_fraction"]) << ',' << cell(r["fill_height_mm"]) << ','
          << cell(r["errors"]["fill_height_mm"]) << ',' << (r["pareto"].get<bool>() ? 1 : 0)
          << '\n';
    }
  }
  if (json_out) {
    std::printf("%s\n", doc.dump().c_str());
  } else {
    std::printf("accuracy study, %s (%s), reference %s\n", test.c_str(),
                sim::preset_name(base.preset), settings.front().name.c_str());
    for (const json& r : rows) {
      const json& e = r["errors"][value_name];
      std::printf(
          "  %-28s %s %10.4g  error %8s  wall %7.1f s%s\n", r["name"].get<std::string>().c_str(),
          value_name, r[value_name].is_null() ? NAN : r[value_name].get<double>(),
          e.is_null() ? "-" : (std::to_string(100 * e.get<double>()).substr(0, 6) + "%").c_str(),
          r["wall_s"].get<double>(), r["pareto"].get<bool>() ? "  (Pareto front)" : "");
    }
    std::printf("  seed spread (%d seeds at the preset setting): mean %.4g, sd %.3g (%.1f %%)\n",
                seeds, mean, sd, 100 * sd / std::abs(mean));
  }
  return 0;
}

}  // namespace wetbase::service
