#include "service/calib_json.hpp"

#include <sstream>
#include <stdexcept>

#include "calib/calibration.hpp"
#include "service/summary.hpp"
#include "sim_core/hash.hpp"

namespace wetbase::service {
namespace {

using nlohmann::json;

// The record's test, by its name in the record ("lwd" | "dcp").
std::optional<calib::DemForm> test_named(const std::string& name) {
  static const std::pair<const char*, calib::DemForm> kTests[] = {{"lwd", calib::DemForm::kLwd},
                                                                  {"dcp", calib::DemForm::kDcp}};
  for (const auto& [n, form] : kTests) {
    if (name == n)
      return form;
  }
  return std::nullopt;
}

// Whether runs of the moisture model (as the record names it) sit at a (tau, mu) point.
bool model_has_suction_point(const std::string& model) {
  static const char* const kSuctionModels[] = {"suction", "hybrid"};
  for (const char* m : kSuctionModels) {
    if (model == m)
      return true;
  }
  return false;
}

const char* test_name(calib::DemForm test) {
  return test == calib::DemForm::kLwd ? "lwd" : "dcp";
}
const char* value_key(calib::DemForm test) {
  return test == calib::DemForm::kLwd ? "deflection_um" : "dpi_mm_per_blow";
}

calib::FitForm form_named(const std::string& name) {
  for (const calib::FitForm& f :
       {calib::report_lwd_form(), calib::report_dcp_form(), calib::quadratic_surrogate_form()}) {
    if (f.name == name)
      return f;
  }
  throw std::invalid_argument("fit file: unknown form '" + name + "'");
}

json plane_json(const calib::PlaneFit& f) {
  return {{"a", f.plane.a},
          {"b", f.plane.b},
          {"c", f.plane.c},
          {"form", "a + b (GN - 3) + c (w - 5)"},
          {"r_squared", f.r_squared},
          {"residual_rms", f.residual_rms},
          {"leave_one_out_rms", f.leave_one_out_rms},
          {"cells", f.cells_used}};
}

json form_fit_json(const calib::FormFit& f) {
  return {{"form", f.form},
          {"terms", f.terms},
          {"coefficients", f.coefficients},
          {"standard_errors", f.standard_errors},
          {"r_squared", f.r_squared},
          {"residual_rms", f.residual_rms},
          {"leave_one_out_rms", f.leave_one_out_rms},
          {"records", f.records},
          {"residuals", f.residuals}};
}

json translation_json(const calib::TranslationFit& t) {
  return {{"scale", t.transfer.scale},
          {"offset", t.transfer.offset},
          {"gn_of_mu", {{"gn0", t.maps.gn0}, {"gn1", t.maps.gn1}, {"form", "gn0 + gn1 / mu^2"}}},
          {"moisture_of_tau",
           {{"w0", t.maps.w0},
            {"w1", t.maps.w1},
            {"w2", t.maps.w2},
            {"form", "w0 + w1 / tau + w2 ln(1/tau), tau in kPa, w in %"}}},
          {"mismatch_rms", t.mismatch_rms},
          {"overlap_rms", t.overlap_rms},
          {"algorithm", t.algorithm},
          {"evaluations", t.evaluations}};
}

json calibration_json(const calib::TestCalibration& c) {
  json compared = json::array();
  for (const calib::FormFit& f : c.forms_compared)
    compared.push_back(form_fit_json(f));
  return {{"fit", form_fit_json(c.chosen())},
          {"forms_compared", compared},
          {"chosen_by", "smallest leave-one-out error"},
          {"translation", translation_json(c.translation)},
          {"translation_surface", c.forms_compared.front().form},
          {"overlap",
           {{"gn", {c.overlap.gn_low, c.overlap.gn_high}},
            {"moisture_pct", {c.overlap.w_low_pct, c.overlap.w_high_pct}}}},
          {"domain",
           {{"suction_kPa", {c.tau_min_kPa, c.tau_max_kPa}}, {"friction", {c.mu_min, c.mu_max}}}}};
}

// One line of a results file: appended to records, or counted as skipped.
void add_record(const json& r, const std::string& where, int line_no, ResultRecords& records) {
  if (r.contains("error") || !model_has_suction_point(r.value("moisture_model", ""))) {
    ++records.skipped;
    return;
  }
  const std::optional<calib::DemForm> test = test_named(r.value("test", ""));
  const char* key = value_key(test.value_or(calib::DemForm::kDcp));
  if (!test || !r.contains(key) || !r.contains("suction_kPa") || !r.contains("friction")) {
    throw std::invalid_argument(where +
                                ": not a wetbase lwd|dcp --json record (test, suction_kPa, "
                                "friction and " +
                                key + " needed)");
  }
  (*test == calib::DemForm::kLwd ? records.lwd : records.dcp)
      .push_back({r.at("suction_kPa").get<double>(), r.at("friction").get<double>(),
                  r.at(key).get<double>(), r.value("seed", 0LL)});
  records.used.push_back({{"line", line_no},
                          {"test", test_name(*test)},
                          {"suction_kPa", r.at("suction_kPa")},
                          {"friction", r.at("friction")},
                          {key, r.at(key)},
                          {"seed", r.value("seed", 0LL)},
                          {"state_hash", r.value("state_hash", "")}});
}

}  // namespace

ResultRecords parse_result_records(const std::string& jsonl, const std::string& source) {
  ResultRecords records;
  std::istringstream in(jsonl);
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    if (line.find_first_not_of(" \t\r") == std::string::npos)
      continue;
    const std::string where = source + ":" + std::to_string(line_no);
    json r;
    try {
      r = json::parse(line);
    } catch (const json::exception& e) {
      throw std::invalid_argument(where + ": malformed JSON: " + e.what());
    }
    add_record(r, where, line_no, records);
  }
  return records;
}

json fit_document(const calib::TablePath& table, const ResultRecords& records,
                  const FitSources& sources) {
  json fit;
  fit["table"] = {{"name", table.table},
                  {"deflection_um", plane_json(table.deflection)},
                  {"dpi_mm_per_blow", plane_json(table.dpi)}};
  // The id hashes the table and each test's chosen coefficients, DCP first (the first format's
  // order, so that the ids of existing fits stay).
  std::string fingerprint = table.table;
  for (const calib::DemForm test : {calib::DemForm::kDcp, calib::DemForm::kLwd}) {
    const std::vector<calib::DemRecord>& recs =
        test == calib::DemForm::kLwd ? records.lwd : records.dcp;
    if (recs.empty())
      continue;
    const calib::TestCalibration c = calib::calibrate_test(table, test, recs);
    fit[test_name(test)] = calibration_json(c);
    fingerprint += test_name(test) + std::to_string(recs.size());
    for (double coefficient : c.chosen().coefficients)
      fingerprint += std::to_string(coefficient);
  }
  if (records.lwd.empty() && records.dcp.empty())
    throw std::invalid_argument(sources.results + ": no suction-model records to fit");
  sim::Fnv1a h;
  h.text(fingerprint);
  fit["id"] = "fit-" + hex64(h.h).substr(0, 12);
  fit["provenance"] = {{"results", sources.results},
                       {"records_used", records.used.size()},
                       {"records_skipped", records.skipped},
                       {"target_table", sources.target_table}};
  fit["data"] = records.used;
  return fit;
}

calib::DemPath dem_path_from_json(const json& j) {
  calib::DemPath d;
  d.form = form_named(j.at("fit").at("form").get<std::string>());
  const json& f = j.at("fit");
  d.fit.form = d.form.name;
  d.fit.coefficients = f.at("coefficients").get<std::vector<double>>();
  d.fit.residual_rms = f.at("residual_rms").get<double>();
  d.fit.leave_one_out_rms = f.at("leave_one_out_rms").get<double>();
  if (d.fit.coefficients.size() != d.form.basis.size())
    throw std::invalid_argument("fit file: coefficient count does not match the form");
  const json& t = j.at("translation");
  d.translation.transfer = {t.at("scale").get<double>(), t.at("offset").get<double>()};
  d.translation.maps = {t.at("gn_of_mu").at("gn0").get<double>(),
                        t.at("gn_of_mu").at("gn1").get<double>(),
                        t.at("moisture_of_tau").at("w0").get<double>(),
                        t.at("moisture_of_tau").at("w1").get<double>(),
                        t.at("moisture_of_tau").at("w2").get<double>()};
  const json& dom = j.at("domain");
  d.tau_min_kPa = dom.at("suction_kPa").at(0).get<double>();
  d.tau_max_kPa = dom.at("suction_kPa").at(1).get<double>();
  d.mu_min = dom.at("friction").at(0).get<double>();
  d.mu_max = dom.at("friction").at(1).get<double>();
  return d;
}

namespace {

json table_prediction_json(const calib::TablePath& tp, double gn, double w) {
  const calib::PathValue d = calib::predict_table(tp, false, gn, w);
  const calib::PathValue p = calib::predict_table(tp, true, gn, w);
  return {{"target_table", tp.table},
          {"lwd",
           {{"deflection_um", d.value},
            {"modulus_MPa", tp.device.modulus_MPa(d.value)},
            {"residual_rms_um", d.residual_rms},
            {"leave_one_out_rms_um", d.leave_one_out_rms}}},
          {"dcp",
           {{"dpi_mm_per_blow", p.value},
            {"residual_rms_mm_per_blow", p.residual_rms},
            {"leave_one_out_rms_mm_per_blow", p.leave_one_out_rms}}},
          {"inside", d.validity.inside},
          {"validity", d.validity.note}};
}

json dem_prediction_json(const calib::TablePath& tp, calib::DemForm test, const json& test_fit,
                         double gn, double w) {
  const calib::DemPrediction p = calib::try_predict_dem(dem_path_from_json(test_fit), gn, w);
  if (!p.available)
    return {{"available", false}, {"reason", p.reason}};
  const calib::PathValue& v = p.value;
  json r = {{"suction_kPa", v.tau_kPa},       {"friction", v.mu},
            {"residual_rms", v.residual_rms}, {"leave_one_out_rms", v.leave_one_out_rms},
            {"inside", v.validity.inside},    {"validity", v.validity.note}};
  r[value_key(test)] = v.value;
  if (test == calib::DemForm::kLwd)
    r["modulus_MPa"] = tp.device.modulus_MPa(v.value);
  return r;
}

json consistent_json(const json& fit, const Measured& m) {
  const calib::ConsistentSet set =
      calib::consistent_set(dem_path_from_json(fit.at("lwd")), dem_path_from_json(fit.at("dcp")),
                            m.deflection_um, m.dpi_mm_per_blow);
  json points = json::array();
  for (const calib::InversePoint& q : set.points) {
    points.push_back({{"suction_kPa", q.tau_kPa},
                      {"friction", q.mu},
                      {"deflection_um", q.deflection_um},
                      {"dpi_mm_per_blow", q.dpi_mm_per_blow}});
  }
  return {{"measured_deflection_um", m.deflection_um},
          {"measured_dpi_mm_per_blow", m.dpi_mm_per_blow},
          {"tolerance_deflection_um", set.deflection_tol_um},
          {"tolerance_dpi_mm_per_blow", set.dpi_tol_mm_per_blow},
          {"grid", "60 x 60 over the sweep domain"},
          {"points", points}};
}

}  // namespace

json prediction_document(const calib::TablePath& tp, double gn, double w, const json* fit,
                         std::optional<Measured> measured) {
  json out = {{"gn", gn}, {"moisture_pct", w}};
  out["table"] = table_prediction_json(tp, gn, w);
  if (fit == nullptr) {
    out["dem"] = {{"available", false}, {"reason", "no --fit given: the target table alone"}};
    return out;
  }
  json dem = {{"available", true}, {"fit_id", fit->at("id")}};
  for (const calib::DemForm test : {calib::DemForm::kLwd, calib::DemForm::kDcp}) {
    dem[test_name(test)] =
        fit->contains(test_name(test))
            ? dem_prediction_json(tp, test, fit->at(test_name(test)), gn, w)
            : json{{"available", false}, {"reason", "the fit has no records of this test"}};
  }
  out["dem"] = dem;
  if (measured && fit->contains("lwd") && fit->contains("dcp"))
    out["consistent_parameters"] = consistent_json(*fit, *measured);
  return out;
}

}  // namespace wetbase::service
