#include "sim_core/time_step.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "sim_core/material.hpp"

namespace wetbase::sim {

double hertz_collision_time_s(double effective_mass_kg, double effective_radius_m,
                              double effective_modulus_Pa, double impact_speed_m_per_s) {
  return 2.868 * std::pow(effective_mass_kg * effective_mass_kg /
                              (effective_radius_m * effective_modulus_Pa * effective_modulus_Pa *
                               impact_speed_m_per_s),
                          0.2);
}

StableStep stable_time_step(const SceneDef& scene) {
  StableStep out;
  out.rayleigh_time_s = kInfinite;
  out.hertz_collision_time_s = kInfinite;
  // Smallest radius per particle material.
  std::map<std::uint32_t, double> min_radius;
  for (const ParticleDef& p : scene.particles) {
    auto [it, inserted] = min_radius.emplace(p.material, p.radius_m);
    if (!inserted)
      it->second = std::min(it->second, p.radius_m);
  }
  const double v = scene.design_impact_speed_m_per_s;
  const auto consider = [&](const Material& a, double ra, const Material& b, double rb, double mb,
                            const std::string& what) {
    const double ma = sphere_mass_kg(a, ra);
    const double t = hertz_collision_time_s(harmonic_pair(ma, mb), harmonic_pair(ra, rb),
                                            mix_materials(a, b).effective_youngs_modulus_Pa, v);
    if (t < out.hertz_collision_time_s) {
      out.hertz_collision_time_s = t;
      out.limiting_contact = what;
    }
  };
  for (const auto& [mat, r] : min_radius) {
    const Material& m = scene.materials[mat];
    const double shear = m.youngs_modulus_Pa / (2.0 * (1.0 + m.poisson_ratio));
    const double t_r = std::numbers::pi * r * std::sqrt(m.density_kg_per_m3 / shear) /
                       (0.1631 * m.poisson_ratio + 0.8766);
    out.rayleigh_time_s = std::min(out.rayleigh_time_s, t_r);
    for (const auto& [mat2, r2] : min_radius) {
      consider(m, r, scene.materials[mat2], r2, sphere_mass_kg(scene.materials[mat2], r2),
               "particle-particle");
    }
    if (scene.container.has_floor || scene.container.has_cylinder) {
      consider(m, r, scene.materials[scene.container.material], kInfinite, kInfinite,
               "particle-container");
    }
    for (const BodyDef& b : scene.bodies) {
      const double rb = b.shape == BodyShape::kConeRod ? b.tip_radius_m : kInfinite;
      consider(m, r, scene.materials[b.material], rb, kInfinite, "particle-body '" + b.name + "'");
    }
  }
  if (min_radius.empty())
    return out;
  const double half_alpha = 0.5 * scene.damping_alpha;
  const double dashpot = std::sqrt(1.0 + half_alpha * half_alpha) - half_alpha;
  out.time_step_s = scene.time_step_safety * dashpot *
                    std::min(0.2 * out.rayleigh_time_s, out.hertz_collision_time_s / 20.0);
  return out;
}

}  // namespace wetbase::sim
