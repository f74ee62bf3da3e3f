#pragma once

#include <limits>

namespace wetbase::sim {

// Elastic solid from which particles, walls and bodies are made.
struct Material {
  double youngs_modulus_Pa = 29e9;    // (unit: Pa)
  double poisson_ratio = 0.15;        // (unit: dimensionless)
  double density_kg_per_m3 = 2650.0;  // (unit: kg/m^3)
};

// Report section 4.1: granite particles, steel LWD/DCP parts.
inline constexpr Material kGranite{29e9, 0.15, 2650.0};
inline constexpr Material kSteel{210e9, 0.3, 7850.0};

// Default friction and damping constants of the report (section 4.1, appendix A).
inline constexpr double kDefaultParticleFriction = 0.4;  // particle-particle mu
inline constexpr double kDefaultWallFriction = 0.3;      // particle-wall / body mu
inline constexpr double kDefaultDampingAlpha = 0.07;     // Tsuji alpha, restitution ~0.9

// Radius and mass of a wall or rigid body in the pair formulas (memo eq 17).
inline constexpr double kInfinite = std::numeric_limits<double>::infinity();

// Material-pair part of the coefficients, mixed once per pair of materials (report A.8, A.9).
struct MaterialPair {
  double effective_youngs_modulus_Pa = 0.0;  // E_eff (A.8)
  double effective_shear_modulus_Pa = 0.0;   // G_eff (A.9)
};
MaterialPair mix_materials(const Material& a, const Material& b);

// Hertz-Mindlin / Tsuji coefficients of one contact (report A.3-A.6, memo eqs 14-16).
struct PairCoefficients {
  double normal_stiffness = 0.0;      // k_n (unit: N/m^1.5)
  double tangential_stiffness = 0.0;  // k_t (unit: N/m^1.5)
  double normal_damping = 0.0;        // eta_n (unit: N s/m^1.25)
  double tangential_damping = 0.0;    // eta_t (unit: N s/m^1.25)
};

// Effective radius or mass of a pair, 1/(1/a + 1/b), with kInfinite for a wall (memo eq 17).
double harmonic_pair(double a, double b);

// Coefficients for bodies of radius R and mass m (either may be kInfinite for a wall).
PairCoefficients pair_coefficients(const MaterialPair& mix, double radius_a_m, double mass_a_kg,
                                   double radius_b_m, double mass_b_kg, double damping_alpha);

// Same, from materials directly (used by tests and the time-step estimate).
PairCoefficients pair_coefficients(const Material& a, double radius_a_m, double mass_a_kg,
                                   const Material& b, double radius_b_m, double mass_b_kg,
                                   double damping_alpha);

double sphere_mass_kg(const Material& m, double radius_m);

}  // namespace wetbase::sim
