#include "service/summary.hpp"

#include <cmath>
#include <cstdio>

namespace wetbase::service {

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json numbers_or_null(const std::vector<double>& v) {
  nlohmann::json out = nlohmann::json::array();
  for (double x : v)
    out.push_back(number_or_null(x));
  return out;
}

std::string hex64(std::uint64_t v) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

nlohmann::json world_summary(const sim::World& w, bool with_particles) {
  using nlohmann::json;
  const sim::Model& m = w.model();
  const sim::State& s = w.state();
  json out;
  out["time_s"] = s.time_s;
  out["steps"] = s.step;
  out["time_step_s"] = m.time_step_s;
  out["stable_time_step_s"] = m.stable_step.time_step_s;
  out["time_step_limited_by"] = m.stable_step.limiting_contact;
  out["particles"] = w.particle_count();
  out["kinetic_energy_J"] = w.kinetic_energy_J();
  out["contacts"] = w.contact_count();
  out["neighbor_list_builds"] = s.neighbors.build_count;
  out["state_hash"] = hex64(w.state_hash());
  json bodies = json::array();
  for (std::size_t b = 0; b < s.bodies.size(); ++b) {
    bodies.push_back({{"name", m.scene.bodies[b].name},
                      {"z_m", s.bodies[b].z_m},
                      {"velocity_z_m_per_s", s.bodies[b].velocity_z_m_per_s},
                      {"contact_force_z_N", s.bodies[b].contact_force_z_N},
                      {"load_N", s.bodies[b].load_N}});
  }
  out["bodies"] = bodies;
  if (with_particles) {
    json ps = json::array();
    for (std::size_t i = 0; i < w.particle_count(); ++i) {
      const sim::Vec3& x = s.position_m[i];
      const sim::Vec3& v = s.velocity_m_per_s[i];
      ps.push_back({{"position_m", {x.x, x.y, x.z}},
                    {"velocity_m_per_s", {v.x, v.y, v.z}},
                    {"radius_m", m.radius_m[i]}});
    }
    out["particle_states"] = ps;
  }
  return out;
}

}  // namespace wetbase::service
