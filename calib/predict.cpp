#include "calib/predict.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace wetbase::calib {

namespace {

// "GN 6.4 is 0.6 above the table's 3.05-5.8" style notes, empty when inside.
std::string outside(const char* name, double v, double lo, double hi) {
  char line[128];
  if (v < lo)
    std::snprintf(line, sizeof line, "%s %.4g is %.3g below the range %.4g-%.4g", name, v, lo - v,
                  lo, hi);
  else if (v > hi)
    std::snprintf(line, sizeof line, "%s %.4g is %.3g above the range %.4g-%.4g", name, v, v - hi,
                  lo, hi);
  else
    return "";
  return line;
}

Validity validity_of(const std::vector<std::string>& notes) {
  Validity v;
  for (const std::string& n : notes) {
    if (n.empty())
      continue;
    v.inside = false;
    v.note += (v.note.empty() ? "" : "; ") + n;
  }
  if (v.inside)
    v.note = "inside the calibrated domain";
  else
    v.note = "extrapolated: " + v.note;
  return v;
}

}  // namespace

TablePath table_path(const TargetTable& table) {
  TablePath t;
  t.table = table.name;
  t.device = table.device;
  t.deflection = fit_target_plane(table, TargetQuantity::kDeflection);
  t.dpi = fit_target_plane(table, TargetQuantity::kDpi);
  t.gn_min = t.w_min_pct = 1e300;
  t.gn_max = t.w_max_pct = -1e300;
  for (const TargetCell& c : table.cells) {
    t.gn_min = std::min(t.gn_min, c.gn_min);
    t.gn_max = std::max(t.gn_max, c.gn_max);
    t.w_min_pct = std::min(t.w_min_pct, c.moisture_min_pct);
    t.w_max_pct = std::max(t.w_max_pct, c.moisture_max_pct);
  }
  return t;
}

PathValue predict_table(const TablePath& t, bool dpi, double gn, double w_pct) {
  const PlaneFit& f = dpi ? t.dpi : t.deflection;
  PathValue out;
  out.value = f.plane.at(gn, w_pct);
  out.residual_rms = f.residual_rms;
  out.leave_one_out_rms = f.leave_one_out_rms;
  out.validity = validity_of({outside("GN", gn, t.gn_min, t.gn_max),
                              outside("moisture %", w_pct, t.w_min_pct, t.w_max_pct)});
  return out;
}

PathValue predict_dem(const DemPath& d, double gn, double w_pct) {
  PathValue out;
  out.mu = d.translation.maps.mu(gn);
  out.tau_kPa = d.translation.maps.tau_kPa(w_pct);
  out.value = d.translation.transfer.apply(d.fit.predict(d.form, out.tau_kPa, out.mu));
  // The DEM fit's errors, carried through the transfer's scale.
  out.residual_rms = d.translation.transfer.scale * d.fit.residual_rms;
  out.leave_one_out_rms = d.translation.transfer.scale * d.fit.leave_one_out_rms;
  out.validity = validity_of({outside("friction", out.mu, d.mu_min, d.mu_max),
                              outside("suction kPa", out.tau_kPa, d.tau_min_kPa, d.tau_max_kPa)});
  return out;
}

DemPrediction try_predict_dem(const DemPath& d, double gn, double w_pct) {
  DemPrediction p;
  try {
    p.value = predict_dem(d, gn, w_pct);
    p.available = true;
  } catch (const std::domain_error& e) {
    p.reason = e.what();
  }
  return p;
}

ConsistentSet consistent_set(const DemPath& lwd, const DemPath& dcp, double deflection_um,
                             double dpi_mm_per_blow) {
  ConsistentSet s;
  s.deflection_tol_um = lwd.translation.transfer.scale * lwd.fit.leave_one_out_rms;
  s.dpi_tol_mm_per_blow = dcp.fit.leave_one_out_rms;
  s.points = consistent_parameters(lwd, dcp, deflection_um, s.deflection_tol_um, dpi_mm_per_blow,
                                   s.dpi_tol_mm_per_blow);
  return s;
}

std::vector<InversePoint> consistent_parameters(const DemPath& lwd, const DemPath& dcp,
                                                double deflection_um, double deflection_tol_um,
                                                double dpi, double dpi_tol, int grid) {
  std::vector<InversePoint> out;
  const double tau_lo = std::max(lwd.tau_min_kPa, dcp.tau_min_kPa);
  const double tau_hi = std::min(lwd.tau_max_kPa, dcp.tau_max_kPa);
  const double mu_lo = std::max(lwd.mu_min, dcp.mu_min), mu_hi = std::min(lwd.mu_max, dcp.mu_max);
  if (!(tau_hi > tau_lo) || !(mu_hi > mu_lo) || grid < 2)
    return out;
  for (int i = 0; i < grid; ++i) {
    const double tau = tau_lo * std::pow(tau_hi / tau_lo, i / (grid - 1.0));
    for (int j = 0; j < grid; ++j) {
      const double mu = mu_lo + (mu_hi - mu_lo) * j / (grid - 1.0);
      const double d = lwd.translation.transfer.apply(lwd.fit.predict(lwd.form, tau, mu));
      const double p = dcp.translation.transfer.apply(dcp.fit.predict(dcp.form, tau, mu));
      if (std::abs(d - deflection_um) <= deflection_tol_um && std::abs(p - dpi) <= dpi_tol)
        out.push_back({tau, mu, d, p});
    }
  }
  return out;
}

}  // namespace wetbase::calib
