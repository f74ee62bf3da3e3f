// Moisture Model II (report chapter 6): the Gupta-Larson table, its inversion for the suction,
// and the report's Table 4.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>

#include "calib/soil_water.hpp"
#include "tests/sim_core/fixtures.hpp"

using namespace wetbase::calib;

namespace {

const GuptaLarsonTable& table() {
  static const GuptaLarsonTable t =
      load_gupta_larson(std::string(WETBASE_SOURCE_DIR) + "/data/moisture/gupta-larson-1979.csv");
  return t;
}

SoilComposition sand_silt(double silt_pct, double bulk_density) {
  SoilComposition c;
  c.sand_pct = 100.0 - silt_pct;
  c.silt_pct = silt_pct;
  c.bulk_density_g_per_cm3 = bulk_density;
  return c;
}

// Report Table 4: volumetric moisture (%), silt in a sand-silt mixture (%), empirical suction
// (kPa). Its "530" model suction is 53.0 (five times 10.6, eq 18).
struct Table4Row {
  double moisture_vol_pct, silt_pct, suction_kPa, model_suction_kPa;
};
constexpr Table4Row kTable4[] = {{10, 10, 50.0, 250},  {15, 30, 50.0, 250},  {15, 20, 22.8, 114},
                                 {15, 10, 10.6, 53.0}, {20, 30, 16.1, 80.5}, {20, 20, 8.3, 41.5},
                                 {20, 10, 5.5, 27.5}};

double table4_rms_log_error(double bulk_density) {
  double sum = 0.0;
  for (const Table4Row& row : kTable4) {
    const double s = suction_from_moisture(table(), sand_silt(row.silt_pct, bulk_density),
                                           row.moisture_vol_pct / 100.0)
                         .suction_kPa;
    sum += std::pow(std::log(s / row.suction_kPa), 2);
  }
  return std::sqrt(sum / std::size(kTable4));
}

}  // namespace

TEST_CASE("Gupta-Larson table loads with its units and confidence",
          "[calib][moisture][composition]") {
  const GuptaLarsonTable& t = table();
  REQUIRE(t.rows.size() == 12);
  CHECK(t.rows.front().matric_potential_bar == -0.04);
  CHECK(t.rows.front().a == Approx(7.053e-3));
  CHECK(t.rows.front().e == Approx(-32.12e-2));
  CHECK(t.rows[8].confidence == wetbase::calib::RowConfidence::kSuspect);  // -4 bar
  // A composition predicts less water the higher the suction, row after row, once the suspect
  // -4 bar row is left out; with it, theta_v drops from 0.092 (-2 bar) to 0.045 (-4 bar) and
  // rises again to 0.072 (-7 bar) for 80/20 sand-silt at 1.6 g/cm^3: the evidence that its e
  // is mistranscribed, and why the inversion skips it by default.
  const SoilComposition c = sand_silt(20, 1.6);
  std::vector<GuptaLarsonRow> trusted;
  for (const GuptaLarsonRow& r : t.rows) {
    if (r.confidence != wetbase::calib::RowConfidence::kSuspect)
      trusted.push_back(r);
  }
  REQUIRE(trusted.size() == 11);
  for (std::size_t k = 0; k + 1 < trusted.size(); ++k)
    CHECK(gupta_larson_theta_v(trusted[k], c) > gupta_larson_theta_v(trusted[k + 1], c));
  CHECK(gupta_larson_theta_v(t.rows[8], c) < gupta_larson_theta_v(t.rows[9], c));
}

TEST_CASE("Gupta-Larson inversion reproduces report Table 4", "[calib][moisture][composition]") {
  // At the library's default bulk density, 1.6 g/cm^3, every empirical suction within 15 %: a
  // regression bound, not a derived one (the report does not state its density, so nothing bounds
  // the difference a density makes); measured, the seven rows lie 5.2 to 11.8 % below Table 4.
  for (const Table4Row& row : kTable4) {
    const SuctionEstimate s =
        suction_from_moisture(table(), sand_silt(row.silt_pct, 1.6), row.moisture_vol_pct / 100.0);
    INFO("w_v " << row.moisture_vol_pct << " silt " << row.silt_pct << ": " << s.suction_kPa
                << " kPa vs " << row.suction_kPa);
    CHECK(s.suction_kPa == Approx(row.suction_kPa).epsilon(0.15));
    // Eq 18 scales by the size ratio 5, and 5 x a 3-digit value is Table 4's model column
    // exactly: to round-off.
    CHECK(dem_suction_kPa(row.suction_kPa, kReportDemToPrototypeSizeRatio) ==
          Approx(row.model_suction_kPa).epsilon(1e-12));
    CHECK_FALSE(s.skipped_suspect_row);  // Table 4 lies between -0.04 and -0.6 bar
  }
  // The density that fits Table 4 best (scan at 0.001 g/cm^3 over the densities at which every
  // row is inside the regression's range): the report's values are most consistent with
  // 1.58 g/cm^3, where every suction is within 4 % (a regression bound: measured 0.7 to 3.1 %).
  // Printing to 3 digits explains at most 0.9 % (0.05 of 5.5 kPa), so the report computed its
  // table somewhat differently (not resolved). The rms bound 3 % is a regression bound too
  // (measured 2.1 %).
  double best = 0.0, best_error = 1e9;
  for (double rho = 1.45; rho <= 1.67; rho += 0.001) {
    const double e = table4_rms_log_error(rho);
    if (e < best_error)
      best_error = e, best = rho;
  }
  INFO("best bulk density " << best << " g/cm3, rms log error " << best_error);
  CHECK(best == Approx(1.582).margin(0.005));
  CHECK(best_error < 0.03);
  for (const Table4Row& row : kTable4) {
    CHECK(suction_from_moisture(table(), sand_silt(row.silt_pct, best), row.moisture_vol_pct / 100)
              .suction_kPa == Approx(row.suction_kPa).epsilon(0.04));
  }
}

TEST_CASE("Gupta-Larson inversion: log interpolation, suspect row and refusals",
          "[calib][moisture][composition]") {
  const GuptaLarsonTable& t = table();
  const SoilComposition c = sand_silt(20, 1.6);
  // A moisture exactly on a tabulated row gives that row's suction; half-way in theta between
  // two rows gives their geometric mean.
  const double at_10kPa = gupta_larson_theta_v(t.rows[2], c);
  CHECK(suction_from_moisture(t, c, at_10kPa).suction_kPa == Approx(10.0));
  const double mid =
      0.5 * (gupta_larson_theta_v(t.rows[2], c) + gupta_larson_theta_v(t.rows[3], c));
  CHECK(suction_from_moisture(t, c, mid).suction_kPa == Approx(std::sqrt(10.0 * 20.0)));
  // Between -2 and -7 bar the suspect -4 bar row is skipped unless asked for.
  const double dry =
      0.5 * (gupta_larson_theta_v(t.rows[7], c) + gupta_larson_theta_v(t.rows[9], c));
  const SuctionEstimate skipped = suction_from_moisture(t, c, dry);
  CHECK(skipped.skipped_suspect_row);
  CHECK(skipped.wetter_row_bar == -2.0);
  CHECK(skipped.drier_row_bar == -7.0);
  CHECK(suction_from_moisture(t, c, dry, true).drier_row_bar != -7.0);
  // Outside the regression's range: refused with the range for this composition.
  CHECK_THROWS_WITH(
      suction_from_moisture(t, c, 0.45),
      Catch::Contains("volumetric moisture must lie within what Gupta-Larson predicts"));
  CHECK_THROWS_WITH(suction_from_moisture(t, c, 0.01), Catch::Contains("kPa suction"));
  CHECK_THROWS_WITH(suction_from_moisture(t, c, 3.0), Catch::Contains("volumetric moisture"));
  SoilComposition bad = c;
  bad.silt_pct = 30;
  CHECK_THROWS_WITH(suction_from_moisture(t, bad, 0.15), Catch::Contains("must be 100"));
  bad = c;
  bad.bulk_density_g_per_cm3 = std::nan("");
  CHECK_THROWS_WITH(suction_from_moisture(t, bad, 0.15), Catch::Contains("bulk_density_g_per_cm3"));
}

TEST_CASE("Gupta-Larson table errors name the line and column", "[calib][moisture][composition]") {
  const std::string path = wetbase::test::scratch_path("gl-bad.csv");  // this process's own
  {
    std::ofstream out(path);
    out << "matric_potential_bar,a_x1e3,b_x1e3,c_x1e3,d_x1e3,e_x1e2,confidence\n"
        << "-0.04,7.053,10.242,x,6.333,-32.12,transcribed\n";
  }
  CHECK_THROWS_WITH(load_gupta_larson(path), Catch::Contains(":2: c_x1e3 is not a number"));
}
