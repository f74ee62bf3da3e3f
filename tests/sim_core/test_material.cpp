#include <catch2/catch.hpp>
#include <cstdio>

#include "sim_core/material.hpp"

using namespace wetbase::sim;

namespace {
// Relative-error matcher: the report prints 3 significant figures, so 0.5 % is the tolerance
// that its rounding allows (half a unit in the third digit is up to 0.6 % of 1.02; see below).
bool within(double got, double want, double rel) {
  return std::abs(got - want) <= rel * std::abs(want);
}
}  // namespace

TEST_CASE("pair coefficients reproduce report Table 3", "[engine][material]") {
  // Table 3: granite spheres of 7 mm and 22 mm *diameter*, alpha 0.07.
  struct Row {
    double d1_mm, d2_mm, kn, kt, eta_n, eta_t;
  };
  const Row rows[] = {{7, 7, 8.27e8, 1.14e9, 31.1, 36.5},
                      {7, 22, 1.02e9, 1.40e9, 48.0, 56.3},
                      {22, 22, 1.47e9, 2.02e9, 230.0, 271.0}};
  for (const Row& r : rows) {
    const double r1 = 0.5e-3 * r.d1_mm, r2 = 0.5e-3 * r.d2_mm;
    const PairCoefficients c = pair_coefficients(kGranite, r1, sphere_mass_kg(kGranite, r1),
                                                 kGranite, r2, sphere_mass_kg(kGranite, r2), 0.07);
    INFO("pair " << r.d1_mm << " mm & " << r.d2_mm << " mm");
    std::printf(
        "Table 3 %g & %g mm: k_n %.4g (%.3g), k_t %.4g (%.3g), eta_n %.4g (%.3g), eta_t %.4g "
        "(%.3g)\n",
        r.d1_mm, r.d2_mm, c.normal_stiffness, r.kn, c.tangential_stiffness, r.kt, c.normal_damping,
        r.eta_n, c.tangential_damping, r.eta_t);
    // 0.5 % covers rounding to 3 significant figures except 1.02e9 (printed from 1.0192e9,
    // itself within 0.1 %); every value is checked at 0.5 %.
    CHECK(within(c.normal_stiffness, r.kn, 0.005));
    CHECK(within(c.tangential_stiffness, r.kt, 0.005));
    CHECK(within(c.normal_damping, r.eta_n, 0.005));
    CHECK(within(c.tangential_damping, r.eta_t, 0.005));
  }
}

TEST_CASE("pair coefficients reproduce the memo's two-sphere example", "[engine][material]") {
  // Memo 1.4.1: two 10 mm granite spheres; k_n 9.89e8, k_t 1.36e9, gamma_n 57.98, gamma_t 68.00.
  const double r = 0.005, m = sphere_mass_kg(kGranite, r);
  CHECK(within(m, 1.388e-3, 0.001));
  const PairCoefficients c = pair_coefficients(kGranite, r, m, kGranite, r, m, 0.07);
  std::printf(
      "memo two spheres: k_n %.4g (9.89e8), k_t %.4g (1.36e9), gamma_n %.4g (57.98), gamma_t %.4g "
      "(68.00)\n",
      c.normal_stiffness, c.tangential_stiffness, c.normal_damping, c.tangential_damping);
  CHECK(within(c.normal_stiffness, 9.89e8, 0.005));
  CHECK(within(c.tangential_stiffness, 1.36e9, 0.005));
  CHECK(within(c.normal_damping, 57.98, 0.005));
  CHECK(within(c.tangential_damping, 68.00, 0.005));
  // Intermediate values the memo prints: E_eff 14.834 GPa, G_eff 3.408 GPa.
  const MaterialPair mix = mix_materials(kGranite, kGranite);
  CHECK(within(mix.effective_youngs_modulus_Pa, 14.834e9, 1e-4));
  CHECK(within(mix.effective_shear_modulus_Pa, 3.408e9, 1e-3));
}

TEST_CASE("a wall has infinite radius and mass (memo eq 17)", "[engine][material]") {
  const double r = 0.005, m = sphere_mass_kg(kGranite, r);
  const PairCoefficients wall =
      pair_coefficients(kGranite, r, m, kSteel, kInfinite, kInfinite, 0.07);
  const MaterialPair mix = mix_materials(kGranite, kSteel);
  CHECK(within(wall.normal_stiffness, 4.0 / 3.0 * std::sqrt(r) * mix.effective_youngs_modulus_Pa,
               1e-12));
  CHECK(within(wall.normal_damping, 0.07 * std::sqrt(m * wall.normal_stiffness), 1e-12));
}
