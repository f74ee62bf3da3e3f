#pragma once

#include <string>
#include <vector>

#include "calib/dem_fit.hpp"
#include "calib/targets.hpp"
#include "calib/translation.hpp"

namespace wetbase::calib {

// The target table's planes (eqs 23, 30 refitted to the table) and its domain.
struct TablePath {
  std::string table;  // the table's file name
  LwdDevice device;
  PlaneFit deflection, dpi;
  double gn_min = 0.0, gn_max = 0.0, w_min_pct = 0.0, w_max_pct = 0.0;
};
TablePath table_path(const TargetTable& table);

// The calibrated DEM path for one test: the fitted DEM surface (the form with the smaller
// leave-one-out error), the transfer and maps fitted over the overlap, and the sweep domain.
struct DemPath {
  FitForm form;
  FormFit fit;
  TranslationFit translation;
  double tau_min_kPa = 0.0, tau_max_kPa = 0.0, mu_min = 0.0, mu_max = 0.0;
};

struct Validity {
  bool inside = true;
  std::string note;  // "inside the calibrated domain" or how far outside, per input
};

struct PathValue {
  double value = 0.0;         // deflection (um) or DPI (mm/blow)
  double residual_rms = 0.0;  // of the fit behind it
  double leave_one_out_rms = 0.0;
  Validity validity;
  double tau_kPa = 0.0, mu = 0.0;  // DEM path: the model parameters used
};

PathValue predict_table(const TablePath& t, bool dpi, double gn, double w_pct);
// Throws std::domain_error when GN or moisture has no model parameter (maps' range).
PathValue predict_dem(const DemPath& d, double gn, double w_pct);

// predict_dem, or why the DEM path has no value there (the maps' range).
struct DemPrediction {
  bool available = false;
  std::string reason;  // when not available
  PathValue value;
};
DemPrediction try_predict_dem(const DemPath& d, double gn, double w_pct);

// The inverse: every (tau, mu) of a grid over the sweep domain (n x n, ln tau and mu uniform)
// whose predicted deflection and DPI both lie within the tolerances of the measured ones.
struct InversePoint {
  double tau_kPa, mu, deflection_um, dpi_mm_per_blow;
};
std::vector<InversePoint> consistent_parameters(const DemPath& lwd, const DemPath& dcp,
                                                double deflection_um, double deflection_tol_um,
                                                double dpi_mm_per_blow, double dpi_tol,
                                                int grid = 60);

// consistent_parameters at the tolerances the fits justify: each DEM fit's leave-one-out
// error after the transfer (calibration is not unique: the set, not a point).
struct ConsistentSet {
  double deflection_tol_um = 0.0, dpi_tol_mm_per_blow = 0.0;
  std::vector<InversePoint> points;
};
ConsistentSet consistent_set(const DemPath& lwd, const DemPath& dcp, double deflection_um,
                             double dpi_mm_per_blow);

}  // namespace wetbase::calib
