// Predictions: from the target table (with its validity) and from the calibrated DEM path, and
// the inverse set of model parameters.
#include <catch2/catch.hpp>
#include <cmath>

#include "calib/calibration.hpp"
#include "calib/predict.hpp"

using namespace wetbase::calib;

namespace {

// A calibrated path with the report's coefficients over the Table 5 sweep domain.
DemPath report_path(const FitForm& form, std::vector<double> coefficients, Transfer transfer,
                    Maps maps) {
  DemPath d;
  d.form = form;
  d.fit.coefficients = std::move(coefficients);
  d.translation.transfer = transfer;
  d.translation.maps = maps;
  d.tau_min_kPa = 27.5;
  d.tau_max_kPa = 250.0;
  d.mu_min = 0.2;
  d.mu_max = 0.4;
  return d;
}

}  // namespace

TEST_CASE("Table predictions follow eqs 23 and 30 and say when they extrapolate", "[calib]") {
  const TablePath t = table_path(load_target_table(
      std::string(WETBASE_SOURCE_DIR) + "/data/targets/report-planes-reconstruction.csv"));
  const PathValue d = predict_table(t, false, 4.2, 8.5);
  // Eq 23 at (4.2, 8.5): 122 + 120 + 162.05 = 404.05 um; the table rounds to 0.01 um.
  CHECK(d.value == Approx(404.05).margin(0.01));
  CHECK(d.validity.inside);
  CHECK(predict_table(t, true, 4.2, 8.5).value ==
        Approx(5.22 + 4.34 * 1.2 + 2.02 * 3.5).margin(1e-3));
  const PathValue far = predict_table(t, false, 6.4, 12.0);
  CHECK_FALSE(far.validity.inside);
  CHECK_THAT(far.validity.note, Catch::Contains("GN 6.4 is 0.35 above") &&
                                    Catch::Contains("moisture % 12 is 1 above"));
}

TEST_CASE("The DEM path maps GN and moisture to (tau, mu) and back to targets", "[calib]") {
  // The report's calibrated LWD path: eq 24 transferred by eq 25 with the maps of eqs 26/28.
  const DemPath lwd = report_path(report_lwd_form(), {340.0, 3.25, 49.8}, {2.1, 0.0},
                                  {2.67, 0.0683, 18.5, 0.0, 2.26});
  // Table 6 / 7: GN 3.43 <-> mu 0.3; w 7.80 <-> tau 114 kPa.
  const PathValue v = predict_dem(lwd, 3.43, 7.80);
  CHECK(v.mu == Approx(0.3).epsilon(0.005));
  CHECK(v.tau_kPa == Approx(114.0).epsilon(0.01));
  CHECK(v.value == Approx(2.1 * (340 + 3.25 / (v.mu * v.mu) + 49.8 * std::log(1 / v.tau_kPa))));
  CHECK(v.validity.inside);
  CHECK_FALSE(predict_dem(lwd, 3.0, 7.8).validity.inside);         // mu 0.57: outside the sweep
  CHECK_THROWS_AS(predict_dem(lwd, 2.5, 7.8), std::domain_error);  // below GN0: no friction
  // The inverse contains the generating point and is a set, not a single optimum.
  const DemPath dcp = report_path(report_dcp_form(), {12.4, 10.6, 1.36}, {1.0, 5.0},
                                  {3.61, 0.00977, 9.20, 131.0, 0.673});
  const double d0 = 2.1 * (340 + 3.25 / 0.09 + 49.8 * std::log(1 / 114.0));
  const double p0 = 12.4 + (10.6 / 114.0) / 0.09 + 1.36 * std::log(1 / 114.0) + 5.0;
  const auto set = consistent_parameters(lwd, dcp, d0, 10.0, p0, 0.5, 80);
  REQUIRE(set.size() > 1);
  bool near_truth = false;
  for (const InversePoint& q : set) {
    CHECK(std::abs(q.deflection_um - d0) <= 10.0);
    CHECK(std::abs(q.dpi_mm_per_blow - p0) <= 0.5);
    near_truth |= std::abs(q.mu - 0.3) < 0.01 && std::abs(std::log(q.tau_kPa / 114.0)) < 0.05;
  }
  CHECK(near_truth);
}

TEST_CASE("A calibration from records carries its fit, translation and domain into the path",
          "[calib]") {
  const TablePath t = table_path(load_target_table(
      std::string(WETBASE_SOURCE_DIR) + "/data/targets/report-planes-reconstruction.csv"));
  // Eq 24 with the report's coefficients on the Table 5 grid, no noise: the report's form fits
  // exactly; whichever form the leave-one-out error chooses, the path predicts with it.
  std::vector<DemRecord> records;
  for (double tau : {27.5, 80.5, 114.0, 250.0}) {
    for (double mu : {0.2, 0.3, 0.4})
      records.push_back({tau, mu, 340.0 + 3.25 / (mu * mu) + 49.8 * std::log(1 / tau), 1});
  }
  const TestCalibration c = calibrate_test(t, DemForm::kLwd, records);
  REQUIRE(c.forms.size() == c.forms_compared.size());
  // Noise-free data: least squares recovers the intercept to rounding (1e-9 relative).
  CHECK(c.forms_compared.front().coefficients[0] == Approx(340.0).epsilon(1e-9));
  CHECK(c.tau_min_kPa == 27.5);
  CHECK(c.tau_max_kPa == 250.0);
  CHECK(c.mu_min == 0.2);
  CHECK(c.mu_max == 0.4);
  const DemPath d = dem_path(c);
  CHECK(d.fit.form == c.chosen().form);
  // The path predicts what the chosen fit and the translation give (its own coefficients), and
  // a prediction outside the maps' range is a reason, not an exception.
  const PathValue v = predict_dem(d, 3.8, 8.0);
  CHECK(v.value ==
        Approx(c.translation.transfer.apply(c.chosen().predict(c.forms[c.best], v.tau_kPa, v.mu))));
  CHECK_FALSE(try_predict_dem(d, -100.0, 8.0).available);
  CHECK_FALSE(try_predict_dem(d, -100.0, 8.0).reason.empty());
  // The inverse's tolerances are the fits' leave-one-out errors after the transfer.
  const ConsistentSet set = consistent_set(d, d, v.value, v.value);
  CHECK(set.deflection_tol_um == Approx(c.translation.transfer.scale * d.fit.leave_one_out_rms));
  CHECK(set.dpi_tol_mm_per_blow == Approx(d.fit.leave_one_out_rms));
}
