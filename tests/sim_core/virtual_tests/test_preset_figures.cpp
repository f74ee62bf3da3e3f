// The presets' measured figures (sim::preset_figures) are the committed study outputs', not
// numbers typed in: each is recomputed here from bench/results/accuracy-quick/.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "service/scene_json.hpp"
#include "sim_core/virtual_tests/procedures.hpp"

using nlohmann::json;
using wetbase::sim::PresetFigures;
using wetbase::sim::TestKind;

namespace {

// A committed JSON file under bench/results/DIR (a study output or a run's result).
json study_output(const std::string& name, const std::string& dir = "accuracy-quick") {
  std::ifstream in(std::string(WETBASE_SOURCE_DIR) + "/bench/results/" + dir + "/" + name);
  REQUIRE(in.good());
  return json::parse(in);
}

const json& setting(const json& study, const std::string& name) {
  for (const json& s : study.at("settings")) {
    if (s.at("name") == name)
      return s;
  }
  FAIL("no setting " << name);
  return study;
}

// Standard error of the difference of two n-seed means (docs/accuracy.md).
double standard_errors(const json& a, const json& reference, const std::string& headline) {
  const double sa = a.at(headline + "_sd").get<double>();
  const double sb = reference.at(headline + "_sd").get<double>();
  const int n = a.at("replicates").get<int>();
  REQUIRE(reference.at("replicates").get<int>() == n);
  return std::abs(a.at(headline).get<double>() - reference.at(headline).get<double>()) /
         std::sqrt((sa * sa + sb * sb) / n);
}

// A knob's error: the preset's setting against the study's reference, in % and in standard
// errors of the difference, as the code holds them (rounded to 0.1).
void check_error(const json& study, const std::string& preset_setting, const std::string& headline,
                 double percent, double standard_errors_of_it) {
  INFO(preset_setting);
  const json& at_preset = setting(study, preset_setting);
  const json& reference = setting(study, study.at("reference").get<std::string>());
  CHECK(percent == Approx(100 * at_preset.at("errors").at(headline).get<double>()).margin(0.05));
  CHECK(standard_errors_of_it ==
        Approx(standard_errors(at_preset, reference, headline)).margin(0.05));
}

// A preset's seed spread from its runs' values and wall times, as preset_figures holds it:
// the mean, the sample sd in % of it (NaN for one run), and the wall times' range; the code
// rounds each to the digits shown, so they compare to half a unit of the last one.
void check_spread(const PresetFigures& f, const std::vector<double>& value,
                  const std::vector<double>& wall, double mean_margin) {
  REQUIRE(!value.empty());
  CHECK(f.seeds == static_cast<int>(value.size()));
  double mean = 0;
  for (double d : value)
    mean += d / static_cast<double>(value.size());
  CHECK(f.mean == Approx(mean).margin(mean_margin));
  if (value.size() == 1) {
    CHECK(std::isnan(f.seed_sd_percent));
  } else {
    double ss = 0;
    for (double d : value)
      ss += (d - mean) * (d - mean);
    const double sd = std::sqrt(ss / static_cast<double>(value.size() - 1));  // sample sd
    CHECK(f.seed_sd_percent == Approx(100 * sd / mean).margin(0.05));
  }
  CHECK(f.wall_s_min == Approx(*std::min_element(wall.begin(), wall.end())).margin(0.05));
  CHECK(f.wall_s_max == Approx(*std::max_element(wall.begin(), wall.end())).margin(0.05));
}

}  // namespace

TEST_CASE("Preset figures are those of the committed accuracy studies",
          "[virtual-tests][presets]") {
  for (const TestKind kind : {TestKind::kLwd, TestKind::kDcp}) {
    const std::string test = kind == TestKind::kLwd ? "lwd" : "dcp";
    INFO(test);
    const auto figures = wetbase::sim::preset_figures(kind, wetbase::sim::Preset::kQuick);
    REQUIRE(figures.has_value());
    const PresetFigures& f = *figures;
    const std::string headline = f.quantity;
    CHECK(headline == (kind == TestKind::kLwd ? "deflection_um" : "dpi_mm_per_blow"));

    const json settle = study_output("accuracy-" + test + "-settle.json");
    const json& spread = settle.at("seed_spread");
    CHECK(f.seeds == static_cast<int>(spread.at("runs").size()));
    // The code holds them rounded to the digits shown: half a unit of the last digit.
    const double mean = spread.at("mean").get<double>();
    CHECK(f.mean == Approx(mean).margin(kind == TestKind::kLwd ? 0.05 : 0.005));
    CHECK(f.seed_sd_percent == Approx(100 * spread.at("relative_sd").get<double>()).margin(0.5));
    double wall_min = 1e300, wall_max = 0;
    for (const json& run : spread.at("runs")) {
      wall_min = std::min(wall_min, run.at("wall_s").get<double>());
      wall_max = std::max(wall_max, run.at("wall_s").get<double>());
    }
    CHECK(f.wall_s_min == Approx(wall_min).margin(0.05));
    CHECK(f.wall_s_max == Approx(wall_max).margin(0.05));

    check_error(settle, "settle tol x1.00", headline, f.settle_error_percent,
                f.settle_error_standard_errors);
    check_error(study_output("accuracy-" + test + "-step.json"), "dt x1.00", headline,
                f.step_error_percent, f.step_error_standard_errors);
  }
  // The standard presets' spread: bench/preset-spread.sh's result lines.
  for (const TestKind kind : {TestKind::kLwd, TestKind::kDcp}) {
    const bool lwd = kind == TestKind::kLwd;
    INFO((lwd ? "standard lwd" : "standard dcp"));
    std::ifstream in(std::string(WETBASE_SOURCE_DIR) + "/bench/results/preset-spread/standard-" +
                     (lwd ? "lwd" : "dcp") + ".jsonl");
    REQUIRE(in.good());
    std::vector<double> value, wall;
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '#')
        continue;
      const json r = json::parse(line);
      CHECK(r.at("preset") == "standard");
      value.push_back(r.at(lwd ? "deflection_um" : "dpi_mm_per_blow").get<double>());
      wall.push_back(r.at("wall_s").get<double>());
    }
    REQUIRE(value.size() >= 2);
    const auto f = wetbase::sim::preset_figures(kind, wetbase::sim::Preset::kStandard);
    REQUIRE(f.has_value());
    check_spread(*f, value, wall, lwd ? 0.05 : 0.005);
    // The step and settle ladders at this size (2 seeds per setting).
    const std::string test = lwd ? "lwd" : "dcp";
    check_error(study_output("accuracy-" + test + "-step.json", "accuracy-standard"), "dt x1.00",
                f->quantity, f->step_error_percent, f->step_error_standard_errors);
    check_error(study_output("accuracy-" + test + "-settle.json", "accuracy-standard"),
                "settle tol x1.00", f->quantity, f->settle_error_percent,
                f->settle_error_standard_errors);
  }
  // The report presets: seeds 1..N's Delta or DPI and the wall times of their protocols (the
  // phases before any hold).
  for (const TestKind kind : {TestKind::kLwd, TestKind::kDcp}) {
    const bool lwd = kind == TestKind::kLwd;
    INFO((lwd ? "report lwd" : "report dcp"));
    const auto f = wetbase::sim::preset_figures(kind, wetbase::sim::Preset::kReport);
    REQUIRE(f.has_value());
    std::vector<double> value, wall;
    for (int seed = 1; seed <= f->seeds; ++seed) {
      const json r = study_output(std::string("report-") + (lwd ? "lwd" : "dcp") + "-dry-s" +
                                      std::to_string(seed) + ".json",
                                  "report");
      CHECK(r.at("preset") == "report");
      CHECK(r.at("seed") == seed);
      double protocol_wall_s = 0.0;
      for (const json& p : r.at("phases")) {
        if (wetbase::sim::phase_kind_of_name(p.at("name").get<std::string>()) !=
            wetbase::sim::PhaseKind::kHold)
          protocol_wall_s += p.at("wall_s").get<double>();
      }
      value.push_back(r.at(lwd ? "deflection_um" : "dpi_mm_per_blow").get<double>());
      wall.push_back(protocol_wall_s);
    }
    check_spread(*f, value, wall, lwd ? 0.05 : 0.005);
    CHECK_FALSE(f->source.empty());
  }
  CHECK_FALSE(
      wetbase::sim::preset_figures(TestKind::kLwd, wetbase::sim::Preset::kCustom).has_value());
}

TEST_CASE("Preset figures apply to a preset changed only by the sweep point or the run",
          "[virtual-tests][presets]") {
  using wetbase::service::is_unmodified_preset;
  wetbase::sim::ProcedureDef d = wetbase::sim::procedure_preset(TestKind::kLwd, "quick");
  CHECK(is_unmodified_preset(d));
  d.specimen.seed = 7;
  d.laws.particle_friction = 0.2;
  d.laws.threads = 2;
  d.hold_until_s = 5.0;
  CHECK(is_unmodified_preset(d));
  wetbase::sim::ProcedureDef bigger = d;
  bigger.specimen.particle_count = 340;
  CHECK_FALSE(is_unmodified_preset(bigger));
  wetbase::sim::ProcedureDef finer = d;
  finer.laws.time_step_safety = 0.25;
  CHECK_FALSE(is_unmodified_preset(finer));
  wetbase::sim::ProcedureDef custom = d;
  custom.preset = wetbase::sim::Preset::kCustom;
  CHECK_FALSE(is_unmodified_preset(custom));
}
