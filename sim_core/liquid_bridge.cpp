#include "sim_core/liquid_bridge.hpp"

#include "sim_core/kernel_clones.hpp"
#include "sim_core/moisture.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <string>

namespace wetbase::sim {
namespace {

constexpr double kPi = std::numbers::pi;

// Catmull-Rom cubic through p1 (t = 0) and p2 (t = 1) with neighbours p0 and p3.
double catmull_rom(double p0, double p1, double p2, double p3, double t) {
  return p1 + 0.5 * t *
                  (p2 - p0 +
                   t * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3 + t * (3.0 * (p1 - p2) + p3 - p0)));
}

// Node value with linear extrapolation one node beyond either end.
double node(const double* row, std::size_t count, std::ptrdiff_t k) {
  if (k < 0)
    return 2.0 * row[0] - row[1];
  if (k >= static_cast<std::ptrdiff_t>(count))
    return 2.0 * row[count - 1] - row[count - 2];
  return row[k];
}

// Cell index and fraction of x in a uniform grid of `count` nodes over [0, (count-1) step].
void locate(double x, std::size_t count, std::size_t& cell, double& t) {
  const double last = static_cast<double>(count - 1);
  x = std::clamp(x, 0.0, last);
  cell = std::min(static_cast<std::size_t>(x), count - 2);
  t = x - static_cast<double>(cell);
}

}  // namespace

BridgeShape bridge_shape(double radius_m, double half_separation_m, double half_filling_angle_rad,
                         double contact_angle_rad) {
  const double phi = half_filling_angle_rad, theta = contact_angle_rad, R = radius_m;
  BridgeShape b;
  b.meridian_radius_m = (half_separation_m + R * (1.0 - std::cos(phi))) / std::cos(phi + theta);
  b.neck_radius_m = R * std::sin(phi) - b.meridian_radius_m * (1.0 - std::sin(phi + theta));
  return b;
}

double bridge_volume_m3(double radius_m, double half_separation_m, double half_filling_angle_rad,
                        double contact_angle_rad) {
  // Meridian rho(z) = r1 + r2 - sqrt(r1^2 - z^2) for |z| <= z_c = s + R (1 - cos phi): the volume
  // of revolution up to the contact line, less the sphere cap of height R (1 - cos phi) that
  // dips into it, twice (the bridge is symmetric about the mid-plane).
  const double R = radius_m, s = half_separation_m, phi = half_filling_angle_rad;
  const double theta = contact_angle_rad;
  const BridgeShape b = bridge_shape(R, s, phi, theta);
  const double r1 = b.meridian_radius_m, a = b.meridian_radius_m + b.neck_radius_m;
  const double cap_height = R * (1.0 - std::cos(phi));
  const double zc = s + cap_height;
  const double revolved =
      (a * a + r1 * r1) * zc - zc * zc * zc / 3.0 -
      a * (zc * r1 * std::sin(phi + theta) + r1 * r1 * (0.5 * kPi - phi - theta));
  const double cap = cap_height * cap_height * (3.0 * R - cap_height) / 3.0;
  return 2.0 * kPi * (revolved - cap);
}

std::optional<double> half_filling_angle_rad(double radius_m, double half_separation_m,
                                             double volume_m3, double contact_angle_rad) {
  // Short of phi + theta = pi/2, where r1 diverges and the volume formula loses its digits.
  const double top = 0.5 * std::numbers::pi - contact_angle_rad - 1e-4;
  // A bridge needs a positive neck; below the target volume or without a neck counts as "too
  // small". The first bracket from below is the physical (smallest-phi) branch.
  const auto too_small = [&](double phi) {
    const BridgeShape b = bridge_shape(radius_m, half_separation_m, phi, contact_angle_rad);
    return b.neck_radius_m <= 0.0 ||
           bridge_volume_m3(radius_m, half_separation_m, phi, contact_angle_rad) < volume_m3;
  };
  constexpr int kScan = 256;
  double lo = 0.0, hi = -1.0;
  for (int k = 1; k <= kScan; ++k) {
    const double phi = top * k / kScan;
    if (!too_small(phi)) {
      hi = phi;
      break;
    }
    lo = phi;
  }
  if (hi < 0.0)
    return std::nullopt;
  for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
    const double mid = 0.5 * (lo + hi);
    (too_small(mid) ? lo : hi) = mid;
  }
  return hi;
}

double lian_rupture_gap_m(double volume_m3, double contact_angle_rad) {
  return (1.0 + 0.5 * contact_angle_rad) * std::cbrt(volume_m3);
}

double bridge_force_direct_N(double radius_m, double half_separation_m, double volume_m3,
                             double contact_angle_rad, double surface_tension_N_per_m) {
  const double s = std::max(half_separation_m, 0.0);
  if (2.0 * s > lian_rupture_gap_m(volume_m3, contact_angle_rad))
    return 0.0;
  const auto phi = half_filling_angle_rad(radius_m, s, volume_m3, contact_angle_rad);
  if (!phi)
    throw std::domain_error("liquid bridge: no pendular bridge of V/R^3 = " +
                            std::to_string(volume_m3 / (radius_m * radius_m * radius_m)) +
                            " at s/R = " + std::to_string(s / radius_m));
  const BridgeShape b = bridge_shape(radius_m, s, *phi, contact_angle_rad);
  return kPi * surface_tension_N_per_m * b.neck_radius_m * (b.meridian_radius_m + b.neck_radius_m) /
         b.meridian_radius_m;
}

double derjaguin_radius_m(double radius_a_m, double radius_b_m) {
  return 2.0 * radius_a_m * radius_b_m / (radius_a_m + radius_b_m);
}

LiquidBridgeTable::LiquidBridgeTable(double volume_m3, double contact_angle_rad,
                                     double min_radius_m, double max_radius_m)
    : volume_m3_(volume_m3),
      contact_angle_rad_(contact_angle_rad),
      min_radius_m_(min_radius_m),
      max_radius_m_(max_radius_m) {
  if (!(volume_m3 > 0.0) || !std::isfinite(volume_m3))
    throw std::invalid_argument("liquid bridge volume must be > 0 and finite (got " +
                                std::to_string(volume_m3) + " m^3)");
  if (!(contact_angle_rad >= 0.0 && contact_angle_rad < 0.5 * kPi))
    throw std::invalid_argument("contact angle must be in [0, pi/2) rad (got " +
                                std::to_string(contact_angle_rad) + ")");
  if (!(min_radius_m > 0.0 && max_radius_m >= min_radius_m && std::isfinite(max_radius_m)))
    throw std::invalid_argument("liquid bridge table: radii must satisfy 0 < min <= max");
  rupture_half_separation_m_ = 0.5 * lian_rupture_gap_m(volume_m3, contact_angle_rad);
  radius_step_m_ = (max_radius_m - min_radius_m) / static_cast<double>(kRadiusNodes - 1);
  values_.resize(kRadiusNodes * kPaddedRow);
  for (std::size_t i = 0; i < kRadiusNodes; ++i) {
    const double R = min_radius_m + radius_step_m_ * static_cast<double>(i);
    for (std::size_t j = 0; j < kSeparationNodes; ++j) {
      const double s = rupture_half_separation_m_ * static_cast<double>(j) /
                       static_cast<double>(kSeparationNodes - 1);
      const auto phi = half_filling_angle_rad(R, s, volume_m3, contact_angle_rad);
      if (!phi)
        throw std::invalid_argument(
            "liquid bridge: V_br / R^3 = " + std::to_string(volume_m3 / (R * R * R)) +
            " is beyond the pendular range at R = " + std::to_string(R * 1e3) +
            " mm (no toroidal bridge of that volume up to rupture); lower the moisture");
      const BridgeShape b = bridge_shape(R, s, *phi, contact_angle_rad);
      values_[i * kPaddedRow + j + 1] = kPi * b.neck_radius_m *
                                        (b.meridian_radius_m + b.neck_radius_m) /
                                        (b.meridian_radius_m * R);
    }
    // The linear extrapolation one node beyond either end, stored so that the lookup needs no
    // test for the ends.
    double* row = &values_[i * kPaddedRow + 1];
    row[-1] = node(row, kSeparationNodes, -1);
    row[kSeparationNodes] = node(row, kSeparationNodes, kSeparationNodes);
  }
}

double LiquidBridgeTable::force_per_tension_m(double half_separation_m, double radius_m) const {
  std::size_t js, ir;
  double ts, tr;
  locate(half_separation_m / rupture_half_separation_m_ * (kSeparationNodes - 1), kSeparationNodes,
         js, ts);
  const auto along_separation = [&](std::ptrdiff_t row) {
    row = std::clamp<std::ptrdiff_t>(row, 0, kRadiusNodes - 1);
    const double* v = &values_[static_cast<std::size_t>(row) * kPaddedRow + js];  // node js - 1
    return catmull_rom(v[0], v[1], v[2], v[3], ts);
  };
  double value;
  if (radius_step_m_ <= 0.0) {  // one size: every row is the same
    value = along_separation(0);
  } else {
    locate((radius_m - min_radius_m_) / radius_step_m_, kRadiusNodes, ir, tr);
    const auto i = static_cast<std::ptrdiff_t>(ir);
    const double f1 = along_separation(i), f2 = along_separation(i + 1);
    const double f0 = i > 0 ? along_separation(i - 1) : 2.0 * f1 - f2;
    const double f3 =
        i + 2 < static_cast<std::ptrdiff_t>(kRadiusNodes) ? along_separation(i + 2) : 2.0 * f2 - f1;
    value = catmull_rom(f0, f1, f2, f3, tr);
  }
  return value * radius_m;
}

namespace {
// LiquidBridgeTable::gap_forces_N over the table's nodes (values: rows of padded_row values,
// each starting at its node -1). Line for line the arithmetic of force_N, derjaguin_radius_m,
// locate and force_per_tension_m, with their branches as selects (this file is compiled with
// -fno-trapping-math, so that both sides may be computed); tests/sim_core/test_liquid_bridge.cpp
// compares the two bit for bit.
WETBASE_KERNEL_CLONES
void gap_forces_batch(const double* values, int separation_nodes, int radius_nodes, int padded_row,
                      double rupture_half_separation_m, double min_radius_m, double radius_step_m,
                      double surface_tension_N_per_m, const double* __restrict overlap_m,
                      const double* __restrict radius_a_m, const double* __restrict radius_b_m,
                      double* __restrict force_N, std::size_t count) {
  const double last_separation = static_cast<double>(separation_nodes - 1);
  const double last_radius = static_cast<double>(radius_nodes - 1);
  const bool one_size = radius_step_m <= 0.0;
  for (std::size_t l = 0; l < count; ++l) {
    const double s = -0.5 * overlap_m[l];
    const double ra = radius_a_m[l], rb = radius_b_m[l];
    const double radius = 2.0 * ra * rb / (ra + rb);
    // locate(), with a NaN sent to node 0 instead of to an index out of the table.
    double xs = s / rupture_half_separation_m * last_separation;
    xs = xs > 0.0 ? xs : 0.0;
    xs = last_separation < xs ? last_separation : xs;
    const int js = std::min(static_cast<int>(xs), separation_nodes - 2);
    const double ts = xs - static_cast<double>(js);
    double xr = (radius - min_radius_m) / radius_step_m;
    xr = xr > 0.0 ? xr : 0.0;
    xr = last_radius < xr ? last_radius : xr;
    const int ir = one_size ? 0 : std::min(static_cast<int>(xr), radius_nodes - 2);
    const double tr = xr - static_cast<double>(ir);
    // Node js - 1 of rows ir - 1 .. ir + 2 (clamped to the table), as int offsets so that the
    // loads become gathers.
    const int row0 = std::max(ir - 1, 0) * padded_row + js;
    const int row1 = ir * padded_row + js;
    const int row2 = (ir + 1) * padded_row + js;
    const int row3 = std::min(ir + 2, radius_nodes - 1) * padded_row + js;
    const double a0 =
        catmull_rom(values[row0], values[row0 + 1], values[row0 + 2], values[row0 + 3], ts);
    const double f1 =
        catmull_rom(values[row1], values[row1 + 1], values[row1 + 2], values[row1 + 3], ts);
    const double f2 =
        catmull_rom(values[row2], values[row2 + 1], values[row2 + 2], values[row2 + 3], ts);
    const double a3 =
        catmull_rom(values[row3], values[row3 + 1], values[row3 + 2], values[row3 + 3], ts);
    const double f0 = ir > 0 ? a0 : 2.0 * f1 - f2;
    const double f3 = ir + 2 < radius_nodes ? a3 : 2.0 * f2 - f1;
    const double value = one_size ? f1 : catmull_rom(f0, f1, f2, f3, tr);
    force_N[l] = s > rupture_half_separation_m ? 0.0 : surface_tension_N_per_m * (value * radius);
  }
}
}  // namespace

void LiquidBridgeTable::gap_forces_N(double surface_tension_N_per_m, const double* overlap_m,
                                     const double* radius_a_m, const double* radius_b_m,
                                     double* force_N, std::size_t count) const {
  gap_forces_batch(values_.data(), static_cast<int>(kSeparationNodes),
                   static_cast<int>(kRadiusNodes), static_cast<int>(kPaddedRow),
                   rupture_half_separation_m_, min_radius_m_, radius_step_m_,
                   surface_tension_N_per_m, overlap_m, radius_a_m, radius_b_m, force_N, count);
}

double water_volume_m3(double moisture_fraction, double dry_particle_mass_kg) {
  constexpr double kWaterDensityKgPerM3 = 1000.0;
  return moisture_fraction * dry_particle_mass_kg / kWaterDensityKgPerM3;
}

std::size_t pairs_within_half_separation(std::span<const Vec3> positions_m,
                                         std::span<const double> radii_m,
                                         double half_separation_m) {
  const std::size_t n = positions_m.size();
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(),
            [&](std::uint32_t a, std::uint32_t b) { return positions_m[a].x < positions_m[b].x; });
  const double max_radius = n ? *std::max_element(radii_m.begin(), radii_m.end()) : 0.0;
  const double gap = 2.0 * half_separation_m;
  std::size_t count = 0;
  for (std::size_t a = 0; a < n; ++a) {
    const std::uint32_t i = order[a];
    const double reach_x = radii_m[i] + max_radius + gap;
    for (std::size_t b = a + 1; b < n; ++b) {
      const std::uint32_t j = order[b];
      if (positions_m[j].x - positions_m[i].x > reach_x)
        break;
      const double reach = radii_m[i] + radii_m[j] + gap;
      if (norm_sq(positions_m[j] - positions_m[i]) <= reach * reach)
        ++count;
    }
  }
  return count;
}

BridgeDistribution distribute_water(std::span<const Vec3> positions_m,
                                    std::span<const double> radii_m, double water_volume_m3,
                                    double contact_angle_rad) {
  if (!(water_volume_m3 > 0.0) || !std::isfinite(water_volume_m3))
    throw std::invalid_argument("water volume must be > 0 and finite (got " +
                                std::to_string(water_volume_m3) + " m^3)");
  BridgeDistribution d;
  d.water_volume_m3 = water_volume_m3;
  const double lian = 0.5 * (1.0 + 0.5 * contact_angle_rad);
  const auto map = [&](double s) {  // S_cr of the bridges that N_b(s) pairs would hold
    const std::size_t nb = pairs_within_half_separation(positions_m, radii_m, s);
    return nb == 0 ? std::numeric_limits<double>::infinity()
                   : lian * std::cbrt(water_volume_m3 / static_cast<double>(nb));
  };
  double lo = 0.0, hi = radii_m.empty() ? 0.0 : *std::max_element(radii_m.begin(), radii_m.end());
  for (int grow = 0; hi - map(hi) < 0.0; ++grow) {
    if (grow > 40 || !(hi > 0.0))
      throw std::invalid_argument(
          "moisture: no two particles are close enough to share a liquid bridge");
    hi *= 2.0;
  }
  for (d.iterations = 0; d.iterations < 100 && hi - lo > 1e-12 * hi; ++d.iterations) {
    const double mid = 0.5 * (lo + hi);
    (mid - map(mid) < 0.0 ? lo : hi) = mid;
  }
  d.bridges = pairs_within_half_separation(positions_m, radii_m, hi);
  d.bridge_volume_m3 = water_volume_m3 / static_cast<double>(d.bridges);
  d.critical_half_separation_m = lian * std::cbrt(d.bridge_volume_m3);
  // The counts jump; at the jump the bridges' own reach must still take in some pairs, else the
  // water is too little to span the gaps there are (no touching pairs, small V_w).
  if (pairs_within_half_separation(positions_m, radii_m, d.critical_half_separation_m) == 0)
    throw std::invalid_argument(
        "moisture: no two particles are close enough to share a liquid bridge of this volume");
  return d;
}

double scaled_surface_tension_N_per_m(double prototype_tension_N_per_m, double dem_diameter_m,
                                      double prototype_diameter_m) {
  const double ratio = dem_diameter_m / prototype_diameter_m;
  return ratio * ratio * prototype_tension_N_per_m;
}

LiquidBridgeMoisture liquid_bridge_law(double surface_tension_N_per_m, double bridge_volume_m3,
                                       double contact_angle_rad, double min_radius_m,
                                       double max_radius_m) {
  LiquidBridgeMoisture law;
  law.surface_tension_N_per_m = surface_tension_N_per_m;
  law.table = std::make_shared<const LiquidBridgeTable>(bridge_volume_m3, contact_angle_rad,
                                                        min_radius_m, max_radius_m);
  return law;
}

LiquidBridgeMoisture liquid_bridge_law(const LiquidBridgeSpec& spec,
                                       std::span<const Vec3> positions_m,
                                       std::span<const double> radii_m,
                                       std::span<const double> masses_kg,
                                       BridgeDistribution& distribution) {
  if (!(spec.moisture_fraction > 0.0) || !(spec.moisture_fraction <= 1.0))
    throw std::invalid_argument("moisture content must be in (0, 100] % of the dry mass (got " +
                                std::to_string(100.0 * spec.moisture_fraction) + " %)");
  const double dry_mass = std::accumulate(masses_kg.begin(), masses_kg.end(), 0.0);
  distribution =
      distribute_water(positions_m, radii_m, water_volume_m3(spec.moisture_fraction, dry_mass),
                       spec.contact_angle_rad);
  const auto [lo, hi] = std::minmax_element(radii_m.begin(), radii_m.end());
  return liquid_bridge_law(spec.surface_tension_N_per_m, distribution.bridge_volume_m3,
                           spec.contact_angle_rad, *lo, *hi);
}

}  // namespace wetbase::sim
