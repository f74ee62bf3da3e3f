// DEM fits (eqs 24, 31) from sweep records: recover known parameters from noisy synthetic data,
// pick the better form by leave-one-out error, refuse what cannot be fitted.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "calib/dem_fit.hpp"

using namespace wetbase::calib;

namespace {

// The Table 5 grid (4 suctions x 3 frictions), 3 replicate seeds, Gaussian noise of sigma.
std::vector<DemRecord> sweep(const DemSurface& truth, double sigma, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<DemRecord> out;
  for (double tau : {27.5, 80.5, 114.0, 250.0})
    for (double mu : {0.2, 0.3, 0.4})
      for (int s = 1; s <= 3; ++s)
        out.push_back({tau, mu, truth.at(tau, mu) + noise(rng), s});
  return out;
}

// The standard errors the fit should report, computed here without its code: s sqrt(diag((X^T
// X)^-1)) with s^2 = SSR / (n - 3) from the fit's residuals, X^T X of the form's three basis
// functions inverted by cofactors.
std::vector<double> expected_standard_errors(const FitForm& form,
                                             const std::vector<DemRecord>& records,
                                             const FormFit& fit) {
  double a[3][3] = {};
  for (const DemRecord& r : records)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        a[i][j] += form.basis[i](r.tau_kPa, r.mu) * form.basis[j](r.tau_kPa, r.mu);
  const double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                     a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                     a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  const double inverse_diag[3] = {(a[1][1] * a[2][2] - a[1][2] * a[2][1]) / det,
                                  (a[0][0] * a[2][2] - a[0][2] * a[2][0]) / det,
                                  (a[0][0] * a[1][1] - a[0][1] * a[1][0]) / det};
  double ssr = 0.0;
  for (double e : fit.residuals)
    ssr += e * e;
  const double s2 = ssr / static_cast<double>(records.size() - 3);
  return {std::sqrt(s2 * inverse_diag[0]), std::sqrt(s2 * inverse_diag[1]),
          std::sqrt(s2 * inverse_diag[2])};
}

}  // namespace

TEST_CASE("Fits recover the report's eq 24 and eq 31 from noisy sweeps", "[calib]") {
  const DemSurface lwd{DemForm::kLwd, 340.0, 3.25, 49.8};
  const std::vector<DemRecord> lwd_sweep = sweep(lwd, 5.0, 1);
  const FormFit f = fit_form(report_lwd_form(), lwd_sweep);
  REQUIRE(f.records == 36);
  // Each coefficient within 3 of its standard errors (99.7 % for Gaussian noise), and the
  // standard errors are those of the least-squares formula (computed independently above, to
  // round-off: 1e-9 of a sum of 36 products).
  const double truth[] = {340.0, 3.25, 49.8};
  const std::vector<double> se = expected_standard_errors(report_lwd_form(), lwd_sweep, f);
  for (int k = 0; k < 3; ++k) {
    INFO(f.terms[k] << " " << f.coefficients[k] << " +/- " << f.standard_errors[k]);
    CHECK(std::abs(f.coefficients[k] - truth[k]) < 3 * f.standard_errors[k]);
    CHECK(f.standard_errors[k] == Approx(se[k]).epsilon(1e-9));
  }
  CHECK(f.residual_rms == Approx(5.0).epsilon(0.35));  // sample of 36 around sigma = 5
  CHECK(f.leave_one_out_rms > f.residual_rms);
  // Noise-free data give the coefficients to round-off.
  const FormFit exact = fit_form(report_lwd_form(), sweep(lwd, 0.0, 1));
  CHECK(exact.coefficients[1] == Approx(3.25).epsilon(1e-9));

  const DemSurface dcp{DemForm::kDcp, 12.4, 10.6, 1.36};
  const std::vector<DemRecord> dcp_sweep = sweep(dcp, 0.3, 2);
  const FormFit g = fit_form(report_dcp_form(), dcp_sweep);
  const double truth31[] = {12.4, 10.6, 1.36};
  const std::vector<double> se31 = expected_standard_errors(report_dcp_form(), dcp_sweep, g);
  for (int k = 0; k < 3; ++k) {
    CHECK(std::abs(g.coefficients[k] - truth31[k]) < 3 * g.standard_errors[k]);
    CHECK(g.standard_errors[k] == Approx(se31[k]).epsilon(1e-9));
  }
  const DemSurface back = surface_of(g, DemForm::kDcp);
  CHECK(back.at(114.0, 0.2) == Approx(g.predict(report_dcp_form(), 114.0, 0.2)).epsilon(1e-12));
}

TEST_CASE("Leave-one-out picks the form the data came from", "[calib]") {
  const std::vector<FitForm> forms{report_lwd_form(), report_dcp_form(),
                                   quadratic_surrogate_form()};
  std::vector<FormFit> fits;
  // DCP-shaped data (eq 31, coupled tau and mu): eq 31 wins over eq 24 and the surrogate.
  const auto dcp = sweep({DemForm::kDcp, 12.4, 10.6, 1.36}, 0.3, 3);
  CHECK(best_form(forms, dcp, fits) == 1);
  CHECK(fits[1].leave_one_out_rms < fits[0].leave_one_out_rms);
  // LWD-shaped data: eq 24 wins.
  const auto lwd = sweep({DemForm::kLwd, 340.0, 3.25, 49.8}, 5.0, 4);
  CHECK(best_form(forms, lwd, fits) == 0);
}

TEST_CASE("DEM fits refuse records they cannot use", "[calib]") {
  std::vector<DemRecord> dry = sweep({DemForm::kLwd, 340.0, 3.25, 49.8}, 1.0, 5);
  dry[4].tau_kPa = 0.0;  // a dry run
  CHECK_THROWS_WITH(fit_form(report_lwd_form(), dry),
                    Catch::Contains("record 4 needs suction_kPa > 0"));
  std::vector<DemRecord> one_mu;
  for (double tau : {27.5, 80.5, 114.0, 250.0})
    one_mu.push_back({tau, 0.3, 100.0 + tau, 1});
  CHECK_THROWS_WITH(fit_form(report_lwd_form(), one_mu), Catch::Contains("rank deficient"));
  CHECK_THROWS_WITH(fit_form(quadratic_surrogate_form(), one_mu),
                    Catch::Contains("need more records"));
}
