#pragma once

#include <cstddef>
#include <vector>

#include "calib/dem_fit.hpp"
#include "calib/predict.hpp"
#include "calib/translation.hpp"

namespace wetbase::calib {

// A calibration of one test from its result records (report chapter 8): the DEM fit forms
// compared by leave-one-out error, the translation fitted to the report's form over the
// records' overlap region, and the sweep's domain (which predictions must not leave silently).
struct TestCalibration {
  DemForm test = DemForm::kLwd;
  std::vector<FitForm> forms;           // the report's form (eq 24 or 31) first
  std::vector<FormFit> forms_compared;  // their fits, in the same order
  std::size_t best = 0;                 // the smallest leave-one-out error
  TranslationFit translation;           // of forms_compared.front(), the report's form
  Overlap overlap;                      // the records' suctions and frictions, section 8.1
  double tau_min_kPa = 0.0, tau_max_kPa = 0.0, mu_min = 0.0, mu_max = 0.0;
  const FormFit& chosen() const { return forms_compared[best]; }
};

// Fits the report's form for the test and the quadratic surrogate (left out when there are too
// few records for it), then the translation against the table's plane. Throws
// std::invalid_argument when the report's form cannot be fitted (see fit_form) and what
// fit_translation throws.
TestCalibration calibrate_test(const TablePath& table, DemForm test,
                               const std::vector<DemRecord>& records);

// The DEM path for predictions from a calibration (the chosen form, the translation, the
// domain).
DemPath dem_path(const TestCalibration& c);

}  // namespace wetbase::calib
