#include "calib/calibration.hpp"

#include <algorithm>
#include <stdexcept>

namespace wetbase::calib {

TestCalibration calibrate_test(const TablePath& table, DemForm test,
                               const std::vector<DemRecord>& records) {
  const bool lwd = test == DemForm::kLwd;
  TestCalibration c;
  c.test = test;
  c.forms = {lwd ? report_lwd_form() : report_dcp_form(), quadratic_surrogate_form()};
  try {
    c.best = best_form(c.forms, records, c.forms_compared);
  } catch (const std::invalid_argument&) {
    c.forms.resize(1);  // too few records for the surrogate
    c.forms_compared = {fit_form(c.forms[0], records)};
    c.best = 0;
  }
  for (const DemRecord& r : records) {
    c.overlap.tau_kPa.push_back(r.tau_kPa);
    c.overlap.mu.push_back(r.mu);
  }
  c.translation = fit_translation(lwd ? table.deflection.plane : table.dpi.plane,
                                  surface_of(c.forms_compared.front(), test), c.overlap);
  const auto [tau_lo, tau_hi] =
      std::minmax_element(c.overlap.tau_kPa.begin(), c.overlap.tau_kPa.end());
  const auto [mu_lo, mu_hi] = std::minmax_element(c.overlap.mu.begin(), c.overlap.mu.end());
  c.tau_min_kPa = *tau_lo;
  c.tau_max_kPa = *tau_hi;
  c.mu_min = *mu_lo;
  c.mu_max = *mu_hi;
  return c;
}

DemPath dem_path(const TestCalibration& c) {
  DemPath d;
  d.form = c.forms[c.best];
  d.fit = c.chosen();
  d.translation = c.translation;
  d.tau_min_kPa = c.tau_min_kPa;
  d.tau_max_kPa = c.tau_max_kPa;
  d.mu_min = c.mu_min;
  d.mu_max = c.mu_max;
  return d;
}

}  // namespace wetbase::calib
