#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calib/dem_fit.hpp"
#include "calib/predict.hpp"

namespace wetbase::service {

// Result records (`wetbase lwd|dcp --json` lines) reduced to the fit's inputs. Failed runs and
// runs of laws without a (tau, mu) point (dry, exponential, liquid bridge, composition) are
// skipped; Model III ("hybrid") is the suction law with the point's friction.
struct ResultRecords {
  std::vector<calib::DemRecord> lwd, dcp;
  nlohmann::json used = nlohmann::json::array();  // each record used, with its line and hash
  int skipped = 0;
};
// Throws std::invalid_argument naming source and line for malformed JSON or a record that is
// not a wetbase lwd|dcp record.
ResultRecords parse_result_records(const std::string& jsonl, const std::string& source);

// Where a fit's inputs came from (the fit document's provenance).
struct FitSources {
  std::string results;       // the records' file (or other source name)
  std::string target_table;  // the target table's path
};
// Calibrates each test that has records against the table and returns the fit document
// (`wetbase fit --json`, FIT.json: id, table planes, per test the fit, the forms compared, the
// translation, overlap and domain, provenance and the records used). Throws
// std::invalid_argument when there are no records to fit.
nlohmann::json fit_document(const calib::TablePath& table, const ResultRecords& records,
                            const FitSources& sources);

// One test's part of a fit document as the DEM path of predictions. Throws
// std::invalid_argument for an unknown form or a coefficient count that does not match it,
// nlohmann::json::exception for missing members.
calib::DemPath dem_path_from_json(const nlohmann::json& test_fit);

// Measured LWD deflection and DCP DPI, for the (tau, mu) consistent with both.
struct Measured {
  double deflection_um = 0.0, dpi_mm_per_blow = 0.0;
};
// The prediction document (`wetbase predict --json`): the table's path at (gn, w), with a fit
// document the DEM path of each test it has, and with measurements (and a fit of both tests)
// the consistent (tau, mu) set.
nlohmann::json prediction_document(const calib::TablePath& table, double gn, double w_pct,
                                   const nlohmann::json* fit, std::optional<Measured> measured);

}  // namespace wetbase::service
