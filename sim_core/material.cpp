#include "sim_core/material.hpp"

#include <cmath>
#include <numbers>

namespace wetbase::sim {

MaterialPair mix_materials(const Material& a, const Material& b) {
  const double inv_e = (1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus_Pa +
                       (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus_Pa;
  const double inv_g =
      2.0 * (1.0 + a.poisson_ratio) * (2.0 - a.poisson_ratio) / a.youngs_modulus_Pa +
      2.0 * (1.0 + b.poisson_ratio) * (2.0 - b.poisson_ratio) / b.youngs_modulus_Pa;
  return {1.0 / inv_e, 1.0 / inv_g};
}

double harmonic_pair(double a, double b) {
  if (std::isinf(a))
    return b;
  if (std::isinf(b))
    return a;
  return a * b / (a + b);
}

PairCoefficients pair_coefficients(const MaterialPair& mix, double radius_a_m, double mass_a_kg,
                                   double radius_b_m, double mass_b_kg, double damping_alpha) {
  const double sqrt_r = std::sqrt(harmonic_pair(radius_a_m, radius_b_m));
  const double m_eff = harmonic_pair(mass_a_kg, mass_b_kg);
  PairCoefficients c;
  c.normal_stiffness = 4.0 / 3.0 * sqrt_r * mix.effective_youngs_modulus_Pa;         // A.3
  c.tangential_stiffness = 8.0 * sqrt_r * mix.effective_shear_modulus_Pa;            // A.4
  c.normal_damping = damping_alpha * std::sqrt(m_eff * c.normal_stiffness);          // A.5
  c.tangential_damping = damping_alpha * std::sqrt(m_eff * c.tangential_stiffness);  // A.6
  return c;
}

PairCoefficients pair_coefficients(const Material& a, double radius_a_m, double mass_a_kg,
                                   const Material& b, double radius_b_m, double mass_b_kg,
                                   double damping_alpha) {
  return pair_coefficients(mix_materials(a, b), radius_a_m, mass_a_kg, radius_b_m, mass_b_kg,
                           damping_alpha);
}

double sphere_mass_kg(const Material& m, double radius_m) {
  return m.density_kg_per_m3 * 4.0 / 3.0 * std::numbers::pi * radius_m * radius_m * radius_m;
}

}  // namespace wetbase::sim
