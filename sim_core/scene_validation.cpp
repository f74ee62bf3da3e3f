// Scene validation: every field of a SceneDef checked once, at World's construction, each
// failure a SceneError naming the field.

#include <cmath>
#include <string>
#include <variant>

#include "sim_core/world.hpp"
#include "sim_core/world_internal.hpp"

namespace wetbase::sim {

namespace {

void require(bool ok, const std::string& field, const std::string& what, double got) {
  if (!ok)
    throw SceneError(field, "must be " + what + " (got " + fmt(got) + ")");
}

void require_finite(const Vec3& v, const std::string& field) {
  if (!is_finite(v))
    throw SceneError(field, "must be finite (got a NaN or infinite component)");
}

void validate_materials(const SceneDef& s) {
  if (s.materials.empty())
    throw SceneError("materials", "must list at least one material");
  for (std::size_t m = 0; m < s.materials.size(); ++m) {
    const Material& mat = s.materials[m];
    const std::string f = "materials[" + std::to_string(m) + "].";
    require(std::isfinite(mat.youngs_modulus_Pa) && mat.youngs_modulus_Pa > 0,
            f + "youngs_modulus_Pa", "> 0 and finite", mat.youngs_modulus_Pa);
    require(mat.poisson_ratio >= 0.0 && mat.poisson_ratio < 0.5, f + "poisson_ratio", "in [0, 0.5)",
            mat.poisson_ratio);
    require(std::isfinite(mat.density_kg_per_m3) && mat.density_kg_per_m3 > 0,
            f + "density_kg_per_m3", "> 0 and finite", mat.density_kg_per_m3);
  }
}

// What a field that names a material must be.
std::string material_index_range(const SceneDef& s) {
  const double n_mat = static_cast<double>(s.materials.size());
  return "an index below the material count " + fmt(n_mat);
}

void validate_particles(const SceneDef& s) {
  const std::string mat_range = material_index_range(s);
  if (s.particles.empty())
    throw SceneError("particles", "must hold at least one particle");
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    const ParticleDef& p = s.particles[i];
    const std::string f = "particles[" + std::to_string(i) + "].";
    require(std::isfinite(p.radius_m) && p.radius_m > 0, f + "radius_m", "> 0 and finite",
            p.radius_m);
    require(p.material < s.materials.size(), f + "material", mat_range, p.material);
    require_finite(p.position_m, f + "position_m");
    require_finite(p.velocity_m_per_s, f + "velocity_m_per_s");
    require_finite(p.angular_velocity_rad_per_s, f + "angular_velocity_rad_per_s");
  }
}

void validate_container(const SceneDef& s) {
  const std::string mat_range = material_index_range(s);
  const ContainerDef& c = s.container;
  require(c.material < s.materials.size(), "container.material", mat_range, c.material);
  require(std::isfinite(c.floor_z_m), "container.floor_z_m", "finite", c.floor_z_m);
  require(std::isfinite(c.center_x_m), "container.center_x_m", "finite", c.center_x_m);
  require(std::isfinite(c.center_y_m), "container.center_y_m", "finite", c.center_y_m);
  if (c.has_cylinder) {
    require(std::isfinite(c.cylinder_radius_m) && c.cylinder_radius_m > 0,
            "container.cylinder_radius_m", "> 0 and finite", c.cylinder_radius_m);
  }
}

void validate_body(const SceneDef& s, std::size_t b) {
  const std::string mat_range = material_index_range(s);
  const BodyDef& body = s.bodies[b];
  const std::string f = "bodies[" + std::to_string(b) + "].";
  require(std::isfinite(body.mass_kg) && body.mass_kg > 0, f + "mass_kg", "> 0 and finite",
          body.mass_kg);
  require(body.material < s.materials.size(), f + "material", mat_range, body.material);
  require(std::isfinite(body.reference_z_m), f + "reference_z_m", "finite", body.reference_z_m);
  require(std::isfinite(body.velocity_z_m_per_s), f + "velocity_z_m_per_s", "finite",
          body.velocity_z_m_per_s);
  require(std::isfinite(body.center_x_m), f + "center_x_m", "finite", body.center_x_m);
  require(std::isfinite(body.center_y_m), f + "center_y_m", "finite", body.center_y_m);
  if (body.shape == BodyShape::kDisc) {
    require(std::isfinite(body.outer_radius_m) && body.outer_radius_m > 0, f + "outer_radius_m",
            "> 0 and finite", body.outer_radius_m);
    require(body.inner_radius_m >= 0 && body.inner_radius_m < body.outer_radius_m,
            f + "inner_radius_m", "in [0, outer_radius_m)", body.inner_radius_m);
    require(std::isfinite(body.thickness_m) && body.thickness_m > 0, f + "thickness_m",
            "> 0 and finite", body.thickness_m);
  } else {
    require(std::isfinite(body.rod_radius_m) && body.rod_radius_m > 0, f + "rod_radius_m",
            "> 0 and finite", body.rod_radius_m);
    require(std::isfinite(body.rod_length_m) && body.rod_length_m > 0, f + "rod_length_m",
            "> 0 and finite", body.rod_length_m);
    require(body.cone_apex_angle_deg > 0 && body.cone_apex_angle_deg < 180,
            f + "cone_apex_angle_deg", "in (0, 180)", body.cone_apex_angle_deg);
    require(body.tip_radius_m > 0 && body.tip_radius_m < body.rod_radius_m, f + "tip_radius_m",
            "in (0, rod_radius_m)", body.tip_radius_m);
  }
  double previous = -kInfinite;
  for (std::size_t k = 0; k < body.load.size(); ++k) {
    const std::string lf = f + "load[" + std::to_string(k) + "].";
    require(std::isfinite(body.load[k].time_s) && body.load[k].time_s >= previous, lf + "time_s",
            "finite and not before the previous point", body.load[k].time_s);
    require(std::isfinite(body.load[k].downward_force_N), lf + "downward_force_N", "finite",
            body.load[k].downward_force_N);
    previous = body.load[k].time_s;
  }
}

// The run's settings: gravity, friction, damping, the step, the skin, threads, health limits.
void validate_settings(const SceneDef& s) {
  require_finite(s.gravity_m_per_s2, "gravity_m_per_s2");
  require(std::isfinite(s.particle_friction) && s.particle_friction >= 0, "particle_friction",
          ">= 0 and finite", s.particle_friction);
  require(std::isfinite(s.wall_friction) && s.wall_friction >= 0, "wall_friction",
          ">= 0 and finite", s.wall_friction);
  require(s.damping_alpha >= 0 && s.damping_alpha <= 2, "damping_alpha", "in [0, 2]",
          s.damping_alpha);
  require(std::isfinite(s.time_step_s) && s.time_step_s >= 0, "time_step_s", ">= 0 (0 = automatic)",
          s.time_step_s);
  require(s.time_step_safety > 0 && s.time_step_safety <= 4, "time_step_safety", "in (0, 4]",
          s.time_step_safety);
  require(s.design_impact_speed_m_per_s > 0 && s.design_impact_speed_m_per_s <= 1000,
          "design_impact_speed_m_per_s", "in (0, 1000]", s.design_impact_speed_m_per_s);
  require(s.skin_fraction_of_min_radius > 0 && s.skin_fraction_of_min_radius <= 2,
          "skin_fraction_of_min_radius", "in (0, 2]", s.skin_fraction_of_min_radius);
  require(s.threads >= 1 && s.threads <= 256, "threads", "in [1, 256]", s.threads);
  require(s.health.check_interval_steps >= 1, "health.check_interval_steps", ">= 1",
          s.health.check_interval_steps);
  require(s.health.max_overlap_fraction > 0 && s.health.max_overlap_fraction <= 1,
          "health.max_overlap_fraction", "in (0, 1]", s.health.max_overlap_fraction);
  require(s.health.max_speed_m_per_s > 0, "health.max_speed_m_per_s", "> 0",
          s.health.max_speed_m_per_s);
}

}  // namespace

void validate_moisture(const SceneDef& s) {
#ifndef WETBASE_DRY_ONLY
  if (const auto* e = std::get_if<ExponentialMoisture>(&s.moisture)) {
    require(std::isfinite(e->max_force_N) && e->max_force_N >= 0, "moisture.max_force_N",
            ">= 0 and finite", e->max_force_N);
    require(std::isfinite(e->bulk_radius_m) && e->bulk_radius_m >= 0, "moisture.bulk_radius_m",
            ">= 0 and finite (0: the volume-averaged particle radius)", e->bulk_radius_m);
    require(std::isfinite(e->critical_half_separation_m) && e->critical_half_separation_m >= 0,
            "moisture.critical_half_separation_m", ">= 0 and finite",
            e->critical_half_separation_m);
  } else if (const auto* su = std::get_if<SuctionMoisture>(&s.moisture)) {
    require(std::isfinite(su->suction_Pa) && su->suction_Pa >= 0, "moisture.suction_Pa",
            ">= 0 and finite", su->suction_Pa);
  } else if (const auto* lb = std::get_if<LiquidBridgeMoisture>(&s.moisture)) {
    require(lb->table != nullptr, "moisture.bridge_volume_m3", "a liquid-bridge table", 0.0);
    require(std::isfinite(lb->surface_tension_N_per_m) && lb->surface_tension_N_per_m >= 0,
            "moisture.surface_tension_N_per_m", ">= 0 and finite", lb->surface_tension_N_per_m);
  }
#endif
  (void)s;
}

void validate_scene(const SceneDef& s) {
  validate_materials(s);
  validate_particles(s);
  validate_container(s);
  for (std::size_t b = 0; b < s.bodies.size(); ++b)
    validate_body(s, b);
  validate_moisture(s);
  validate_settings(s);
}

}  // namespace wetbase::sim
