// `wetbase study accuracy`: one LWD or DCP scene at a ladder of numerical settings, each
// setting's result and wall time against the finest setting, beside the seed-to-seed spread at
// the preset's own setting (sim_core/virtual_tests/accuracy_study.hpp; docs/accuracy.md).
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "service/commands.hpp"
#include "service/scene_json.hpp"
#include "service/study_json.hpp"
#include "sim_core/virtual_tests/named_scenes.hpp"

namespace wetbase::service {
namespace {

using nlohmann::json;

constexpr const char* kStudyUsage =
    "usage: wetbase study accuracy --test lwd|dcp [--preset quick|standard|report | --scene "
    "FILE] [--ladder quick|step|settle|size|history|ci] [--seeds N]\n"
    "       [--seeds-per-setting K] [--out DIR] [--cache-dir DIR] [--json]\n";

struct StudyOptions {
  sim::AccuracyStudySpec spec;
  std::string out_dir;
  bool json_out = false;
};

// The options as a study definition; throws InputError or std::invalid_argument.
StudyOptions parse_study_options(Args& args) {
  std::string test = "lwd", preset = "quick", scene_file, ladder_name = "quick", seeds_text = "5",
              per_setting_text = "1";
  StudyOptions o;
  o.spec.cache_dir = sim::default_cache_dir();
  args.value("--test", test);
  args.value("--preset", preset);
  args.value("--scene", scene_file);
  args.value("--ladder", ladder_name);
  args.value("--seeds", seeds_text);
  args.value("--seeds-per-setting", per_setting_text);
  args.value("--out", o.out_dir);
  args.value("--cache-dir", o.spec.cache_dir);
  const std::vector<std::string> rest = args.positional();
  if (rest.size() != 1 || rest[0] != "accuracy")
    throw std::invalid_argument("the study to run must be: accuracy");
  const std::optional<sim::TestKind> parsed_kind = sim::parse_test_kind(test);
  if (!parsed_kind)
    throw InputError("--test", "must be lwd or dcp (got '" + test + "')");
  check_preset_option(preset);
  const sim::TestKind kind = *parsed_kind;
  o.spec.seeds = static_cast<int>(parse_count("--seeds", seeds_text, 2, 100));
  o.spec.seeds_per_setting =
      static_cast<int>(parse_count("--seeds-per-setting", per_setting_text, 1, 100));
  o.spec.base = scene_file.empty()
                    ? sim::procedure_preset(kind, preset)
                    : parse_procedure_spec_text(read_input_file(scene_file), kind, preset);
  const std::optional<sim::AccuracyLadder> ladder = sim::parse_accuracy_ladder(ladder_name);
  if (!ladder)
    throw InputError(
        "--ladder", "must be quick, step, settle, size, history or ci (got '" + ladder_name + "')");
  o.spec.ladder = *ladder;
  o.spec.base.laws.threads = 1;  // study runs are small; see docs/virtual-tests.md (Threads)
  return o;
}

void print_study(const sim::AccuracyStudySpec& spec, const json& doc) {
  const char* value_name =
      spec.base.kind == sim::TestKind::kLwd ? "deflection_um" : "dpi_mm_per_blow";
  std::printf("accuracy study, %s (%s), reference %s\n", doc["test"].get<std::string>().c_str(),
              sim::preset_name(spec.base.preset), doc["reference"].get<std::string>().c_str());
  for (const json& r : doc["settings"]) {
    const json& e = r["errors"][value_name];
    std::printf(
        "  %-28s %s %10.4g  error %8s  wall %7.1f s%s\n", r["name"].get<std::string>().c_str(),
        value_name, r[value_name].is_null() ? NAN : r[value_name].get<double>(),
        e.is_null() ? "-" : (std::to_string(100 * e.get<double>()).substr(0, 6) + "%").c_str(),
        r["wall_s"].get<double>(), r["pareto"].get<bool>() ? "  (Pareto front)" : "");
  }
  const json& spread = doc["seed_spread"];
  const double mean = spread["mean"].is_null() ? NAN : spread["mean"].get<double>();
  const double sd = spread["sd"].is_null() ? NAN : spread["sd"].get<double>();
  std::printf("  seed spread (%d seeds at the preset setting): mean %.4g, sd %.3g (%.1f %%)\n",
              spec.seeds, mean, sd, 100 * sd / std::abs(mean));
}

// Progress lines on stderr as each setting and seed finishes.
void log_progress(sim::AccuracyStudySpec& spec) {
  const char* value_name =
      spec.base.kind == sim::TestKind::kLwd ? "deflection_um" : "dpi_mm_per_blow";
  spec.on_setting = [value_name](const sim::AccuracySetting& s, const sim::AccuracyOutcome& o) {
    std::fprintf(stderr, "study: %-28s %s %10.4g  wall %7.1f s%s\n", s.name.c_str(), value_name,
                 o.value, o.wall_s, o.error.empty() ? "" : "  (failed)");
  };
  spec.on_seed = [value_name](std::uint64_t seed, const sim::AccuracyOutcome& o) {
    std::fprintf(stderr, "study: seed %-23llu %s %10.4g  wall %7.1f s\n",
                 static_cast<unsigned long long>(seed), value_name, o.value, o.wall_s);
  };
}

}  // namespace

int study_command(const std::vector<std::string>& raw) {
  Args args(raw);
  const bool json_out = args.flag("--json");
  StudyOptions o;
  try {
    o = parse_study_options(args);
  } catch (const std::invalid_argument& e) {
    return input_error("study", e, json_out, kStudyUsage);
  }
  o.json_out = json_out;
  // A definition runs once: the ladder's preset row and the seed spread share runs.
  o.spec.run_key = [](const sim::ProcedureDef& def) { return procedure_to_json(def).dump(); };
  log_progress(o.spec);
  const sim::AccuracyStudy study = sim::run_accuracy_study(o.spec);
  const json doc = accuracy_study_json(o.spec, study);
  if (!o.out_dir.empty())
    write_accuracy_study_files(o.out_dir, o.spec, doc);
  if (o.json_out)
    std::printf("%s\n", doc.dump().c_str());
  else
    print_study(o.spec, doc);
  return 0;
}

}  // namespace wetbase::service
