#include "service/study_json.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "service/summary.hpp"

namespace wetbase::service {
namespace {

using nlohmann::json;

const char* value_name(sim::TestKind kind) {
  return kind == sim::TestKind::kLwd ? "deflection_um" : "dpi_mm_per_blow";
}

json setting_json(const sim::AccuracyRow& r, const char* value) {
  const sim::AccuracyOutcome& o = r.outcome;
  json row = {{"name", r.setting.name},
              {"knob", r.setting.knob},
              {"value", r.setting.value},
              {"wall_s", o.wall_s},
              {"replicates", o.replicates},
              {value, number_or_null(o.value)},
              {std::string(value) + "_sd", number_or_null(o.value_sd)},
              {"solid_fraction", number_or_null(o.solid_fraction)},
              {"fill_height_mm", number_or_null(o.fill_height_mm)},
              {"errors",
               {{value, number_or_null(r.value_error)},
                {"solid_fraction", number_or_null(r.solid_fraction_error)},
                {"fill_height_mm", number_or_null(r.fill_height_error)}}}};
  return row;
}

json seed_spread_json(const sim::AccuracyStudy& study, const char* value) {
  json runs = json::array();
  for (std::size_t k = 0; k < study.replicates.size(); ++k) {
    runs.push_back({{"seed", study.seeds[k]},
                    {value, number_or_null(study.replicates[k].value)},
                    {"solid_fraction", number_or_null(study.replicates[k].solid_fraction)},
                    {"wall_s", study.replicates[k].wall_s}});
  }
  const double mean = study.spread.value, sd = study.spread.value_sd;
  return {{"setting", "preset (dt x1)"},
          {"runs", runs},
          {"mean", number_or_null(mean)},
          {"sd", number_or_null(sd)},
          {"relative_sd", number_or_null(sd / std::abs(mean))}};
}

}  // namespace

json accuracy_study_json(const sim::AccuracyStudySpec& spec, const sim::AccuracyStudy& study) {
  const bool lwd = spec.base.kind == sim::TestKind::kLwd;
  const char* value = value_name(spec.base.kind);
  json rows = json::array();
  for (const sim::AccuracyRow& r : study.rows) {
    json row = setting_json(r, value);
    if (lwd) {
      row["modulus_MPa"] = number_or_null(r.outcome.modulus_MPa);
      row["errors"]["modulus_MPa"] = number_or_null(r.modulus_error);
    }
    if (!r.outcome.error.empty())
      row["failure"] = r.outcome.error;
    row["pareto"] = r.pareto;
    rows.push_back(row);
  }
  return {{"study", "accuracy"},
          {"format", 1},
          {"test", lwd ? "lwd" : "dcp"},
          {"preset", sim::preset_name(spec.base.preset)},
          {"ladder", sim::accuracy_ladder_name(spec.ladder)},
          {"seeds_per_setting", spec.seeds_per_setting},
          {"reused_runs", study.reused_runs},
          {"reference", study.rows.front().setting.name},
          {"settings", rows},
          {"seed_spread", seed_spread_json(study, value)}};
}

void write_accuracy_study_files(const std::string& dir, const sim::AccuracyStudySpec& spec,
                                const json& doc) {
  std::filesystem::create_directories(dir);
  const std::string value = value_name(spec.base.kind);
  const std::string stem = dir + "/accuracy-" + doc["test"].get<std::string>() + "-" +
                           sim::accuracy_ladder_name(spec.ladder);
  std::ofstream(stem + ".json") << doc.dump(2) << "\n";
  std::ofstream csv(stem + ".csv");
  csv << "name,knob,value,wall_s,replicates," << value << "," << value << "_sd,error_" << value
      << ",solid_fraction,error_solid_fraction,fill_height_mm,error_fill_height_mm,pareto\n";
  const auto cell = [](const json& v) { return v.is_null() ? std::string() : v.dump(); };
  for (const json& r : doc["settings"]) {
    csv << r["name"].get<std::string>() << ',' << r["knob"].get<std::string>() << ',' << r["value"]
        << ',' << r["wall_s"] << ',' << r["replicates"] << ',' << cell(r[value]) << ','
        << cell(r[value + "_sd"]) << ',' << cell(r["errors"][value]) << ','
        << cell(r["solid_fraction"]) << ',' << cell(r["errors"]["solid_fraction"]) << ','
        << cell(r["fill_height_mm"]) << ',' << cell(r["errors"]["fill_height_mm"]) << ','
        << (r["pareto"].get<bool>() ? 1 : 0) << '\n';
  }
}

}  // namespace wetbase::service
