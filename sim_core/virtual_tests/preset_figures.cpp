// What one run of a preset is worth, read from the committed study outputs and runs under
// bench/results (the directory given at configure time, or $WETBASE_RESULTS_DIR), so that the
// figures a result carries are the measured ones, not numbers typed in. Rounded to the digits
// they are quoted with (docs/accuracy.md): a mean to 0.1 um or 0.01 mm/blow, the quick seed
// spread (5 seeds of a 100 % spread) to a whole percent, everything else to 0.1.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim_core/virtual_tests/presets.hpp"

namespace wetbase::sim {

namespace {

using nlohmann::json;

double rounded(double x, int digits) {
  const double scale = std::pow(10.0, digits);
  return std::round(x * scale) / scale;
}

std::string results_dir() {
  if (const char* p = std::getenv("WETBASE_RESULTS_DIR"); p && *p)
    return p;
  return WETBASE_DEFAULT_RESULTS_DIR;
}

json read_json(const std::string& relative) {
  const std::string path = results_dir() + "/" + relative;
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error("preset figures: cannot read " + path);
  return json::parse(in);
}

// The result lines of a .jsonl file (comments and blank lines skipped).
std::vector<json> read_json_lines(const std::string& relative) {
  const std::string path = results_dir() + "/" + relative;
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error("preset figures: cannot read " + path);
  std::vector<json> out;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] != '#')
      out.push_back(json::parse(line));
  }
  return out;
}

const json& setting(const json& study, const std::string& name) {
  for (const json& s : study.at("settings")) {
    if (s.at("name") == name)
      return s;
  }
  throw std::runtime_error("preset figures: the study has no setting '" + name + "'");
}

// A knob's error in a study: the preset's setting against the study's reference, in % and in
// standard errors of the difference of the two n-seed means.
void study_error(const json& study, const std::string& preset_setting, const std::string& headline,
                 double& percent, double& standard_errors) {
  const json& a = setting(study, preset_setting);
  const json& ref = setting(study, study.at("reference").get<std::string>());
  const double sa = a.at(headline + "_sd").get<double>();
  const double sb = ref.at(headline + "_sd").get<double>();
  const double n = a.at("replicates").get<double>();
  percent = rounded(100 * a.at("errors").at(headline).get<double>(), 1);
  standard_errors =
      rounded(std::abs(a.at(headline).get<double>() - ref.at(headline).get<double>()) /
                  std::sqrt((sa * sa + sb * sb) / n),
              1);
}

// Mean, sample sd in % of it, and the wall times' range of runs.
void spread(PresetFigures& f, const std::vector<double>& value, const std::vector<double>& wall,
            int mean_digits) {
  f.seeds = static_cast<int>(value.size());
  double mean = 0;
  for (double d : value)
    mean += d / static_cast<double>(value.size());
  double ss = 0;
  for (double d : value)
    ss += (d - mean) * (d - mean);
  f.mean = rounded(mean, mean_digits);
  if (value.size() > 1)
    f.seed_sd_percent =
        rounded(100 * std::sqrt(ss / static_cast<double>(value.size() - 1)) / mean, 1);
  f.wall_s_min = rounded(*std::min_element(wall.begin(), wall.end()), 1);
  f.wall_s_max = rounded(*std::max_element(wall.begin(), wall.end()), 1);
}

void quick_figures(PresetFigures& f, const std::string& test, bool lwd) {
  const std::string dir = "accuracy-quick/accuracy-" + test;
  const json settle = read_json(dir + "-settle.json");
  const json& s = settle.at("seed_spread");
  f.seeds = static_cast<int>(s.at("runs").size());
  f.mean = rounded(s.at("mean").get<double>(), lwd ? 1 : 2);
  f.seed_sd_percent = rounded(100 * s.at("relative_sd").get<double>(), 0);
  std::vector<double> wall;
  for (const json& run : s.at("runs"))
    wall.push_back(run.at("wall_s").get<double>());
  f.wall_s_min = rounded(*std::min_element(wall.begin(), wall.end()), 1);
  f.wall_s_max = rounded(*std::max_element(wall.begin(), wall.end()), 1);
  study_error(settle, "settle tol x1.00", f.quantity, f.settle_error_percent,
              f.settle_error_standard_errors);
  study_error(read_json(dir + "-step.json"), "dt x1.00", f.quantity, f.step_error_percent,
              f.step_error_standard_errors);
  f.source = "bench/results/" + dir + "-settle.json (seed spread, settle), accuracy-" + test +
             "-step.json (step); 2026-12-14";
}

void standard_figures(PresetFigures& f, const std::string& test, bool lwd) {
  std::vector<double> value, wall;
  for (const json& r : read_json_lines("preset-spread/standard-" + test + ".jsonl")) {
    value.push_back(r.at(f.quantity).get<double>());
    wall.push_back(r.at("wall_s").get<double>());
  }
  spread(f, value, wall, lwd ? 1 : 2);
  // Step and settle errors: the ladders at this size, 2 seeds per setting.
  const std::string dir = "accuracy-standard/accuracy-" + test;
  study_error(read_json(dir + "-step.json"), "dt x1.00", f.quantity, f.step_error_percent,
              f.step_error_standard_errors);
  study_error(read_json(dir + "-settle.json"), "settle tol x1.00", f.quantity,
              f.settle_error_percent, f.settle_error_standard_errors);
  f.source = "bench/results/preset-spread/standard-" + test +
             ".jsonl (seed spread, wall; bench/preset-spread.sh), "
             "bench/results/accuracy-standard/accuracy-" +
             test + "-step.json and -settle.json (step, settle; 2 seeds per setting); 2026-12-14";
}

void report_figures(PresetFigures& f, const std::string& test, bool lwd) {
  // Seeds 1-3 of each; the wall time of the protocol's phases (before any hold).
  std::vector<double> value, wall;
  for (int seed = 1; seed <= 3; ++seed) {
    const json r = read_json("report/report-" + test + "-dry-s" + std::to_string(seed) + ".json");
    value.push_back(r.at(f.quantity).get<double>());
    double protocol_wall_s = 0.0;
    for (const json& p : r.at("phases")) {
      if (phase_kind_of_name(p.at("name").get<std::string>()) != PhaseKind::kHold)
        protocol_wall_s += p.at("wall_s").get<double>();
    }
    wall.push_back(protocol_wall_s);
  }
  spread(f, value, wall, lwd ? 1 : 2);
  f.source = std::string("bench/results/report/report-") +
             (lwd ? "lwd-dry-s1.json, -s2.json and -s3.json (2026-12-14, 1-2 threads on shared "
                    "machines"
                  : "dcp-dry-s1.json, -s2.json and -s3.json (2026-12-14 and -17, 1-2 threads on "
                    "shared machines; seed 3's wall includes 1 h 51 min stopped with SIGSTOP") +
             "; the protocol's phases); step and settle errors of the whole protocol not "
             "measured at this size" +
             (lwd ? " (load cycles branched from formed specimens, bench/results/report-branch/: "
                    "Delta at 0.5 and 2 us within one cycle's chaotic spread; settle tolerances "
                    "x0.5 and x2 move the next cycle by -0.8 and -2.2 %, Delta by -0.25 and "
                    "-0.70 %, on the 5 % bed)"
                  : " (one blow branched from seed 2's formed specimen, "
                    "bench/results/report-branch/: the penetration at 0.5 and 2 us within the "
                    "blow's chaotic spread, 3.9 %; settle tolerances x2 move the next blow by "
                    "+4.7 %, not resolved)");
}

}  // namespace

std::optional<PresetFigures> preset_figures(TestKind kind, Preset preset) {
  const bool lwd = kind == TestKind::kLwd;
  const std::string test = test_name(kind);
  PresetFigures f;
  f.quantity = lwd ? "deflection_um" : "dpi_mm_per_blow";
  try {
    switch (preset) {
      case Preset::kQuick:
        quick_figures(f, test, lwd);
        return f;
      case Preset::kStandard:
        standard_figures(f, test, lwd);
        return f;
      case Preset::kReport:
        report_figures(f, test, lwd);
        return f;
      case Preset::kCustom:
        break;
    }
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("preset figures: malformed results under ") +
                             results_dir() + ": " + e.what());
  }
  return std::nullopt;
}

}  // namespace wetbase::sim
