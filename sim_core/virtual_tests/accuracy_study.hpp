#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sim_core/virtual_tests/procedures.hpp"

namespace wetbase::sim {

// The accuracy study (`wetbase study accuracy`, docs/accuracy.md): one LWD or DCP definition at
// a ladder of numerical settings, each setting's result and wall time against the finest
// setting, beside the seed-to-seed spread at the definition's own setting.

// The ladders: "quick" (step, skin, settle tolerance and loose start), "step", "settle",
// "size", "history" (rotated against summed tangential history) and "ci" (two steps, for the
// tests).
enum class AccuracyLadder { kQuick, kStep, kSettle, kSize, kHistory, kCi };
// The ladder called name, std::nullopt for any other name.
std::optional<AccuracyLadder> parse_accuracy_ladder(std::string_view name);
const char* accuracy_ladder_name(AccuracyLadder ladder);

// One rung: a knob of the definition set to a value.
struct AccuracySetting {
  std::string name;  // row label, e.g. "dt x0.50"
  std::string knob;  // the field it changes, e.g. "time_step_safety"
  double value = 0;  // the knob's value
  std::function<void(ProcedureDef&)> apply;
};
// The ladder's settings for base; the first is the reference (the finest).
std::vector<AccuracySetting> accuracy_ladder(AccuracyLadder ladder, const ProcedureDef& base);

// What one setting (or one seed) measured.
struct AccuracyOutcome {
  double value = NAN;  // Delta (um) or DPI (mm/blow)
  double modulus_MPa = NAN, solid_fraction = NAN, fill_height_mm = NAN;
  double wall_s = NAN;    // includes the dry drop: each step size settles its own specimen
  std::string error;      // why the run failed; empty when it did not
  double value_sd = NAN;  // over the replicate seeds of a setting (NaN for one seed)
  int replicates = 1;     // runs that finished
};
// Mean of each quantity over the replicate runs of one setting (failed runs left out; the
// setting fails when all of them do), and the standard deviation of the headline value.
AccuracyOutcome average_outcomes(const std::vector<AccuracyOutcome>& runs);

// (got - reference) / |reference|; NaN when either is not finite or the reference is 0.
double relative_error(double got, double reference);

// Pareto front of (cost, error) points, both to be small: true where no other point is at
// least as good in both and better in one. A NaN point (a failed run) is never on the front
// and dominates nothing.
std::vector<bool> pareto_front(const std::vector<double>& cost, const std::vector<double>& error);

struct AccuracyStudySpec {
  ProcedureDef base;
  AccuracyLadder ladder = AccuracyLadder::kQuick;
  int seeds = 5;              // replicate seeds at the base setting (the spread)
  int seeds_per_setting = 1;  // replicate seeds averaged per setting
  std::string cache_dir;      // the specimen cache
  // Runs with equal keys run once (the ladder's base row and the seed spread share runs, and a
  // run of the report size takes hours). The service passes the definition's canonical JSON;
  // without a key every run runs.
  std::function<std::string(const ProcedureDef&)> run_key;
  // Told as each setting and each seed finishes (progress lines).
  std::function<void(const AccuracySetting&, const AccuracyOutcome&)> on_setting;
  std::function<void(std::uint64_t seed, const AccuracyOutcome&)> on_seed;
};

struct AccuracyRow {
  AccuracySetting setting;
  AccuracyOutcome outcome;
  // Relative errors against the reference row (NaN where undefined).
  double value_error = NAN, modulus_error = NAN, solid_fraction_error = NAN,
         fill_height_error = NAN;
  bool pareto = false;  // on the front of |value_error| against wall time
};

struct AccuracyStudy {
  std::vector<AccuracyRow> rows;  // rows.front() is the reference
  std::vector<std::uint64_t> seeds;
  std::vector<AccuracyOutcome> replicates;  // one per seed
  AccuracyOutcome spread;                   // their mean and standard deviation
  int reused_runs = 0;                      // runs answered by an equal key
};

// Runs the study. A setting that fails (an unstable step) is a row with its error, not the
// end of the study.
AccuracyStudy run_accuracy_study(const AccuracyStudySpec& spec);

}  // namespace wetbase::sim
