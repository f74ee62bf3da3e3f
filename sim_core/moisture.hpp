#pragma once

#include <cmath>
#include <memory>
#include <numbers>
#include <variant>

#include "sim_core/liquid_bridge.hpp"

namespace wetbase::sim {

// Moisture force laws (attractive, along the contact normal, F_m >= 0). Each law is a small
// value type with the same three members, so that the pair loop is instantiated once per law
// and a dry scene runs a kernel with no moisture code in it (kActive == false folds away).
//   force_N(overlap, r1, r2)   moisture force for overlap delta_n (> 0 touching, < 0 gap)
//   max_range_m(max_radius)    largest gap at which any pair of the scene still attracts
// The laws act between particles only; contacts with walls and bodies are dry (docs/step.md).

// Dry: no moisture force, no extra neighbour range.
struct NoMoisture {
  static constexpr bool kActive = false;
  static constexpr double force_N(double, double, double) { return 0.0; }
  static constexpr double max_range_m(double) { return 0.0; }
};

// PFC macro form of the exponential law (memo eq 10): one global F_max, R_m and S_cr.
//   F_m = F_max                         delta_n > 0
//       = F_max exp(delta_n / (2 R_m))  -2 S_cr <= delta_n <= 0
//       = 0                             delta_n < -2 S_cr
struct ExponentialMoisture {
  static constexpr bool kActive = true;
  double max_force_N = 0.0;  // F_max (unit: N)
  // R_m (unit: m); 0 stands for the volume-averaged radius of the scene's particles,
  // sum r^4 / sum r^3, as the PFC scripts set it (am_Rm = am_volrad, report Fig 106). World
  // replaces it by that value (resolve_moisture).
  double bulk_radius_m = 0.0;
  double critical_half_separation_m = 0.0;  // S_cr (unit: m)

  double force_N(double overlap_m, double, double) const {
    if (overlap_m > 0.0)
      return max_force_N;
    if (overlap_m < -2.0 * critical_half_separation_m)
      return 0.0;
    return max_force_N * std::exp(overlap_m / (2.0 * bulk_radius_m));
  }
  double max_range_m(double) const { return 2.0 * critical_half_separation_m; }
};

// Suction form of Models II and III (report eqs 19-20): per pair R0 = (r1 + r2) / 2,
// F_max = tau pi R0^2, R_m = R0, and the bridge breaks at 2 s >= R0, i.e. S_cr = R0 / 2,
// so F_m = F_max exp(-s / R0) with half-separation s = -delta_n / 2.
struct SuctionMoisture {
  static constexpr bool kActive = true;
  double suction_Pa = 0.0;  // tau_DEM,eq (unit: Pa)

  double force_N(double overlap_m, double radius_a_m, double radius_b_m) const {
    const double r0 = 0.5 * (radius_a_m + radius_b_m);
    const double max_force = suction_Pa * std::numbers::pi * r0 * r0;
    if (overlap_m > 0.0)
      return max_force;
    if (-overlap_m >= r0)
      return 0.0;  // 2 s >= R0: bridge ruptured
    return max_force * std::exp(overlap_m / (2.0 * r0));
  }
  double max_range_m(double max_radius_m) const { return max_radius_m; }
};

// Liquid bridges of Model I (report chapter 5, sim_core/liquid_bridge.hpp): every pair within
// the rupture distance holds a bridge of the same volume V_br; the force comes from the table of
// eq 9 / eq 12 built once for V_br, at the pair's half-separation and Derjaguin radius. Touching
// pairs take the s = 0 force. The law is sized from the settled specimen (distribute_water).
struct LiquidBridgeMoisture {
  static constexpr bool kActive = true;
  double surface_tension_N_per_m = 0.0;  // gamma_DEM
  std::shared_ptr<const LiquidBridgeTable> table;

  double force_N(double overlap_m, double radius_a_m, double radius_b_m) const {
    if (overlap_m >= 0.0)
      return contact_force_N(radius_a_m, radius_b_m);
    const double s = -0.5 * overlap_m;
    if (s > table->rupture_half_separation_m())
      return 0.0;
    return surface_tension_N_per_m *
           table->force_per_tension_m(s, derjaguin_radius_m(radius_a_m, radius_b_m));
  }
  // The force of a touching or overlapping pair (s = 0) depends on the radii alone, so World
  // evaluates it once per list build for each pair (NeighborList::moisture_contact_force_N)
  // instead of interpolating the table at every step.
  double contact_force_N(double radius_a_m, double radius_b_m) const {
    return surface_tension_N_per_m *
           table->force_per_tension_m(0.0, derjaguin_radius_m(radius_a_m, radius_b_m));
  }
  // force_N of lanes [0, count) that all have a gap (overlap < 0), in one vectorised call.
  void gap_forces_N(const double* overlap_m, const double* radius_a_m, const double* radius_b_m,
                    double* force_N, std::size_t count) const {
    table->gap_forces_N(surface_tension_N_per_m, overlap_m, radius_a_m, radius_b_m, force_N, count);
  }
  double max_range_m(double) const { return 2.0 * table->rupture_half_separation_m(); }
};

// Physical inputs of Model I: gravimetric moisture content and the DEM surface tension.
struct LiquidBridgeSpec {
  double moisture_fraction = 0.0;                                  // water mass / dry particle mass
  double surface_tension_N_per_m = kReferenceSurfaceTensionNPerM;  // gamma_DEM (eq 13)
  double contact_angle_rad = 0.0;
};

// The law for bridges of a known volume over radii [min, max] (the table is built here).
LiquidBridgeMoisture liquid_bridge_law(double surface_tension_N_per_m, double bridge_volume_m3,
                                       double contact_angle_rad, double min_radius_m,
                                       double max_radius_m);
// Sizes the bridges for particles as they lie (distribute_water) and builds the law; the
// distribution is returned through `distribution`.
LiquidBridgeMoisture liquid_bridge_law(const LiquidBridgeSpec& spec,
                                       std::span<const Vec3> positions_m,
                                       std::span<const double> radii_m,
                                       std::span<const double> masses_kg,
                                       BridgeDistribution& distribution);

#ifdef WETBASE_DRY_ONLY
// Benchmark-only build (cmake -DWETBASE_DRY_ONLY=ON): no moisture law compiled in, to show
// that the dry kernel is as fast with the moisture laws present
// (docs/decisions.md#moisture-variant).
using MoistureLaw = std::variant<NoMoisture>;
#else
using MoistureLaw =
    std::variant<NoMoisture, ExponentialMoisture, SuctionMoisture, LiquidBridgeMoisture>;
#endif

}  // namespace wetbase::sim
