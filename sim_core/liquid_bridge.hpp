#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "sim_core/vec3.hpp"

namespace wetbase::sim {

// Moisture Model I (report chapter 5): a pendular liquid bridge between two spheres of radius R
// whose surfaces are 2 s apart (s = half-separation), with a toroidal (circular) meridian
// (Lian et al. 1993), half-filling angle phi and contact angle theta:
//   r1 = R (s/R + 1 - cos phi) / cos(phi + theta)                        (eq 10, meridian)
//   r2 = R sin phi - r1 (1 - sin(phi + theta))                           (eq 11, neck)
//   F  = pi gamma r2 (r1 + r2) / r1                                      (eq 9, gorge method)
// and phi follows from the bridge volume V (eq 12, solved numerically). Unequal spheres use the
// Derjaguin radius R = 2 R1 R2 / (R1 + R2); touching and overlapping pairs take the s = 0 force.

struct BridgeShape {
  double meridian_radius_m = 0.0;  // r1
  double neck_radius_m = 0.0;      // r2
};

BridgeShape bridge_shape(double radius_m, double half_separation_m, double half_filling_angle_rad,
                         double contact_angle_rad);

// Liquid volume between the toroidal meniscus and the two spherical caps, integrated in closed
// form; for theta = 0 it is the report's eq 12 (tests/sim_core/test_liquid_bridge.cpp).
double bridge_volume_m3(double radius_m, double half_separation_m, double half_filling_angle_rad,
                        double contact_angle_rad);

// Eq 12 solved for phi by bracketing and bisection; empty when no pendular bridge of that volume
// exists at that separation (the volume exceeds what phi < pi/2 - theta can hold).
std::optional<double> half_filling_angle_rad(double radius_m, double half_separation_m,
                                             double volume_m3, double contact_angle_rad);

// Eq 9 from the direct solve of eq 12 (slow: the reference for the table); 0 beyond rupture.
double bridge_force_direct_N(double radius_m, double half_separation_m, double volume_m3,
                             double contact_angle_rad, double surface_tension_N_per_m);

// Rupture gap (full surface separation 2 s) of Lian et al. 1993: (1 + theta/2) V^(1/3). With
// theta = 0 it is the report's V_br = (2 S_cr)^3.
double lian_rupture_gap_m(double volume_m3, double contact_angle_rad);

double derjaguin_radius_m(double radius_a_m, double radius_b_m);

// F / (gamma R) tabulated once per scene for its bridge volume and contact angle, over the
// normalised half-separation u = s / S_cr in [0, 1] and the Derjaguin radius in the scene's
// range, interpolated by Catmull-Rom cubics in both. The test bounds its error against the
// direct solve.
class LiquidBridgeTable {
 public:
  static constexpr std::size_t kSeparationNodes = 65;
  static constexpr std::size_t kRadiusNodes = 33;

  // Throws std::invalid_argument naming the quantity when the bridge is not pendular for some
  // radius in [min_radius_m, max_radius_m] (no solution of eq 12 up to rupture).
  LiquidBridgeTable(double volume_m3, double contact_angle_rad, double min_radius_m,
                    double max_radius_m);

  double volume_m3() const { return volume_m3_; }
  double contact_angle_rad() const { return contact_angle_rad_; }
  double min_radius_m() const { return min_radius_m_; }
  double max_radius_m() const { return max_radius_m_; }
  double rupture_half_separation_m() const { return rupture_half_separation_m_; }

  // F / gamma (unit: m) at half-separation s (clamped to [0, S_cr]; callers cut at S_cr) and
  // Derjaguin radius r (clamped to the table's radius range).
  double force_per_tension_m(double half_separation_m, double radius_m) const;

  // Bridge forces (unit: N) at surface tension gamma for lanes [0, count), each a pair with a
  // gap (overlap_m[l] < 0) between spheres of radii radius_a_m[l] and radius_b_m[l]: bit for
  // bit gamma * force_per_tension_m(s, R) at s = -overlap / 2 and the Derjaguin radius R, and
  // 0 beyond rupture, as LiquidBridgeMoisture::force_N. Vectorised (AVX-512 and AVX2 clones),
  // for the pair pass, which meets about 2.5 such pairs per particle and step.
  void gap_forces_N(double surface_tension_N_per_m, const double* overlap_m,
                    const double* radius_a_m, const double* radius_b_m, double* force_N,
                    std::size_t count) const;

 private:
  double volume_m3_, contact_angle_rad_, min_radius_m_, max_radius_m_;
  double rupture_half_separation_m_, radius_step_m_;
  // F / (gamma R), [radius node][separation node + 1], each row with the extrapolated nodes
  // -1 and kSeparationNodes at its ends.
  static constexpr std::size_t kPaddedRow = kSeparationNodes + 2;
  std::vector<double> values_;
};

// Moisture distribution of Model I: total water V_w shared by N_b equal bridges, V_br = V_w / N_b,
// S_cr from V_br by Lian's rupture distance ((2 S_cr)^3 = V_br for theta = 0), and N_b the pairs
// whose half-separation is at most S_cr.
struct BridgeDistribution {
  double water_volume_m3 = 0.0;
  double bridge_volume_m3 = 0.0;
  double critical_half_separation_m = 0.0;  // S_cr
  std::size_t bridges = 0;                  // N_b
  int iterations = 0;
};

// Gravimetric moisture content (fraction of dry mass) to water volume (water 1000 kg/m^3).
double water_volume_m3(double moisture_fraction, double dry_particle_mass_kg);

// Solves V_br = V_w / N_b(S_cr) and S_cr = S(V_br) together: the fixed-point map
// S -> S(V_w / N_b(S)) is non-increasing in S, so its fixed point is found by bisection on
// S - map(S), which converges where the plain iteration can cycle between two counts. Throws
// std::invalid_argument when no two particles can share a bridge.
BridgeDistribution distribute_water(std::span<const Vec3> positions_m,
                                    std::span<const double> radii_m, double water_volume_m3,
                                    double contact_angle_rad);

// Pairs whose surfaces are at most 2 s apart (touching and overlapping pairs included).
std::size_t pairs_within_half_separation(std::span<const Vec3> positions_m,
                                         std::span<const double> radii_m, double half_separation_m);

// Surface tension scaling of eq 13: gamma_DEM = (R_DEM / R_prototype)^2 gamma_prototype. The
// report's gamma* = 7.56 N/m is water (0.0756 N/m) at a 1 mm prototype and a 10 mm DEM size.
inline constexpr double kWaterSurfaceTensionNPerM = 0.0756;
inline constexpr double kReferenceSurfaceTensionNPerM = 7.56;  // gamma*
double scaled_surface_tension_N_per_m(double prototype_tension_N_per_m, double dem_diameter_m,
                                      double prototype_diameter_m);

}  // namespace wetbase::sim
