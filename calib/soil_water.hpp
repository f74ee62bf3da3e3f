#pragma once

#include <string>
#include <vector>

namespace wetbase::calib {

// Moisture Model II (report chapter 6): the Gupta & Larson (1979) regression (eq 15)
//   theta_v = a %sand + b %silt + c %clay + d %OM + e rho_b      (theta_v in cm3/cm3)
// tabulated per matric potential (data/moisture/gupta-larson-1979.csv), inverted for the
// suction at a given volumetric moisture, then scaled to the DEM by eq 18.

// How far a row of the table can be trusted (data/moisture/README.md): checked against the
// paper, transcribed without a check, or suspect (left out of the inversion unless asked).
enum class RowConfidence { kConfirmed, kTranscribed, kSuspect };

struct GuptaLarsonRow {
  double matric_potential_bar = 0.0;          // negative
  double a = 0.0, b = 0.0, c = 0.0, d = 0.0;  // per percent
  double e = 0.0;                             // per g/cm3
  RowConfidence confidence =
      RowConfidence::kConfirmed;  // the CSV's confirmed | transcribed | suspect
};

struct GuptaLarsonTable {
  std::string path;
  std::vector<GuptaLarsonRow> rows;  // wettest (least negative potential) first
};

// Reads the CSV (coefficients as published: a-d x 1e3, e x 1e2). Throws std::runtime_error
// naming the file, line and column of a bad cell.
GuptaLarsonTable load_gupta_larson(const std::string& path);

struct SoilComposition {
  double sand_pct = 100.0, silt_pct = 0.0, clay_pct = 0.0;  // sum to 100
  double organic_matter_pct = 0.0;
  double bulk_density_g_per_cm3 = 1.6;
};

// Throws std::invalid_argument naming the field and its range.
void validate_composition(const SoilComposition& c);

double gupta_larson_theta_v(const GuptaLarsonRow& row, const SoilComposition& c);

struct SuctionEstimate {
  double suction_kPa = 0.0;
  double wetter_row_bar = 0.0, drier_row_bar = 0.0;  // the bracketing potentials used
  bool skipped_suspect_row = false;  // a suspect row lay in the bracket and was left out
};

// Suction at volumetric moisture theta_v: the two tabulated potentials whose predictions
// bracket theta_v, interpolated linearly in log suction. Suspect rows are skipped unless
// include_suspect. Throws std::invalid_argument with the composition's valid moisture range when
// theta_v is wetter than the -0.04 bar prediction or drier than the -15 bar one.
SuctionEstimate suction_from_moisture(const GuptaLarsonTable& table, const SoilComposition& c,
                                      double theta_v, bool include_suspect = false);

// Eq 18: tau_DEM,eq = tau_prototype (R_DEM / R_prototype); the report's 2 mm sand against its
// ~10 mm weight-averaged DEM diameter gives the factor 5.
inline constexpr double kReportDemToPrototypeSizeRatio = 5.0;
inline double dem_suction_kPa(double prototype_suction_kPa, double dem_to_prototype_size_ratio) {
  return prototype_suction_kPa * dem_to_prototype_size_ratio;
}

}  // namespace wetbase::calib
