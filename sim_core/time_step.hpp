#pragma once

#include <string>

#include "sim_core/scene.hpp"

namespace wetbase::sim {

// Automatic time step, from the two classical DEM limits of the stiffest and lightest contact:
//  - Rayleigh time of the smallest particle of each material,
//      t_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766),   step <= 0.2 t_R;
//  - Hertz collision time at the scene's design impact speed v,
//      t_H = 2.868 (m*^2 / (R* E*^2 v))^(1/5),            step <= t_H / 20;
// (velocity Verlet on a Hertz contact goes unstable near t_H / 2, so t_H / 20 keeps a factor 10;
// for the report's class5 LWD scene this gives 0.97 us, the report's own 1 us),
// reduced by F(alpha / 2) = sqrt(1 + (alpha/2)^2) - alpha/2 for the dashpots (memo eq 19, 21),
// and multiplied by SceneDef::time_step_safety.
struct StableStep {
  double time_step_s = 0.0;
  double rayleigh_time_s = 0.0;         // smallest over the scene's particles
  double hertz_collision_time_s = 0.0;  // smallest over the scene's contact types
  std::string limiting_contact;         // which contact set the Hertz limit
};

StableStep stable_time_step(const SceneDef& scene);

// Hertz contact duration of an undamped collision (the closed form the limit above uses).
double hertz_collision_time_s(double effective_mass_kg, double effective_radius_m,
                              double effective_modulus_Pa, double impact_speed_m_per_s);

}  // namespace wetbase::sim
