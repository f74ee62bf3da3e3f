#include "calib/soil_water.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace wetbase::calib {
namespace {

// Four significant digits, for error messages.
std::string format(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// The confidence column's words.
std::optional<RowConfidence> parse_confidence(const std::string& word) {
  static const std::pair<const char*, RowConfidence> kWords[] = {
      {"confirmed", RowConfidence::kConfirmed},
      {"transcribed", RowConfidence::kTranscribed},
      {"suspect", RowConfidence::kSuspect}};
  for (const auto& [w, c] : kWords) {
    if (word == w)
      return c;
  }
  return std::nullopt;
}

}  // namespace

GuptaLarsonTable load_gupta_larson(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error("cannot open the Gupta-Larson table " + path);
  GuptaLarsonTable table;
  table.path = path;
  static const char* const kColumns[] = {
      "matric_potential_bar", "a_x1e3", "b_x1e3", "c_x1e3", "d_x1e3", "e_x1e2", "confidence"};
  std::string line;
  bool header = false;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty() || line[0] == '#')
      continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');)
      cells.push_back(cell);
    const std::string where = path + ":" + std::to_string(number);
    if (cells.size() != 7)
      throw std::runtime_error(where + ": expected 7 columns, got " + std::to_string(cells.size()));
    if (!header) {
      for (int k = 0; k < 7; ++k) {
        if (cells[k] != kColumns[k])
          throw std::runtime_error(where + ": column " + std::to_string(k + 1) + " must be " +
                                   kColumns[k] + " (got " + cells[k] + ")");
      }
      header = true;
      continue;
    }
    double v[6];
    for (int k = 0; k < 6; ++k) {
      std::size_t used = 0;
      try {
        v[k] = std::stod(cells[k], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != cells[k].size() || !std::isfinite(v[k]))
        throw std::runtime_error(where + ": " + kColumns[k] + " is not a number (" + cells[k] +
                                 ")");
    }
    const std::optional<RowConfidence> confidence = parse_confidence(cells[6]);
    const GuptaLarsonRow r{v[0],
                           v[1] * 1e-3,
                           v[2] * 1e-3,
                           v[3] * 1e-3,
                           v[4] * 1e-3,
                           v[5] * 1e-2,
                           confidence.value_or(RowConfidence::kSuspect)};
    if (!(r.matric_potential_bar < 0))
      throw std::runtime_error(where + ": matric_potential_bar must be negative");
    if (!table.rows.empty() && !(r.matric_potential_bar < table.rows.back().matric_potential_bar))
      throw std::runtime_error(where + ": potentials must go from wet to dry (decreasing)");
    if (!confidence)
      throw std::runtime_error(where + ": confidence must be confirmed, transcribed or suspect");
    table.rows.push_back(r);
  }
  if (table.rows.size() < 2)
    throw std::runtime_error(path + ": needs at least two potentials");
  return table;
}

void validate_composition(const SoilComposition& c) {
  const auto pct = [](double v, const char* field) {
    if (!(v >= 0.0 && v <= 100.0))
      throw std::invalid_argument(std::string(field) + " must be in [0, 100] % (got " + format(v) +
                                  ")");
  };
  pct(c.sand_pct, "sand_pct");
  pct(c.silt_pct, "silt_pct");
  pct(c.clay_pct, "clay_pct");
  pct(c.organic_matter_pct, "organic_matter_pct");
  const double sum = c.sand_pct + c.silt_pct + c.clay_pct;
  if (std::abs(sum - 100.0) > 1e-6)
    throw std::invalid_argument("sand_pct + silt_pct + clay_pct must be 100 (got " + format(sum) +
                                ")");
  // Mineral soils: loose organic soils near 0.5, quartz grains (no pores) 2.65.
  if (!(c.bulk_density_g_per_cm3 >= 0.5 && c.bulk_density_g_per_cm3 <= 2.65))
    throw std::invalid_argument("bulk_density_g_per_cm3 must be in [0.5, 2.65] (got " +
                                format(c.bulk_density_g_per_cm3) + ")");
}

double gupta_larson_theta_v(const GuptaLarsonRow& r, const SoilComposition& c) {
  return r.a * c.sand_pct + r.b * c.silt_pct + r.c * c.clay_pct + r.d * c.organic_matter_pct +
         r.e * c.bulk_density_g_per_cm3;
}

SuctionEstimate suction_from_moisture(const GuptaLarsonTable& table, const SoilComposition& c,
                                      double theta_v, bool include_suspect) {
  validate_composition(c);
  if (!(theta_v > 0.0 && theta_v < 1.0))
    throw std::invalid_argument("volumetric moisture must be in (0, 100) % (got " +
                                format(100 * theta_v) + " %)");
  std::vector<const GuptaLarsonRow*> rows;
  for (const GuptaLarsonRow& r : table.rows) {
    if (include_suspect || r.confidence != RowConfidence::kSuspect)
      rows.push_back(&r);
  }
  const double wettest = gupta_larson_theta_v(*rows.front(), c);
  const double driest = gupta_larson_theta_v(*rows.back(), c);
  for (std::size_t k = 0; k + 1 < rows.size(); ++k) {
    const double wet = gupta_larson_theta_v(*rows[k], c);
    const double dry = gupta_larson_theta_v(*rows[k + 1], c);
    if (!(theta_v <= wet && theta_v >= dry) || wet == dry)
      continue;
    const double ln_wet = std::log(-rows[k]->matric_potential_bar);
    const double ln_dry = std::log(-rows[k + 1]->matric_potential_bar);
    const double t = (wet - theta_v) / (wet - dry);
    SuctionEstimate s;
    s.suction_kPa = 100.0 * std::exp(ln_wet + t * (ln_dry - ln_wet));
    s.wetter_row_bar = rows[k]->matric_potential_bar;
    s.drier_row_bar = rows[k + 1]->matric_potential_bar;
    for (const GuptaLarsonRow& r : table.rows) {
      if (!include_suspect && r.confidence == RowConfidence::kSuspect &&
          r.matric_potential_bar < s.wetter_row_bar && r.matric_potential_bar > s.drier_row_bar)
        s.skipped_suspect_row = true;
    }
    return s;
  }
  throw std::invalid_argument(
      "volumetric moisture must lie within what Gupta-Larson predicts for this composition "
      "between " +
      format(-100 * table.rows.back().matric_potential_bar) + " and " +
      format(-100 * table.rows.front().matric_potential_bar) + " kPa suction: [" +
      format(100 * driest) + ", " + format(100 * wettest) + "] % (got " + format(100 * theta_v) +
      " %)");
}

}  // namespace wetbase::calib
