#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "sim_core/virtual_tests/accuracy_study.hpp"

namespace wetbase::service {

// The accuracy study as JSON (format 1, docs/accuracy.md): the settings with their errors
// against the reference and the Pareto front, the seed spread. test is "lwd" or "dcp".
nlohmann::json accuracy_study_json(const sim::AccuracyStudySpec& spec,
                                   const sim::AccuracyStudy& study);
// Writes DIR/accuracy-TEST-LADDER.json and .csv (one row a setting) from that document.
void write_accuracy_study_files(const std::string& dir, const sim::AccuracyStudySpec& spec,
                                const nlohmann::json& doc);

}  // namespace wetbase::service
