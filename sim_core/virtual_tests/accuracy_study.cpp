#include "sim_core/virtual_tests/accuracy_study.hpp"

#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>

namespace wetbase::sim {
namespace {

struct LadderName {
  AccuracyLadder ladder;
  const char* name;
};
constexpr LadderName kLadderNames[] = {
    {AccuracyLadder::kQuick, "quick"},     {AccuracyLadder::kStep, "step"},
    {AccuracyLadder::kSettle, "settle"},   {AccuracyLadder::kSize, "size"},
    {AccuracyLadder::kHistory, "history"}, {AccuracyLadder::kCi, "ci"}};

// The knobs, one at a time against the preset: the step as a fraction of the automatic one
// (the finest, 0.25, is the reference), the neighbour skin, the settle tolerance (the report's
// 1 mm/s and 1 mm/s^2, looser and tighter), the loose start (tall suspension vs compact), the
// tangential history (rotated, PFC, the reference, against summed, DEMP-3D) and the specimen
// size (sim::scale_specimen; the largest is the reference).
AccuracySetting step(double f) {
  return {"dt x" + std::to_string(f).substr(0, 4), "time_step_safety", f,
          [f](ProcedureDef& d) { d.laws.time_step_safety = f; }};
}
AccuracySetting skin(double f) {
  return {"skin " + std::to_string(f).substr(0, 4) + " r_min", "skin_fraction_of_min_radius", f,
          [f](ProcedureDef& d) { d.laws.skin_fraction_of_min_radius = f; }};
}
AccuracySetting settle(double f) {
  return {"settle tol x" + std::to_string(f).substr(0, 4), "settle_tolerance_factor", f,
          [f](ProcedureDef& d) {
            d.settle.height_rate_tol_m_per_s *= f;
            d.settle.speed_rate_tol_m_per_s2 *= f;
          }};
}
AccuracySetting start(double solid_fraction) {
  return {"start solid fraction " + std::to_string(solid_fraction).substr(0, 4),
          "start_solid_fraction", solid_fraction,
          [solid_fraction](ProcedureDef& d) { d.specimen.start_solid_fraction = solid_fraction; }};
}
AccuracySetting history(TangentialHistory h) {
  const bool summed = h == TangentialHistory::kSummed;
  return {summed ? "history summed (DEMP-3D)" : "history rotated (PFC)", "tangential_history",
          summed ? 1.0 : 0.0, [h](ProcedureDef& d) { d.laws.tangential_history = h; }};
}
AccuracySetting size(double s) {
  return {"size x" + std::to_string(s).substr(0, 4) + " (particles x" +
              std::to_string(s * s * s).substr(0, 4) + ")",
          "specimen_scale", s, [s](ProcedureDef& d) { scale_specimen(d, s); }};
}

AccuracyOutcome run_one(const ProcedureDef& def, const std::string& cache_dir) {
  RunControl control;
  control.cache_dir = cache_dir;
  AccuracyOutcome o;
  const auto begin = std::chrono::steady_clock::now();
  try {
    const TestResult r = run_procedure(def, control);
    o.value = def.kind == TestKind::kLwd ? r.deflection_um : r.dpi_mm_per_blow;
    o.modulus_MPa = r.modulus_MPa;
    o.solid_fraction = r.solid_fraction;
    o.fill_height_mm = r.fill_height_mm;
  } catch (const std::exception& e) {
    o.error = e.what();  // an unstable setting is a result of the study, not its end
  }
  o.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  return o;
}

// Runs each definition once per key.
class RunOnce {
 public:
  explicit RunOnce(const AccuracyStudySpec& spec) : spec_(spec) {}
  AccuracyOutcome operator()(const ProcedureDef& def) {
    if (!spec_.run_key)
      return run_one(def, spec_.cache_dir);
    const std::string key = spec_.run_key(def);
    if (const auto hit = finished_.find(key); hit != finished_.end()) {
      ++reused_;
      return hit->second;
    }
    return finished_[key] = run_one(def, spec_.cache_dir);
  }
  int reused() const { return reused_; }

 private:
  const AccuracyStudySpec& spec_;
  std::map<std::string, AccuracyOutcome> finished_;
  int reused_ = 0;
};

ProcedureDef with_seed(const ProcedureDef& base, int k) {
  ProcedureDef def = base;
  def.specimen.seed = base.specimen.seed + static_cast<std::uint64_t>(k);
  return def;
}

AccuracyRow setting_row(const AccuracyStudySpec& spec, const AccuracySetting& s, RunOnce& run) {
  std::vector<AccuracyOutcome> runs;
  for (int k = 0; k < spec.seeds_per_setting; ++k) {
    ProcedureDef def = spec.base;
    s.apply(def);
    def.specimen.seed = spec.base.specimen.seed + static_cast<std::uint64_t>(k);
    runs.push_back(run(def));
  }
  AccuracyRow row{s, average_outcomes(runs)};
  if (spec.on_setting)
    spec.on_setting(s, row.outcome);
  return row;
}

// Errors against the first row, then the front of |value error| against wall time.
void score_rows(std::vector<AccuracyRow>& rows) {
  const AccuracyOutcome ref = rows.front().outcome;
  std::vector<double> cost, error;
  for (AccuracyRow& r : rows) {
    r.value_error = relative_error(r.outcome.value, ref.value);
    r.modulus_error = relative_error(r.outcome.modulus_MPa, ref.modulus_MPa);
    r.solid_fraction_error = relative_error(r.outcome.solid_fraction, ref.solid_fraction);
    r.fill_height_error = relative_error(r.outcome.fill_height_mm, ref.fill_height_mm);
    cost.push_back(r.outcome.wall_s);
    error.push_back(std::abs(r.value_error));
  }
  const std::vector<bool> front = pareto_front(cost, error);
  for (std::size_t k = 0; k < rows.size(); ++k)
    rows[k].pareto = front[k];
}

}  // namespace

std::optional<AccuracyLadder> parse_accuracy_ladder(std::string_view name) {
  for (const LadderName& l : kLadderNames) {
    if (name == l.name)
      return l.ladder;
  }
  return std::nullopt;
}

const char* accuracy_ladder_name(AccuracyLadder ladder) {
  for (const LadderName& l : kLadderNames) {
    if (l.ladder == ladder)
      return l.name;
  }
  return "?";
}

std::vector<AccuracySetting> accuracy_ladder(AccuracyLadder ladder, const ProcedureDef& base) {
  // The other loose start: tall suspension (the report's) for a compact preset, and back.
  const AccuracySetting other_start = start(base.specimen.start_solid_fraction >= 0.2 ? 0.1 : 0.3);
  switch (ladder) {
    case AccuracyLadder::kSettle:
      // The settle tolerance and the loose start alone, the tightest tolerance as the reference
      // (for replicate seeds of the knobs that cost little).
      return {settle(0.5), settle(1.0), settle(2.0), other_start};
    case AccuracyLadder::kSize:
      return {size(2.0), size(std::cbrt(4.0)), size(std::cbrt(2.0)), size(1.0)};
    case AccuracyLadder::kHistory:
      return {history(TangentialHistory::kRotated), history(TangentialHistory::kSummed)};
    case AccuracyLadder::kCi:
      return {step(0.5), step(1.0)};
    case AccuracyLadder::kStep:
      return {step(0.25), step(0.5), step(1.0), step(2.0)};
    case AccuracyLadder::kQuick:
      return {step(0.25), step(0.5),   step(1.0),   step(2.0),  skin(0.2),
              skin(0.8),  settle(0.5), settle(2.0), other_start};
  }
  throw std::invalid_argument("unknown accuracy ladder");
}

AccuracyOutcome average_outcomes(const std::vector<AccuracyOutcome>& runs) {
  AccuracyOutcome mean;
  mean.value = mean.modulus_MPa = mean.solid_fraction = mean.fill_height_mm = mean.wall_s = 0.0;
  int ok = 0;
  for (const AccuracyOutcome& o : runs) {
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
    for (const AccuracyOutcome& o : runs) {
      if (o.error.empty())
        var += (o.value - mean.value) * (o.value - mean.value);
    }
    mean.value_sd = std::sqrt(var / (ok - 1));
  }
  return mean;
}

double relative_error(double got, double reference) {
  return std::isfinite(got) && std::isfinite(reference) && reference != 0.0
             ? (got - reference) / std::abs(reference)
             : NAN;
}

std::vector<bool> pareto_front(const std::vector<double>& cost, const std::vector<double>& error) {
  const std::size_t n = cost.size();
  std::vector<bool> front(n, false);
  const auto valid = [&](std::size_t k) {
    return std::isfinite(cost[k]) && std::isfinite(error[k]);
  };
  for (std::size_t k = 0; k < n; ++k) {
    if (!valid(k))
      continue;
    bool dominated = false;
    for (std::size_t j = 0; j < n && !dominated; ++j) {
      dominated = j != k && valid(j) && cost[j] <= cost[k] && error[j] <= error[k] &&
                  (cost[j] < cost[k] || error[j] < error[k]);
    }
    front[k] = !dominated;
  }
  return front;
}

AccuracyStudy run_accuracy_study(const AccuracyStudySpec& spec) {
  AccuracyStudy study;
  RunOnce run(spec);
  for (const AccuracySetting& s : accuracy_ladder(spec.ladder, spec.base))
    study.rows.push_back(setting_row(spec, s, run));
  score_rows(study.rows);
  for (int k = 0; k < spec.seeds; ++k) {
    const ProcedureDef def = with_seed(spec.base, k);
    study.seeds.push_back(def.specimen.seed);
    study.replicates.push_back(run(def));
    if (spec.on_seed)
      spec.on_seed(def.specimen.seed, study.replicates.back());
  }
  study.spread = average_outcomes(study.replicates);  // the same mean and sd as a setting's
  study.reused_runs = run.reused();
  return study;
}

}  // namespace wetbase::sim
