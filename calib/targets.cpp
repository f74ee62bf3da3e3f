#include "calib/targets.hpp"

#include "calib/least_squares.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace wetbase::calib {

double LwdDevice::modulus_MPa(double deflection_um) const {
  const double r_p = plate_diameter_mm / 2e3;
  return 2.0 * r_p * peak_stress_MPa * (1.0 - soil_poisson_ratio * soil_poisson_ratio) * 1e6 *
         plate_rigidity_factor / deflection_um;
}

double LwdDevice::deflection_um(double modulus) const {
  return modulus_MPa(1.0) / modulus;  // E Delta is the constant of eq 3
}

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ','))
    out.push_back(cell);
  if (!line.empty() && line.back() == ',')
    out.push_back("");
  return out;
}

const char* kColumns[] = {
    "gn_min",          "gn_max",          "moisture_min_pct",  "moisture_max_pct",
    "dpi_mm_per_blow", "lwd_modulus_MPa", "lwd_deflection_um", "source"};

// The device line's keys ("# lwd_device: plate_diameter_mm=200 ..."): the field each sets,
// nullptr for an unknown key.
double* device_field(LwdDevice& device, const std::string& key) {
  static const std::pair<const char*, double LwdDevice::*> kKeys[] = {
      {"plate_diameter_mm", &LwdDevice::plate_diameter_mm},
      {"peak_stress_MPa", &LwdDevice::peak_stress_MPa},
      {"soil_poisson_ratio", &LwdDevice::soil_poisson_ratio},
      {"plate_rigidity_factor", &LwdDevice::plate_rigidity_factor}};
  for (const auto& [name, member] : kKeys) {
    if (key == name)
      return &(device.*member);
  }
  return nullptr;
}

}  // namespace

TargetTable parse_target_table(const std::string& text, const std::string& name) {
  TargetTable t;
  t.name = name;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool header = false;
  const auto fail = [&](const std::string& column, const std::string& why) {
    throw std::invalid_argument(name + ":" + std::to_string(line_no) + ": " + column + ": " + why);
  };
  const auto number = [&](const std::string& cell, const std::string& column, bool optional,
                          double lo, double hi) {
    if (cell.empty()) {
      if (!optional)
        fail(column, "is required");
      return std::nan("");
    }
    char* end = nullptr;
    const double v = std::strtod(cell.c_str(), &end);
    if (*end != '\0' || !std::isfinite(v) || v < lo || v > hi) {
      fail(column, "must be a number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                       "] (got '" + cell + "')");
    }
    return v;
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r')
      line.pop_back();
    if (line.empty())
      continue;
    if (line[0] == '#') {
      // "# lwd_device: plate_diameter_mm=200 peak_stress_MPa=0.2 ..."
      const std::string tag = "# lwd_device:";
      if (line.rfind(tag, 0) == 0) {
        std::istringstream kv(line.substr(tag.size()));
        std::string item;
        while (kv >> item) {
          const auto eq = item.find('=');
          const std::string key = item.substr(0, eq);
          const double v =
              number(eq == std::string::npos ? "" : item.substr(eq + 1), key, false, 1e-6, 1e6);
          double* field = device_field(t.device, key);
          if (field == nullptr)
            fail(key, "unknown lwd_device key");
          *field = v;
        }
      }
      continue;
    }
    const std::vector<std::string> cells = split(line);
    if (!header) {
      if (cells.size() != 8)
        fail("(header)", "expected the 8 columns of data/targets/README.md");
      for (int k = 0; k < 8; ++k) {
        if (cells[static_cast<std::size_t>(k)] != kColumns[k])
          fail("(header)", "column " + std::to_string(k + 1) + " must be " + kColumns[k]);
      }
      header = true;
      continue;
    }
    if (cells.size() != 8)
      fail("(row)", "has " + std::to_string(cells.size()) + " cells, expected 8");
    TargetCell c;
    c.gn_min = number(cells[0], "gn_min", false, 0.0, 7.0);
    c.gn_max = number(cells[1], "gn_max", false, 0.0, 7.0);
    c.moisture_min_pct = number(cells[2], "moisture_min_pct", false, 0.0, 100.0);
    c.moisture_max_pct = number(cells[3], "moisture_max_pct", false, 0.0, 100.0);
    c.dpi_mm_per_blow = number(cells[4], "dpi_mm_per_blow", true, 0.0, 1000.0);
    c.lwd_modulus_MPa = number(cells[5], "lwd_modulus_MPa", true, 1e-3, 1e5);
    c.lwd_deflection_um = number(cells[6], "lwd_deflection_um", true, 1e-3, 1e6);
    c.source = cells[7];
    if (c.gn_max < c.gn_min)
      fail("gn_max", "must not be below gn_min");
    if (c.moisture_max_pct < c.moisture_min_pct)
      fail("moisture_max_pct", "must not be below moisture_min_pct");
    if (std::isnan(c.dpi_mm_per_blow) && std::isnan(c.lwd_modulus_MPa) &&
        std::isnan(c.lwd_deflection_um)) {
      fail("(row)", "carries no target (dpi_mm_per_blow, lwd_modulus_MPa or lwd_deflection_um)");
    }
    if (c.source.empty())
      fail("source", "is required (where the number comes from)");
    if (std::isnan(c.lwd_deflection_um) && !std::isnan(c.lwd_modulus_MPa))
      c.lwd_deflection_um = t.device.deflection_um(c.lwd_modulus_MPa);
    if (std::isnan(c.lwd_modulus_MPa) && !std::isnan(c.lwd_deflection_um))
      c.lwd_modulus_MPa = t.device.modulus_MPa(c.lwd_deflection_um);
    t.cells.push_back(c);
  }
  if (!header)
    fail("(header)", "missing");
  if (t.cells.empty())
    fail("(rows)", "the table has no cells");
  return t;
}

TargetTable load_target_table(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw std::invalid_argument(path + ": cannot read");
  std::stringstream text;
  text << in.rdbuf();
  return parse_target_table(text.str(), std::filesystem::path(path).filename().string());
}

PlaneFit fit_target_plane(const TargetTable& table, TargetQuantity q) {
  std::vector<const TargetCell*> used;
  for (const TargetCell& c : table.cells) {
    const double y = q == TargetQuantity::kDpi ? c.dpi_mm_per_blow : c.lwd_deflection_um;
    if (!std::isnan(y))
      used.push_back(&c);
  }
  const int n = static_cast<int>(used.size());
  if (n < 3)
    throw std::invalid_argument(table.name + ": fewer than 3 cells carry the quantity to fit");
  Eigen::MatrixXd x(n, 3);
  Eigen::VectorXd y(n);
  for (int k = 0; k < n; ++k) {
    const TargetCell& c = *used[static_cast<std::size_t>(k)];
    x(k, 0) = 1.0;
    x(k, 1) = c.gn() - 3.0;
    x(k, 2) = c.moisture_pct() - 5.0;
    y(k) = q == TargetQuantity::kDpi ? c.dpi_mm_per_blow : c.lwd_deflection_um;
  }
  const LeastSquares ls = least_squares(x, y, table.name + " plane fit");
  PlaneFit fit;
  fit.plane = {ls.coefficients[0], ls.coefficients[1], ls.coefficients[2]};
  fit.cells_used = n;
  fit.residuals = ls.residuals;
  fit.r_squared = ls.r_squared;
  fit.residual_rms = ls.residual_rms;
  fit.leave_one_out_rms = ls.leave_one_out_rms;
  return fit;
}

}  // namespace wetbase::calib
