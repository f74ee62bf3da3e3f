#include "sim_core/world.hpp"

#include "sim_core/format.hpp"

#include "sim_core/hash.hpp"
#include "sim_core/integrate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <type_traits>

#include "sim_core/contact_batch.hpp"
#include "sim_core/contact_hertz_mindlin.hpp"
#include "sim_core/kernel_clones.hpp"
#include "sim_core/load_balance.hpp"
#include "sim_core/rigid_bodies.hpp"
#include "sim_core/walls.hpp"

#ifdef WETBASE_X86_INTRINSICS
#include <immintrin.h>
#endif

namespace wetbase::sim {

namespace {

// Wall-clock seconds, for the balancer's busy times.
double seconds_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string fmt(double v) {
  return format_g(v);
}

void require(bool ok, const std::string& field, const std::string& what, double got) {
  if (!ok)
    throw SceneError(field, "must be " + what + " (got " + fmt(got) + ")");
}

void require_finite(const Vec3& v, const std::string& field) {
  if (!is_finite(v))
    throw SceneError(field, "must be finite (got a NaN or infinite component)");
}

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

// Laws whose force on a touching pair is a per-pair constant worth caching at each list build
// (NeighborList::moisture_contact_force_N), and whose forces across gaps come in batches.
template <class Law>
concept CachesContactForce = requires(const Law& law, const double* in, double* out) {
  law.contact_force_N(1.0, 1.0);
  law.gap_forces_N(in, in, in, out, std::size_t{0});
};

// Are the centres of listed pair k closer than r_i + r_j + gap_m (the active-pair filter's
// test, and its estimate of the force pass's work)?
bool pair_within(const NeighborList& nl, const std::vector<Vec3>& x,
                 const std::vector<double>& radius_m, std::size_t k, double gap_m) {
  const std::uint32_t i = nl.first[k], j = nl.second[k];
  const double reach = radius_m[i] + radius_m[j] + gap_m;
  return norm_sq(x[j] - x[i]) < reach * reach;
}

// The law with what it leaves to the scene filled in from the particles' radii.
MoistureLaw resolve_moisture(MoistureLaw law, const std::vector<double>& radius_m) {
#ifndef WETBASE_DRY_ONLY
  if (auto* e = std::get_if<ExponentialMoisture>(&law); e && e->bulk_radius_m == 0.0)
    e->bulk_radius_m = volume_averaged_radius_m(radius_m);
#endif
  (void)radius_m;
  return law;
}

double smallest_mass(const Model& m) {
  return m.mass_kg.empty() ? 1.0 : *std::min_element(m.mass_kg.begin(), m.mass_kg.end());
}

// v = sqrt(4 F d / m): two particles of mass m pulled together by at most F over the range d
// (reduced mass m / 2). For the suction law v^2 = 3 tau / rho, whatever the size: 53 m/s at
// 2500 kPa, 17 m/s at the report's 250 kPa.
double moisture_speed_bound(const MoistureLaw& law, double min_radius_m, double min_mass_kg) {
  return std::visit(
      [&](const auto& l) -> double {
        using Law = std::decay_t<decltype(l)>;
        double force = 0.0, range = 0.0;
        if constexpr (std::is_same_v<Law, NoMoisture>) {
          return 0.0;
#ifndef WETBASE_DRY_ONLY
        } else if constexpr (std::is_same_v<Law, ExponentialMoisture>) {
          force = l.max_force_N;
          range = 2.0 * l.critical_half_separation_m;
        } else if constexpr (std::is_same_v<Law, SuctionMoisture>) {
          force = l.suction_Pa * std::numbers::pi * min_radius_m * min_radius_m;
          range = min_radius_m;
        } else {
          force = 2.0 * std::numbers::pi * l.surface_tension_N_per_m * min_radius_m;
          range = l.max_range_m(0.0);
#endif
        }
        return std::sqrt(4.0 * force * range / min_mass_kg);
      },
      law);
}

}  // namespace

double volume_averaged_radius_m(const std::vector<double>& radius_m) {
  double weighted = 0.0, volume = 0.0;
  for (double r : radius_m) {
    weighted += r * r * r * r;
    volume += r * r * r;
  }
  return weighted / volume;
}

void validate_scene(const SceneDef& s) {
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
  const double n_mat = static_cast<double>(s.materials.size());
  const std::string mat_range = "an index below the material count " + fmt(n_mat);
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
  const ContainerDef& c = s.container;
  require(c.material < s.materials.size(), "container.material", mat_range, c.material);
  require(std::isfinite(c.floor_z_m), "container.floor_z_m", "finite", c.floor_z_m);
  require(std::isfinite(c.center_x_m), "container.center_x_m", "finite", c.center_x_m);
  require(std::isfinite(c.center_y_m), "container.center_y_m", "finite", c.center_y_m);
  if (c.has_cylinder) {
    require(std::isfinite(c.cylinder_radius_m) && c.cylinder_radius_m > 0,
            "container.cylinder_radius_m", "> 0 and finite", c.cylinder_radius_m);
  }
  for (std::size_t b = 0; b < s.bodies.size(); ++b) {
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
  validate_moisture(s);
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

World::World(const SceneDef& scene) {
  validate_scene(scene);
  Model& m = model_;
  m.scene = scene;
  const std::size_t n = scene.particles.size();
  m.radius_m.resize(n);
  m.mass_kg.resize(n);
  m.inv_mass_per_kg.resize(n);
  m.inv_inertia_per_kg_m2.resize(n);
  m.material.resize(n);
  m.min_radius_m = kInfinite;
  m.max_radius_m = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const ParticleDef& p = scene.particles[i];
    m.radius_m[i] = p.radius_m;
    m.material[i] = p.material;
    m.mass_kg[i] = sphere_mass_kg(scene.materials[p.material], p.radius_m);
    m.inv_mass_per_kg[i] = 1.0 / m.mass_kg[i];
    m.inv_inertia_per_kg_m2[i] = 1.0 / (0.4 * m.mass_kg[i] * p.radius_m * p.radius_m);
    m.min_radius_m = std::min(m.min_radius_m, p.radius_m);
    m.max_radius_m = std::max(m.max_radius_m, p.radius_m);
  }
  m.material_count = scene.materials.size();
  m.material_pairs.resize(m.material_count * m.material_count);
  for (std::size_t a = 0; a < m.material_count; ++a) {
    for (std::size_t b = 0; b < m.material_count; ++b) {
      m.material_pairs[a * m.material_count + b] =
          mix_materials(scene.materials[a], scene.materials[b]);
    }
  }
  m.wall_coefficients.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    m.wall_coefficients[i] =
        pair_coefficients(m.pair(m.material[i], scene.container.material), m.radius_m[i],
                          m.mass_kg[i], kInfinite, kInfinite, scene.damping_alpha);
  }
  m.stable_step = stable_time_step(scene);
  m.time_step_s = scene.time_step_s > 0 ? scene.time_step_s : m.stable_step.time_step_s;
  // Velocity Verlet on a Hertz contact is unstable beyond about 0.6 t_c, i.e. about 12 times
  // the automatic step (at most t_c / 20): such a step is refused before it runs, since a
  // single collision then gains energy without tripping the overlap or speed checks.
  if (scene.time_step_s > kMaxStepOverAutomatic * m.stable_step.time_step_s) {
    throw SceneError("time_step_s",
                     "must be at most " + std::to_string(kMaxStepOverAutomatic) +
                         "x the automatic estimate " + fmt(m.stable_step.time_step_s) +
                         " s (limited by " + m.stable_step.limiting_contact +
                         "), or 0 for automatic; got " + fmt(scene.time_step_s) + " s");
  }
  m.skin_m = scene.skin_fraction_of_min_radius * m.min_radius_m;
  m.active_skin_m = std::min(m.skin_m, kActiveSkinFractionOfMinRadius * m.min_radius_m);
  adopt_moisture(scene.moisture);

  State& s = state_;
  s.position_m.resize(n);
  s.velocity_m_per_s.resize(n);
  s.angular_velocity_rad_per_s.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.position_m[i] = scene.particles[i].position_m;
    s.velocity_m_per_s[i] = scene.particles[i].velocity_m_per_s;
    s.angular_velocity_rad_per_s[i] = scene.particles[i].angular_velocity_rad_per_s;
  }
  s.force_N.assign(n, Vec3{});
  s.torque_N_m.assign(n, Vec3{});
  s.floor_tangential_overlap_m.assign(n, Vec3{});
  s.cylinder_tangential_overlap_m.assign(n, Vec3{});
  s.body_tangential_overlap_m.assign(scene.bodies.size(), std::vector<Vec3>(n));
  for (const BodyDef& b : scene.bodies) {
    BodyState bs;
    bs.z_m = b.reference_z_m;
    bs.velocity_z_m_per_s = b.velocity_z_m_per_s;
    bs.held = b.held;
    s.bodies.push_back(bs);
  }
  s.rng.seed(scene.seed);

  team_ = std::make_unique<ThreadTeam>(static_cast<std::size_t>(scene.threads));
  block_moved_.resize(team_->size());
  rebuild_neighbors();
  compute_forces();
  // Reject scenes that start in a state the health check would stop on, naming the particle.
  try {
    check_health();
  } catch (const SimulationError& e) {
    throw SceneError("particles", std::string("initial state rejected: ") + e.what());
  }
}

void World::set_moisture(const MoistureLaw& law) {
  SceneDef probe;
  probe.moisture = law;
#ifndef WETBASE_DRY_ONLY
  const auto* lb = std::get_if<LiquidBridgeMoisture>(&law);
  if (lb && lb->table && lb->table->min_radius_m() > model_.min_radius_m * (1 + 1e-12))
    throw SceneError("moisture.bridge_volume_m3",
                     "the liquid-bridge table does not cover the scene's smallest radius");
#endif
  validate_moisture(probe);
  adopt_moisture(law);
  rebuild_pending_ = true;
}

void World::adopt_moisture(const MoistureLaw& law) {
  Model& m = model_;
  m.scene.moisture = resolve_moisture(law, m.radius_m);
  m.moisture_range_m =
      std::visit([&](const auto& l) { return l.max_range_m(m.max_radius_m); }, m.scene.moisture);
  m.moisture_speed_bound_m_per_s =
      moisture_speed_bound(m.scene.moisture, m.min_radius_m, smallest_mass(m));
}

void World::rebuild_neighbors() {
  build_neighbor_list(state_.position_m, model_.radius_m, model_.moisture_range_m + model_.skin_m,
                      state_.neighbors, *team_);
  prepare_pair_pass();
  rebuild_pending_ = false;
}

void World::compute_forces(bool second_half_kick) {
  std::visit([&](const auto& law) { compute_forces_with(law, second_half_kick); },
             model_.scene.moisture);
}

void World::prepare_pair_pass() {
  const Model& m = model_;
  NeighborList& nl = state_.neighbors;
  const std::size_t pairs = nl.size();
  nl.coefficients.resize(pairs);
  for (std::size_t k = 0; k < pairs; ++k) {
    const std::uint32_t i = nl.first[k], j = nl.second[k];
    nl.coefficients[k] =
        pair_coefficients(m.pair(m.material[i], m.material[j]), m.radius_m[i], m.mass_kg[i],
                          m.radius_m[j], m.mass_kg[j], m.scene.damping_alpha);
  }
  std::visit(
      [&](const auto& law) {
        if constexpr (CachesContactForce<std::decay_t<decltype(law)>>) {
          nl.moisture_contact_force_N.resize(pairs);
          for (std::size_t k = 0; k < pairs; ++k) {
            nl.moisture_contact_force_N[k] =
                law.contact_force_N(m.radius_m[nl.first[k]], m.radius_m[nl.second[k]]);
          }
        } else {
          nl.moisture_contact_force_N.clear();
        }
      },
      m.scene.moisture);

  // Particles within a skin of the floor or the cylinder. The others cannot reach either before
  // the next build (it comes before any particle has moved half a skin), so the force pass
  // visits only these for the container; the others' container histories are cleared here, as
  // that pass would clear them for a particle out of contact.
  // (From where the list was built: every position before the next build lies within half a
  // skin of it, so a particle judged far stays more than half a skin from both.)
  PairPartition& p = partition_;
  const std::size_t n = m.radius_m.size();
  const ContainerDef& box = m.scene.container;
  const auto& x = nl.position_at_build_m.size() == n ? nl.position_at_build_m : state_.position_m;
  p.walls_near.assign(n, 0);
  p.near_floor.particles.clear();
  p.near_cylinder.particles.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const double r = m.radius_m[i] + m.skin_m;
    const double dx = x[i].x - box.center_x_m, dy = x[i].y - box.center_y_m;
    const bool near_floor = box.has_floor && x[i].z - box.floor_z_m < r;
    const bool near_cylinder =
        box.has_cylinder &&
        !(box.cylinder_radius_m - r > 0.0 &&
          dx * dx + dy * dy < (box.cylinder_radius_m - r) * (box.cylinder_radius_m - r));
    p.walls_near[i] = static_cast<std::uint8_t>((near_floor ? 1 : 0) + (near_cylinder ? 1 : 0));
    if (near_floor)
      p.near_floor.particles.push_back(static_cast<std::uint32_t>(i));
    else
      state_.floor_tangential_overlap_m[i] = Vec3{};
    if (near_cylinder)
      p.near_cylinder.particles.push_back(static_cast<std::uint32_t>(i));
    else
      state_.cylinder_tangential_overlap_m[i] = Vec3{};
  }
  list_near_bodies();

  partition_pairs();
}

namespace {
// Each block's range of a list of particles in ascending order (PairPartition::NearWall).
template <class NearList>
void split_near_list(NearList& near, const std::vector<std::uint32_t>& block_begin) {
  near.begin.resize(block_begin.size());
  for (std::size_t b = 0; b < block_begin.size(); ++b) {
    near.begin[b] = static_cast<std::uint32_t>(
        std::lower_bound(near.particles.begin(), near.particles.end(), block_begin[b]) -
        near.particles.begin());
  }
}
}  // namespace

void World::list_near_bodies() {
  const Model& m = model_;
  State& s = state_;
  PairPartition& p = partition_;
  const std::size_t n = m.radius_m.size();
  const std::vector<Vec3>& x =
      s.neighbors.position_at_build_m.size() == n ? s.neighbors.position_at_build_m : s.position_m;
  double lowest_z_m = std::numeric_limits<double>::infinity();
  for (const BodyState& bs : s.bodies)
    lowest_z_m = std::min(lowest_z_m, bs.z_m);
  p.near_bodies_z_m = lowest_z_m;
  p.near_bodies.particles.clear();
  if (!s.bodies.empty()) {
    for (std::size_t i = 0; i < n; ++i) {
      // Written so that a non-finite position is listed, and the force pass meets it.
      if (!(x[i].z + m.radius_m[i] + m.skin_m < lowest_z_m)) {
        p.near_bodies.particles.push_back(static_cast<std::uint32_t>(i));
      } else {
        for (std::vector<Vec3>& history : s.body_tangential_overlap_m)
          history[i] = Vec3{};
      }
    }
  }
}

void World::partition_pairs() {
  const Model& m = model_;
  NeighborList& nl = state_.neighbors;
  const std::size_t pairs = nl.size();
  const std::size_t n = m.radius_m.size();
  PairPartition& p = partition_;
  const std::size_t blocks = static_cast<std::size_t>(m.scene.threads);
  p.first_offset.assign(n + 1, 0);
  for (std::size_t k = 0; k < pairs; ++k)
    ++p.first_offset[nl.first[k] + 1];
  for (std::size_t i = 0; i < n; ++i)
    p.first_offset[i + 1] += p.first_offset[i];
  if (p.cost_rate.size() != n)
    p.cost_rate.assign(n, 1.0);

  // Blocks of consecutive particles with about equal work, one split for every pass. The work
  // model, in units of one pair: per particle one unit (integration, gravity), a pair in full
  // when within the active skin (as now) and next to nothing otherwise (the refiltering, a
  // rare pass), counted for the blocks that evaluate it (a cross pair for both, found from a
  // first split by pairs alone), and 0.5 per container wall within a skin. Each particle's
  // work is scaled by its measured cost rate (rebalance_blocks).
  std::vector<double> cost(n);
  const auto split = [&] {
    double total = 0.0;
    for (double c : cost)
      total += c;
    p.block_begin.assign(blocks + 1, static_cast<std::uint32_t>(n));
    p.block_begin[0] = 0;
    double done = 0.0;
    std::size_t b = 1;
    for (std::size_t i = 0; i < n && b < blocks; ++i) {
      while (b < blocks && done >= total * static_cast<double>(b) / static_cast<double>(blocks))
        p.block_begin[b++] = static_cast<std::uint32_t>(i);
      done += cost[i];
    }
  };
  const auto block_of = [&](std::uint32_t particle) {
    return static_cast<std::size_t>(
        std::upper_bound(p.block_begin.begin(), p.block_begin.end(), particle) -
        p.block_begin.begin() - 1);
  };
  std::vector<double> pair_cost(pairs);
  for (std::size_t k = 0; k < pairs; ++k) {
    pair_cost[k] = pair_within(nl, state_.position_m, m.radius_m, k,
                               m.moisture_range_m + p.pair_active_skin_m(nl, k, m.active_skin_m))
                       ? 1.0
                       : 0.05;
  }
  const auto particle_cost = [&](std::size_t i) { return 1.0 + 0.5 * p.walls_near[i]; };
  for (std::size_t i = 0; i < n; ++i)
    cost[i] = particle_cost(i);
  for (std::size_t k = 0; k < pairs; ++k)
    cost[nl.first[k]] += pair_cost[k];
  for (std::size_t i = 0; i < n; ++i)
    cost[i] *= p.cost_rate[i];
  split();
  if (blocks > 1) {
    for (std::size_t i = 0; i < n; ++i)
      cost[i] = particle_cost(i);
    for (std::size_t k = 0; k < pairs; ++k) {
      const std::uint32_t i = nl.first[k], j = nl.second[k];
      cost[i] += pair_cost[k];
      if (block_of(i) != block_of(j))
        cost[j] += pair_cost[k];
    }
    for (std::size_t i = 0; i < n; ++i)
      cost[i] *= p.cost_rate[i];
    split();
  }
  p.modeled_cost.assign(blocks, 0.0);
  for (std::size_t b = 0; b < blocks; ++b) {
    for (std::uint32_t i = p.block_begin[b]; i < p.block_begin[b + 1]; ++i)
      p.modeled_cost[b] += cost[i];
  }
  // The balancer's window goes on across splits: a list build re-splits by the model, which
  // does not tell how long the blocks took (in a falling column the list is rebuilt every
  // 200 steps or so, far more often than a window).
  if (p.busy.size() != blocks)
    p.reset_balance_window(blocks);

  p.incoming.assign(blocks, {});
  p.cross_history_m.clear();
  // Every particle of a cross pair is a ghost, packed by its block for the other.
  std::vector<std::uint32_t> ghost_index(n, kNoGhost);  // becomes ghost_of_particle
  std::uint32_t slot = 0;
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::uint32_t end_particle = p.block_begin[b + 1];
    for (std::uint32_t i = p.block_begin[b]; i < end_particle; ++i) {
      std::uint32_t k = p.first_offset[i];
      const std::uint32_t k_end = p.first_offset[i + 1];
      while (k < k_end && nl.second[k] < end_particle)  // sorted by second within i
        ++k;
      for (; k < k_end; ++k, ++slot) {
        p.incoming[block_of(nl.second[k])].push_back({k, slot});
        p.cross_history_m.push_back(nl.tangential_overlap_m[k]);
        ghost_index[i] = ghost_index[nl.second[k]] = 0;
      }
    }
  }
  p.ghost_particle.clear();
  for (std::uint32_t i = 0; i < n; ++i) {
    if (ghost_index[i] != kNoGhost) {
      ghost_index[i] = static_cast<std::uint32_t>(p.ghost_particle.size());
      p.ghost_particle.push_back(i);
    }
  }
  p.ghost_of_particle = std::move(ghost_index);
  p.ghost.resize(p.ghost_particle.size());
  p.ghost_begin.resize(blocks + 1);
  for (std::size_t b = 0; b <= blocks; ++b) {
    p.ghost_begin[b] = static_cast<std::uint32_t>(
        std::lower_bound(p.ghost_particle.begin(), p.ghost_particle.end(), p.block_begin[b]) -
        p.ghost_particle.begin());
  }
  for (std::size_t b = 0; b < blocks; ++b)
    pack_ghosts(b);
  for (PairPartition::NearWall* near : {&p.near_floor, &p.near_cylinder, &p.near_bodies})
    split_near_list(*near, p.block_begin);
  p.active_pairs.resize(blocks);
  p.active_outgoing.resize(blocks);
  p.active_incoming.resize(blocks);
  p.position_at_filter_m.resize(n);
  p.filter_pending = true;
}

namespace {
// Steps a particle at its present speed may go before its share of the skin calls for another
// filtering. In the report's drop the top of the falling column moves at about 3 m/s, 3 um a
// step, and the default share (0.0025 r_min, 8 um for class5) would refilter every other step:
// the filter then took 15 % of the phase (perf). 20, 50 and 150 ran that phase alike.
constexpr double kFilterSteps = 50.0;

// The squared displacement after which a particle with this share of the active skin calls for
// another filtering: 0.9 of the share, so that two particles each within it of where they were
// filtered come at most 0.9 of their pair's skin closer, which leaves the round-off of the
// filter's test far behind.
double filter_limit_sq(double half_skin_m) {
  const double limit_m = 0.9 * half_skin_m;
  return limit_m * limit_m;
}

// The particles' arrays that both half kicks read and write, without the displacement tests'
// positions (null: the second half kick runs no tests; the first sets them where they match).
KickDriftArrays kick_arrays(const Model& m, State& s) {
  return {m.inv_mass_per_kg.data(),
          m.inv_inertia_per_kg_m2.data(),
          s.force_N.data(),
          s.torque_N_m.data(),
          s.velocity_m_per_s.data(),
          s.angular_velocity_rad_per_s.data(),
          s.position_m.data(),
          nullptr,
          nullptr,
          nullptr};
}

// The emit of a block's own pairs, which adds to both particles' sums: the pair pass hands it
// whole batches (add_pair_results_batch) and, where the moist pass interleaves two batches,
// lane by lane.
struct BothSums {
  PaddedVec3* force_N;
  PaddedVec3* torque_N_m;
  void operator()(std::uint32_t i, std::uint32_t j, const Vec3& on_second, const Vec3& torque_first,
                  const Vec3& torque_second) const {
    add_pair_to_sums(force_N, torque_N_m, i, j, on_second, torque_first, torque_second);
  }
};
}  // namespace

void World::choose_active_skins() {
  const Model& m = model_;
  PairPartition& p = partition_;
  const std::vector<Vec3>& v = state_.velocity_m_per_s;
  const std::size_t n = v.size();
  // At least half the active skin (a settled bed's particles all have that, and the pass runs
  // as with one skin for all), at most half the Verlet skin (every listed pair of the particle
  // is then visited).
  const double least = 0.5 * m.active_skin_m, most = 0.5 * m.skin_m;
  const double reach_per_speed = kFilterSteps * m.time_step_s / 0.9;
  p.active_half_skin_m.resize(n);
  p.filter_limit_sq.resize(n);
  bool uniform = true;
  for (std::size_t i = 0; i < n; ++i) {
    const double h = std::min(most, std::max(least, reach_per_speed * norm(v[i])));
    p.active_half_skin_m[i] = h;
    p.filter_limit_sq[i] = filter_limit_sq(h);
    uniform = uniform && h == least;
  }
  p.uniform_active_skin = uniform;
}

void World::pack_ghosts(std::size_t block) {
  PairPartition& p = partition_;
  const State& s = state_;
  for (std::uint32_t g = p.ghost_begin[block]; g < p.ghost_begin[block + 1]; ++g) {
    const std::uint32_t i = p.ghost_particle[g];
    const PairPartition::Ghost record{s.position_m[i], s.velocity_m_per_s[i],
                                      s.angular_velocity_rad_per_s[i], model_.radius_m[i]};
#ifdef WETBASE_X86_INTRINSICS
    // Non-temporal stores: the other block's core read these lines last step, so an ordinary
    // store first asks that core for each line (and pulls it back into this one) only to
    // overwrite it. Streamed, the integration with the packing took 0.10-0.13 s instead of
    // 0.14-0.17 s per 5,000 steps of the dense bed, and the step gained about 2 %
    // (docs/performance.md, "The ghosts packed with non-temporal stores"). The record is
    // written as the fill reads it, ten doubles (the layout is asserted in compute_forces_with),
    // in 16-byte pairs (PairPartition::Ghost is 16-byte aligned).
    double* to = reinterpret_cast<double*>(&p.ghost[g]);
    const Vec3 &x = record.position_m, &v = record.velocity_m_per_s,
               &w = record.angular_velocity_rad_per_s;
    _mm_stream_pd(to, _mm_setr_pd(x.x, x.y));
    _mm_stream_pd(to + 2, _mm_setr_pd(x.z, v.x));
    _mm_stream_pd(to + 4, _mm_setr_pd(v.y, v.z));
    _mm_stream_pd(to + 6, _mm_setr_pd(w.x, w.y));
    _mm_stream_pd(to + 8, _mm_setr_pd(w.z, record.radius_m));
#else
    p.ghost[g] = record;
#endif
  }
#ifdef WETBASE_X86_INTRINSICS
  // Streamed stores are weakly ordered: fenced before the barrier that hands them over.
  _mm_sfence();
#endif
}

void World::set_thread_cost_rates(std::vector<double> rate_per_particle) {
  if (rate_per_particle.size() != particle_count())
    throw std::invalid_argument("set_thread_cost_rates: one rate per particle");
  for (double rate : rate_per_particle) {
    if (!(std::isfinite(rate) && rate > 0.0))
      throw std::invalid_argument("set_thread_cost_rates: rates must be finite and positive");
  }
  partition_.cost_rate = std::move(rate_per_particle);
  partition_pairs();
  partition_.reset_balance_window(partition_.busy.size());
}

void World::rebalance_blocks() {
  PairPartition& p = partition_;
  const std::size_t blocks = p.busy.size();
  if (blocks < 2)
    return;
  for (std::size_t b = 0; b < blocks; ++b) {
    if (p.modeled_cost[b] > 0.0 && p.busy[b].seconds > 0.0)
      p.seconds_per_cost[b].push_back(p.busy[b].seconds / p.modeled_cost[b]);
    p.busy[b].seconds = 0.0;
  }
  if (++p.steps_timed < kRebalanceWindowSteps)
    return;
  const std::optional<std::vector<double>> correction = rebalance_corrections(
      p.seconds_per_cost, p.modeled_cost, kRebalanceThreshold, kRebalanceMinSamples);
  if (!correction) {
    p.reset_balance_window(blocks);
    return;
  }
  // Each block's particles cost, per unit of the model, what its rate says relative to all
  // blocks': scale their rates by that, so that the next split balances measured time.
  for (std::size_t b = 0; b < blocks; ++b) {
    for (std::uint32_t i = p.block_begin[b]; i < p.block_begin[b + 1]; ++i)
      p.cost_rate[i] *= (*correction)[b];
  }
  ++p.rebalances;
  partition_pairs();
  p.reset_balance_window(blocks);
}

template <class Moisture>
void World::compute_forces_with(const Moisture& law, bool second_half_kick) {
  const Model& m = model_;
  State& s = state_;
  NeighborList& nl = s.neighbors;
  const double dt = m.time_step_s;
  const double alpha = m.scene.damping_alpha;
  const double mu = m.scene.particle_friction;
  const double mu_wall = m.scene.wall_friction;
  const bool rotate_history = m.scene.tangential_history == TangentialHistory::kRotated;
  const auto& x = s.position_m;
  const auto& v = s.velocity_m_per_s;
  const auto& w = s.angular_velocity_rad_per_s;
  const double range = Moisture::kActive ? m.moisture_range_m : 0.0;

  PairPartition& part = partition_;
  static_assert(
      sizeof(PairPartition::Ghost) == kGhostRecordDoubles * sizeof(double) &&
          offsetof(PairPartition::Ghost, velocity_m_per_s) == 3 * sizeof(double) &&
          offsetof(PairPartition::Ghost, angular_velocity_rad_per_s) == 6 * sizeof(double) &&
          offsetof(PairPartition::Ghost, radius_m) == 9 * sizeof(double),
      "gather_pair_inputs_batch reads a ghost as ten doubles");
  // Position and radius of particle p, or of its ghost g where another block owns it.
  const auto position_of = [&](std::uint32_t p, std::uint32_t g) -> const Vec3& {
    return g == kNoGhost ? x[p] : part.ghost[g].position_m;
  };
  const auto radius_of = [&](std::uint32_t p, std::uint32_t g) {
    return g == kNoGhost ? m.radius_m[p] : part.ghost[g].radius_m;
  };

  // Pairs in batches of the vectorised kernel: for_each_pair(visit) calls visit(k, slot) for
  // each pair, in order, with the index of the pair's tangential history in `history`. A pair
  // out of range gets its history cleared; every other pair's contribution goes, in the same
  // order, to emit(i, j, force on second, torque on first, torque on second). first_ghost(i) and
  // second_ghost(j) name the ghost that stands for a particle of another block (kNoGhost for
  // the block's own); with_ghosts false (a block's own pairs) compiles the pass without them. The
  // lanes keep the pair's indices, and the flush fills them with gathers
  // (gather_pair_inputs_batch).
  const auto evaluate_pairs = [&](const auto& for_each_pair, ContactBatch& batch,
                                  ContactBatch& gap_batch, Vec3* history, const auto& first_ghost,
                                  const auto& second_ghost, const auto& emit, auto with_ghosts) {
    constexpr bool kGhosts = decltype(with_ghosts)::value;
    const PairSources from{x.data(),
                           v.data(),
                           w.data(),
                           m.radius_m.data(),
                           kGhosts ? reinterpret_cast<const double*>(part.ghost.data()) : nullptr,
                           nl.coefficients.data(),
                           history};
    // Moist laws with a cached contact force: a pair whose spheres are surely apart (beyond
    // their radii's sum by a relative margin far above the rounding of the distance) gets the
    // contact law's outcome for a gap, the moisture force along the normal with no torque and
    // its history cleared; its positions and radii suffice. Those lanes (most of the moist
    // ones: the bridges reach about a millimetre) go to gap_batch, the others to batch, where
    // the law decides; the flush emits both in lane order, the order of the sums.
    constexpr bool kSplitGaps = CachesContactForce<Moisture>;
    constexpr double kApartMargin = 1.0 + 1e-9;
    // Lanes in range so far: contact_lanes + gap_lanes (gap_lanes stays 0 without the split).
    std::size_t contact_lanes = 0, gap_lanes = 0;
    bool lane_in_contact_batch[ContactBatch::kCapacity];
    const auto emit_lane = [&](const ContactBatch& b, std::size_t r) {
      history[b.history_slot[r]] = {b.history_x[r], b.history_y[r], b.history_z[r]};
      emit(b.first[r], b.second[r], Vec3{b.force_x[r], b.force_y[r], b.force_z[r]},
           Vec3{b.torque_first_x[r], b.torque_first_y[r], b.torque_first_z[r]},
           Vec3{b.torque_second_x[r], b.torque_second_y[r], b.torque_second_z[r]});
    };
    const auto flush = [&] {
      gather_pair_inputs_batch(batch, contact_lanes, from);
      contact_geometry_batch(batch, contact_lanes);
      if constexpr (CachesContactForce<Moisture>) {
        // Touching lanes take their pair's cached force (the value force_N would return); the
        // others are listed without a branch, since touching or not is unpredictable, and
        // evaluated after in one vectorised call.
        const double* contact_force = nl.moisture_contact_force_N.data();
        static_assert(ContactBatch::kCapacity <= 256, "lane numbers are stored in a byte");
        std::uint8_t gap_lane[ContactBatch::kCapacity];
        double gap_overlap_m[ContactBatch::kCapacity], gap_radius_first_m[ContactBatch::kCapacity];
        double gap_radius_second_m[ContactBatch::kCapacity], gap_force_N[ContactBatch::kCapacity];
        std::size_t gaps = 0;
        for (std::size_t l = 0; l < contact_lanes; ++l) {
          batch.moisture_force_N[l] = contact_force[batch.pair[l]];
          gap_lane[gaps] = static_cast<std::uint8_t>(l);
          gap_overlap_m[gaps] = batch.overlap_m[l];
          gap_radius_first_m[gaps] = batch.radius_first_m[l];
          gap_radius_second_m[gaps] = batch.radius_second_m[l];
          gaps += batch.overlap_m[l] >= 0.0 ? 0 : 1;
        }
        law.gap_forces_N(gap_overlap_m, gap_radius_first_m, gap_radius_second_m, gap_force_N, gaps);
        for (std::size_t g = 0; g < gaps; ++g)
          batch.moisture_force_N[gap_lane[g]] = gap_force_N[g];
      } else {
        for (std::size_t l = 0; l < contact_lanes; ++l) {
          batch.moisture_force_N[l] = Moisture::kActive
                                          ? law.force_N(batch.overlap_m[l], batch.radius_first_m[l],
                                                        batch.radius_second_m[l])
                                          : 0.0;
        }
      }
      hertz_mindlin_batch(batch, contact_lanes, mu, dt, rotate_history);
      if constexpr (kSplitGaps) {
        ContactBatch& g = gap_batch;
        gather_pair_positions_batch(g, gap_lanes, from);
        contact_normal_batch(g, gap_lanes);
        law.gap_forces_N(g.overlap_m, g.radius_first_m, g.radius_second_m, g.moisture_force_N,
                         gap_lanes);
        // hertz_mindlin_batch's outcome for a gap lane. Its torques and history are zero: the
        // gap batch's arrays for them are zero from its construction, and nothing writes them.
        for (std::size_t l = 0; l < gap_lanes; ++l) {
          g.force_x[l] = -g.moisture_force_N[l] * g.normal_x[l];
          g.force_y[l] = -g.moisture_force_N[l] * g.normal_y[l];
          g.force_z[l] = -g.moisture_force_N[l] * g.normal_z[l];
        }
        // Indexed by the lane's kind rather than chosen by a branch, which would mispredict:
        // touching or not is unpredictable (a branch here cost 15 % of the moist step).
        const ContactBatch* const from_batch[2] = {&g, &batch};
        std::size_t next[2] = {0, 0};
        for (std::size_t l = 0; l < contact_lanes + gap_lanes; ++l) {
          const std::size_t kind = lane_in_contact_batch[l] ? 1 : 0;
          emit_lane(*from_batch[kind], next[kind]++);
        }
      } else if constexpr (std::is_same_v<std::decay_t<decltype(emit)>, BothSums>) {
        add_pair_results_batch(batch, contact_lanes, emit.force_N, emit.torque_N_m, history);
      } else {
        for (std::size_t l = 0; l < contact_lanes; ++l)
          emit_lane(batch, l);
      }
      contact_lanes = gap_lanes = 0;
    };
    for_each_pair([&](std::uint32_t k, std::uint32_t slot) {
      const std::uint32_t i = nl.first[k];
      const std::uint32_t j = nl.second[k];
      const std::uint32_t gi = first_ghost(i), gj = second_ghost(j);
      const auto add_lane = [&](ContactBatch& b, std::size_t l) {
        b.pair[l] = k;
        b.first[l] = i;
        b.second[l] = j;
        if constexpr (kGhosts) {  // else no lane names a ghost, and none is read
          b.first_ghost[l] = gi;
          b.second_ghost[l] = gj;
        }
        b.history_slot[l] = slot;
      };
      add_lane(batch, contact_lanes);
      // The fill waited most on these two lines (the listed pairs' arrays, visited sparsely):
      // asked for as the lane is listed, their misses overlap the rest of the batch's listing.
      __builtin_prefetch(&nl.coefficients[k]);
      __builtin_prefetch(&history[slot]);
      if constexpr (kGhosts) {
        // A ghost record was written by the other block's core after its drift: its lines
        // come from that core's cache, the slowest of the fill's reads.
        const PairPartition::Ghost* ghost = part.ghost.data();
        const std::uint32_t g = gi != kNoGhost ? gi : gj;
        __builtin_prefetch(reinterpret_cast<const char*>(ghost + g));
        __builtin_prefetch(reinterpret_cast<const char*>(ghost + g) + 64);
      }
      if constexpr (!Moisture::kActive) {
        // Dry: every listed pair is a lane, with no test here. The kernel's outcome for a lane
        // out of contact (a zero force and torque, its history cleared) is what skipping it
        // would give, and coincident centres have no normal and count as apart
        // (contact_geometry_batch). A test here loads both positions before the gathers do,
        // and its branch mispredicts as often as a listed pair is not touching.
        if (++contact_lanes == ContactBatch::kCapacity)
          flush();
        return;
      }
      const double ri = radius_of(i, gi), rj = radius_of(j, gj);
      const double dist_sq = norm_sq(position_of(j, gj) - position_of(i, gi));
      const double reach = ri + rj + range;
      const bool in_range = dist_sq < reach * reach && dist_sq != 0.0;
      // The flush reads the history of the lanes in range, and they get it back from the
      // kernel; a pair out of range (rare after the active-pair filter) has it cleared.
      if (!in_range)
        history[slot] = Vec3{};
      if constexpr (kSplitGaps) {
        const double apart = (ri + rj) * kApartMargin;
        const bool contact = dist_sq < apart * apart;
        add_lane(gap_batch, gap_lanes);
        lane_in_contact_batch[contact_lanes + gap_lanes] = contact;
        // Counted in integers: GCC turns `in_range && contact ? 1 : 0` into a branch, which
        // mispredicts as often as a pair touches or not.
        const std::size_t in = in_range ? 1 : 0, touch = contact ? 1 : 0;
        contact_lanes += in & touch;
        gap_lanes += in & (touch ^ 1);
      } else {
        contact_lanes += in_range ? 1 : 0;
      }
      if (contact_lanes + gap_lanes == ContactBatch::kCapacity)
        flush();
    });
    flush();
  };

  const ContainerDef& box = m.scene.container;
  const std::size_t body_count = m.scene.bodies.size();
  const Vec3 g = m.scene.gravity_m_per_s2;

  // Container and body contacts of the second phase's block b, added after the particles'
  // pairs (floor, cylinder, then bodies, for each particle), in batches of the same kernel; the
  // history slots belong to the particle. The floor's and the cylinder's are those of the
  // particles near each (PairPartition::near_floor, near_cylinder), the bodies' those of the
  // particles that may reach one (near_bodies).
  const auto add_surface_contacts = [&](std::size_t block, ContactBatch& batch) {
    // The particles near a wall lie scattered through the arrays, and their wall coefficients
    // and histories were where this pass waited most (perf): their lines are asked for this
    // many particles ahead.
    constexpr std::uint32_t kNearAhead = 8;
    Vec3* history_of[ContactBatch::kCapacity];
    std::size_t body_of[ContactBatch::kCapacity];
    constexpr std::size_t kContainer = ~std::size_t{0};
    std::size_t lanes = 0;
    std::vector<std::vector<double>>& body_terms = body_force_terms_N_[block];
    for (std::vector<double>& terms : body_terms)
      terms.clear();
    const auto flush = [&] {
      hertz_mindlin_batch(batch, lanes, mu_wall, dt, rotate_history);
      for (std::size_t l = 0; l < lanes; ++l) {
        const std::uint32_t i = batch.pair[l];
        const Vec3 on_surface{batch.force_x[l], batch.force_y[l], batch.force_z[l]};
        s.force_N[i] -= on_surface;
        s.torque_N_m[i] +=
            Vec3{batch.torque_first_x[l], batch.torque_first_y[l], batch.torque_first_z[l]};
        *history_of[l] = {batch.history_x[l], batch.history_y[l], batch.history_z[l]};
        if (body_of[l] != kContainer)
          body_terms[body_of[l]].push_back(on_surface.z);
      }
      lanes = 0;
    };
    // Contact of particle i with body `body`, whose surface moves at surface_velocity (the
    // walls' lanes are set by near_wall below).
    const auto body_surface = [&](std::uint32_t i, const SurfaceContact& sc,
                                  const PairCoefficients& c, const Vec3& surface_velocity,
                                  Vec3& history, std::size_t body) {
      if (sc.overlap_m <= 0.0) {
        history = Vec3{};
        return;
      }
      batch.pair[lanes] = i;
      batch.set_surface_geometry(lanes, sc,
                                 surface_motion(sc, m.radius_m[i], v[i], w[i], surface_velocity));
      batch.set_law_inputs(lanes, c, history);
      history_of[lanes] = &history;
      body_of[lanes] = body;
      if (++lanes == ContactBatch::kCapacity)
        flush();
    };
    // Each wall's listed particles are lanes, touching or not (95 % of those near the floor
    // touch it, 83 % of those near the cylinder), with no branch: a loop copies each one's
    // centre, motion, coefficients and history into the batch, and the wall's geometry runs
    // vectorised over its lanes (floor_lanes_batch, cylinder_lanes_batch). All floor lanes
    // precede all cylinder lanes, so a particle's sum still runs pairs, floor, cylinder, bodies.
    const auto near_wall = [&](const PairPartition::NearWall& near, std::vector<Vec3>& histories,
                               const auto& wall_geometry) {
      std::size_t first_lane = lanes;  // this wall's lanes of the batch: [first_lane, lanes)
      const std::uint32_t end = near.begin[block + 1];
      for (std::uint32_t k = near.begin[block]; k < end; ++k) {
        const std::uint32_t i = near.particles[k];
        if (k + kNearAhead < end) {
          const std::uint32_t ahead = near.particles[k + kNearAhead];
          __builtin_prefetch(&x[ahead]);
          __builtin_prefetch(&m.wall_coefficients[ahead]);
          __builtin_prefetch(&histories[ahead]);
        }
        const std::size_t l = lanes;
        batch.pair[l] = i;
        batch.set_wall_particle(l, x[i], m.radius_m[i], v[i], w[i]);
        batch.set_law_inputs(l, m.wall_coefficients[i], histories[i]);
        history_of[l] = &histories[i];
        body_of[l] = kContainer;
        if (++lanes == ContactBatch::kCapacity) {
          wall_geometry(first_lane, lanes);
          flush();
          first_lane = 0;
        }
      }
      wall_geometry(first_lane, lanes);
    };
    if (box.has_floor) {
      near_wall(
          part.near_floor, s.floor_tangential_overlap_m,
          [&](std::size_t begin, std::size_t end) { floor_lanes_batch(batch, begin, end, box); });
    }
    if (box.has_cylinder) {
      near_wall(part.near_cylinder, s.cylinder_tangential_overlap_m,
                [&](std::size_t begin, std::size_t end) {
                  cylinder_lanes_batch(batch, begin, end, box);
                });
    }
    const std::uint32_t near_end = part.near_bodies.begin[block + 1];
    for (std::uint32_t k = part.near_bodies.begin[block]; k < near_end; ++k) {
      const std::uint32_t i = part.near_bodies.particles[k];
      const double r = m.radius_m[i];
      for (std::size_t b = 0; b < body_count; ++b) {
        const BodyDef& def = m.scene.bodies[b];
        const BodyState& bs = s.bodies[b];
        // Most listed particles lie below the body (the listing is for the lowest): no call
        // (body_contact's own first test, inline).
        const SurfaceContact sc = below_body(bs.z_m, x[i], r, 0.0)
                                      ? SurfaceContact{}
                                      : body_contact(def, bs.z_m, x[i], r, 0.0);
        const PairCoefficients c =
            sc.overlap_m > 0.0
                ? pair_coefficients(m.pair(m.material[i], def.material), r, m.mass_kg[i],
                                    sc.surface_radius_m, kInfinite, alpha)
                : PairCoefficients{};
        body_surface(i, sc, c, {0.0, 0.0, bs.velocity_z_m_per_s}, s.body_tangential_overlap_m[b][i],
                     b);
      }
    }
    flush();
  };

  // Phase 1, each block: gravity; its incoming cross pairs (the second particle's share); its
  // own pairs (both shares) and outgoing cross pairs (the first's share), in pair order.
  // Phase 2, each block, right after: its particles' walls and bodies. Every particle's sum
  // runs gravity, pairs in ascending pair order, surfaces, whatever the number of blocks: one
  // thread and many give bit-identical results.
  const std::size_t blocks = part.incoming.size();
  if (scratch_.size() < blocks)
    scratch_.resize(blocks);
  if (body_force_terms_N_.size() < blocks)
    body_force_terms_N_.resize(blocks);
  for (std::size_t b = 0; b < blocks; ++b)
    body_force_terms_N_[b].resize(body_count);
  // Block b's pairs within the active skin of their range; a pair left out is out of range, so
  // its history is cleared as the force pass would clear it.
  const auto filter_pairs = [&](std::size_t b) {
    const auto within = [&](std::uint32_t k) {
      return pair_within(nl, x, m.radius_m, k,
                         range + part.pair_active_skin_m(nl, k, m.active_skin_m));
    };
    auto& block_pairs = part.active_pairs[b];
    auto& outgoing = part.active_outgoing[b];
    block_pairs.clear();
    outgoing.clear();
    const std::uint32_t block_end = part.block_begin[b + 1];
    for (std::uint32_t k = part.first_offset[part.block_begin[b]]; k < part.first_offset[block_end];
         ++k) {
      if (within(k))
        (nl.second[k] < block_end ? block_pairs : outgoing).push_back(k);
      else
        nl.tangential_overlap_m[k] = Vec3{};
    }
    auto& incoming = part.active_incoming[b];
    incoming.clear();
    for (const auto& [k, slot] : part.incoming[b]) {
      if (within(k))
        incoming.push_back({k, slot});
      else
        part.cross_history_m[slot] = Vec3{};
    }
    for (std::uint32_t i = part.block_begin[b]; i < part.block_begin[b + 1]; ++i)
      part.position_at_filter_m[i] = x[i];
  };
  for (const BodyState& bs : s.bodies) {
    if (bs.z_m < part.near_bodies_z_m - 0.5 * m.skin_m) {
      list_near_bodies();
      split_near_list(part.near_bodies, part.block_begin);
      break;
    }
  }
  const bool filter = part.filter_pending;
  part.filters += filter ? 1 : 0;
  if (filter)
    choose_active_skins();
  const auto phase_one = [&](std::size_t b) {
    const std::uint32_t block_end = part.block_begin[b + 1];
    if (filter)
      filter_pairs(b);
    for (std::uint32_t i = part.block_begin[b]; i < block_end; ++i) {
      s.force_N[i] = m.mass_kg[i] * g;
      s.torque_N_m[i] = Vec3{};
    }
    // Incoming cross pairs, for their second particle: the first is a ghost, the history the
    // second's copy in the pair's slot.
    evaluate_pairs(
        [&](const auto& visit) {
          for (const auto& [k, slot] : part.active_incoming[b])
            visit(k, slot);
        },
        scratch_[b].batch, scratch_[b].gap_batch, part.cross_history_m.data(),
        [&](std::uint32_t i) { return part.ghost_of_particle[i]; },
        [](std::uint32_t) { return kNoGhost; },
        [&](std::uint32_t, std::uint32_t j, const Vec3& on_second, const Vec3&,
            const Vec3& torque_second) {
          s.force_N[j] += on_second;
          s.torque_N_m[j] += torque_second;
        },
        std::true_type{});
    // The block's own pairs, added to both particles, by the visit and fill compiled without
    // ghosts (none of these lanes names one); then its outgoing cross pairs, added to the first
    // only (the second is a ghost). Each particle's sum keeps ascending pair order: its pairs as
    // second particle (incoming, then own) precede its pairs as first, and its own pairs as
    // first precede its outgoing ones (the list is sorted by second within first).
    const auto own_pairs = [&](const std::vector<std::uint32_t>& pairs, const auto& second_ghost,
                               const auto& emit, auto with_ghosts) {
      evaluate_pairs(
          [&](const auto& visit) {
            for (std::uint32_t k : pairs)
              visit(k, k);
          },
          scratch_[b].batch, scratch_[b].gap_batch, nl.tangential_overlap_m.data(),
          [](std::uint32_t) { return kNoGhost; }, second_ghost, emit, with_ghosts);
    };
    own_pairs(
        part.active_pairs[b], [](std::uint32_t) { return kNoGhost; },
        BothSums{s.force_N.data(), s.torque_N_m.data()}, std::false_type{});
    if (!part.active_outgoing[b].empty()) {
      own_pairs(
          part.active_outgoing[b], [&](std::uint32_t j) { return part.ghost_of_particle[j]; },
          [&](std::uint32_t i, std::uint32_t, const Vec3& on_second, const Vec3& torque_first,
              const Vec3&) {
            s.force_N[i] -= on_second;
            s.torque_N_m[i] += torque_first;
          },
          std::true_type{});
    }
  };
  const auto phase_two = [&](std::size_t b) {
    add_surface_contacts(b, scratch_[b].batch);
    if (second_half_kick) {
      half_kick(kick_arrays(m, s), part.block_begin[b], part.block_begin[b + 1], dt);
    }
  };
  if (blocks == 1) {
    phase_one(0);
    phase_two(0);
  } else {
    // The ghosts hold the state as it is now: each block packed its own after its drift (step)
    // or the split did (partition_pairs). Each block reads only its own particles and them.
    team_->run([&](std::size_t b) {
      const double start_s = seconds_now();
      phase_one(b);
      phase_two(b);
      part.busy[b].seconds += seconds_now() - start_s;
    });
  }

  part.filter_pending = false;

  // Body forces: fixed-order sums, so independent of the thread count.
  for (std::size_t b = 0; b < body_count; ++b) {
    double total = 0.0;
    for (std::size_t block = 0; block < blocks; ++block) {
      for (double f : body_force_terms_N_[block][b])
        total += f;
    }
    s.bodies[b].contact_force_z_N = total;
    s.bodies[b].load_N = body_load_N(m.scene.bodies[b], s.time_s);
  }
}

namespace {
double body_acceleration(const BodyDef& def, const BodyState& bs, double gravity_z) {
  return (bs.contact_force_z_N - bs.load_N) / def.mass_kg + gravity_z;
}
}  // namespace

void World::step() {
  const Model& m = model_;
  State& s = state_;
  const double dt = m.time_step_s;
  const double half = 0.5 * dt;
  const std::int64_t n = static_cast<std::int64_t>(m.radius_m.size());

  // Velocity Verlet, first half kick and drift, with the neighbour list's displacement test
  // (has any particle moved half the skin since the last build?) in the same pass.
  const NeighborList& nl = s.neighbors;
  const bool list_matches = nl.position_at_build_m.size() == s.position_m.size();
  const double limit_sq = 0.25 * m.skin_m * m.skin_m;
  // With one skin for all, every particle's share is half the active skin.
  const double active_limit_sq = filter_limit_sq(0.5 * m.active_skin_m);
  const std::vector<Vec3>& at_filter = partition_.position_at_filter_m;
  const bool filter_matches = list_matches && at_filter.size() == s.position_m.size();
  const bool per_particle = !partition_.uniform_active_skin;
  bool moved = false, moved_active = false;
  // In the force pass's blocks, so that each thread moves the particles whose forces it sums.
  PairPartition& part = partition_;
  const std::size_t blocks = part.busy.size();
  KickDriftArrays arrays = kick_arrays(m, s);
  if (filter_matches) {
    arrays.position_at_build_m = nl.position_at_build_m.data();
    arrays.position_at_filter_m = at_filter.data();
    arrays.filter_limit_sq = per_particle ? part.filter_limit_sq.data() : nullptr;
  }
  const auto integrate = [&](std::uint32_t begin, std::uint32_t end) {
    return kick_drift(arrays, begin, end, dt, limit_sq, active_limit_sq);
  };
  if (blocks > 1) {
    team_->run([&](std::size_t b) {
      const double start_s = seconds_now();
      const auto [moved_b, moved_active_b] =
          integrate(part.block_begin[b], part.block_begin[b + 1]);
      block_moved_[b] = {moved_b, moved_active_b};
      pack_ghosts(b);
      part.busy[b].seconds += seconds_now() - start_s;
    });
    for (const BlockFlags& f : block_moved_) {
      moved = moved || f.moved;
      moved_active = moved_active || f.moved_active;
    }
  } else {
    const auto [moved_all, moved_active_all] = integrate(0, static_cast<std::uint32_t>(n));
    moved = moved_all;
    moved_active = moved_active_all;
  }
  for (std::size_t b = 0; b < s.bodies.size(); ++b) {
    BodyState& bs = s.bodies[b];
    if (!bs.held) {
      bs.velocity_z_m_per_s +=
          half * body_acceleration(m.scene.bodies[b], bs, m.scene.gravity_m_per_s2.z);
    }
    bs.z_m += dt * bs.velocity_z_m_per_s;
  }
  s.time_s += dt;
  ++s.step;

  if (rebuild_pending_ || !filter_matches || moved)
    rebuild_neighbors();
  else if (moved_active)
    partition_.filter_pending = true;
  // Forces, and the particles' second half kick in the same pass.
  compute_forces(true);
  rebalance_blocks();

  // The bodies' second half kick with their new forces.
  for (std::size_t b = 0; b < s.bodies.size(); ++b) {
    BodyState& bs = s.bodies[b];
    if (!bs.held) {
      bs.velocity_z_m_per_s +=
          half * body_acceleration(m.scene.bodies[b], bs, m.scene.gravity_m_per_s2.z);
    }
  }

  if (s.step % m.scene.health.check_interval_steps == 0)
    check_health();
}

void World::run_until(double time_s) {
  while (state_.time_s < time_s)
    step();
}

void World::run_steps(std::uint64_t steps) {
  for (std::uint64_t k = 0; k < steps; ++k)
    step();
}

double World::kinetic_energy_J() const {
  double e = 0.0;
  for (std::size_t i = 0; i < particle_count(); ++i) {
    e += 0.5 * model_.mass_kg[i] * norm_sq(state_.velocity_m_per_s[i]) +
         0.5 / model_.inv_inertia_per_kg_m2[i] * norm_sq(state_.angular_velocity_rad_per_s[i]);
  }
  for (std::size_t b = 0; b < state_.bodies.size(); ++b) {
    const double vz = state_.bodies[b].velocity_z_m_per_s;
    e += 0.5 * model_.scene.bodies[b].mass_kg * vz * vz;
  }
  return e;
}

double World::gravitational_energy_J() const {
  double e = 0.0;
  const Vec3 g = model_.scene.gravity_m_per_s2;
  for (std::size_t i = 0; i < particle_count(); ++i) {
    e -= model_.mass_kg[i] * dot(g, state_.position_m[i]);
  }
  for (std::size_t b = 0; b < state_.bodies.size(); ++b) {
    e -= model_.scene.bodies[b].mass_kg * g.z * state_.bodies[b].z_m;
  }
  return e;
}

double World::elastic_energy_J() const {
  const Model& m = model_;
  const State& s = state_;
  const NeighborList& nl = s.neighbors;
  const auto potential = [](const PairCoefficients& c, double overlap) {
    return 0.4 * c.normal_stiffness * overlap * overlap * std::sqrt(overlap);
  };
  double e = 0.0;
  for (std::size_t k = 0; k < nl.size(); ++k) {
    const std::uint32_t i = nl.first[k], j = nl.second[k];
    const double overlap =
        m.radius_m[i] + m.radius_m[j] - std::sqrt(norm_sq(s.position_m[j] - s.position_m[i]));
    if (overlap > 0.0)
      e += potential(nl.coefficients[k], overlap);
  }
  const ContainerDef& box = m.scene.container;
  for (std::size_t i = 0; i < particle_count(); ++i) {
    const double r = m.radius_m[i];
    const auto wall = [&](const SurfaceContact& sc) {
      if (sc.overlap_m > 0.0)
        e += potential(m.wall_coefficients[i], sc.overlap_m);
    };
    if (box.has_floor)
      wall(floor_contact(box, s.position_m[i], r));
    if (box.has_cylinder)
      wall(cylinder_contact(box, s.position_m[i], r));
  }
  return e;
}

std::size_t World::active_pair_count() const {
  std::size_t count = 0;
  // A cross pair is visited by both its blocks; count it once.
  for (std::size_t b = 0; b < partition_.active_pairs.size(); ++b)
    count += partition_.active_pairs[b].size() + partition_.active_outgoing[b].size();
  return count;
}

std::size_t World::active_cross_pair_count() const {
  std::size_t count = 0;
  for (const auto& incoming : partition_.active_incoming)
    count += incoming.size();
  return count;
}

std::size_t World::contact_count() const {
  const NeighborList& nl = state_.neighbors;
  std::size_t count = 0;
  for (std::size_t k = 0; k < nl.size(); ++k) {
    const std::uint32_t i = nl.first[k], j = nl.second[k];
    const double reach = model_.radius_m[i] + model_.radius_m[j];
    if (norm_sq(state_.position_m[j] - state_.position_m[i]) < reach * reach)
      ++count;
  }
  return count;
}

namespace {
constexpr std::uint32_t kNoParticle = ~0u;
enum WorstKind { kWorstIsNone, kWorstIsPair, kWorstIsFloor, kWorstIsCylinder, kWorstIsBody };
// The largest overlap / smaller radius so far and who has it (a pair, or a particle and a
// surface: the floor, the cylinder, body `other`); a later one replaces it only if larger.
struct WorstContact {
  double fraction = 0.0;
  WorstKind kind = kWorstIsNone;
  std::uint32_t particle = 0, other = 0;
  void consider(double overlap_fraction, WorstKind what, std::uint32_t p, std::uint32_t o) {
    if (overlap_fraction > fraction) {
      fraction = overlap_fraction;
      kind = what;
      particle = p;
      other = o;
    }
  }
  // An empty `later` (fraction 0) never replaces anything.
  void merge(const WorstContact& later) {
    consider(later.fraction, later.kind, later.particle, later.other);
  }
};
// What the health check found in one block.
struct HealthScan {
  std::uint32_t first_non_finite = kNoParticle;
  double max_speed_m_per_s = 0.0;
  std::uint32_t fastest_particle = 0;
  WorstContact pairs, surfaces;
};
}  // namespace

void World::check_health() {
  const Model& m = model_;
  const State& s = state_;
  Health h;
  const auto where = [&] {
    return "at t = " + fmt(s.time_s) + " s (step " + std::to_string(s.step) + ")";
  };
  const double suggested =
      m.time_step_s > m.stable_step.time_step_s ? m.stable_step.time_step_s : 0.5 * m.time_step_s;
  const auto advice = [&] {
    return "; time step " + fmt(m.time_step_s) + " s, try " + fmt(suggested) +
           " s (automatic estimate " + fmt(m.stable_step.time_step_s) + " s, limited by " +
           m.stable_step.limiting_contact + ")";
  };
  const auto neighbours_of = [&](std::size_t i) {
    std::string list;
    const NeighborList& nl = s.neighbors;
    for (std::uint32_t e = nl.incidence_offset[i];
         e < nl.incidence_offset[i + 1] && e < nl.incidence_offset[i] + 8; ++e) {
      const std::uint32_t k = nl.incidence[e] & ~NeighborList::kSecondFlag;
      list += (list.empty() ? "" : ", ") +
              std::to_string(nl.first[k] == i ? nl.second[k] : nl.first[k]);
    }
    return list.empty() ? std::string("none") : "particles " + list;
  };
  // The scan, in the force pass's blocks on their threads (it runs every check interval, and on
  // one thread the other waited for it: 0.4-0.5 % of a 2-thread step, perf), each block over
  // its particles and the pairs whose first particle it owns. The blocks' findings are merged
  // in block order, pairs before surfaces, keeping the first maximum as one pass over
  // everything would: the diagnosis does not depend on the thread count.
  const NeighborList& nl = s.neighbors;
  const ContainerDef& box = m.scene.container;
  // Every list build splits the pairs (prepare_pair_pass), so the split matches the list.
  const std::vector<std::uint32_t>& block_begin = partition_.block_begin;
  const std::size_t blocks = block_begin.size() - 1;
  std::vector<HealthScan> scans(blocks);
  const auto scan_block = [&](std::size_t b) {
    HealthScan& hs = scans[b];
    const std::uint32_t begin = block_begin[b], end = block_begin[b + 1];
    for (std::uint32_t k = partition_.first_offset[begin]; k < partition_.first_offset[end]; ++k) {
      const std::uint32_t i = nl.first[k], j = nl.second[k];
      const double overlap =
          m.radius_m[i] + m.radius_m[j] - norm(s.position_m[j] - s.position_m[i]);
      hs.pairs.consider(overlap / std::min(m.radius_m[i], m.radius_m[j]), kWorstIsPair, i, j);
    }
    for (std::uint32_t i = begin; i < end; ++i) {
      if (hs.first_non_finite == kNoParticle &&
          !(is_finite(s.position_m[i]) && is_finite(s.velocity_m_per_s[i]) &&
            is_finite(s.angular_velocity_rad_per_s[i]))) {
        hs.first_non_finite = i;
      }
      const double speed = norm(s.velocity_m_per_s[i]);
      if (speed > hs.max_speed_m_per_s) {
        hs.max_speed_m_per_s = speed;
        hs.fastest_particle = i;
      }
      const double r = m.radius_m[i];
      if (box.has_floor)
        hs.surfaces.consider(floor_contact(box, s.position_m[i], r).overlap_m / r, kWorstIsFloor, i,
                             0);
      if (box.has_cylinder) {
        hs.surfaces.consider(cylinder_contact(box, s.position_m[i], r).overlap_m / r,
                             kWorstIsCylinder, i, 0);
      }
      for (std::size_t body = 0; body < s.bodies.size(); ++body) {
        const BodyDef& def = m.scene.bodies[body];
        hs.surfaces.consider(
            body_contact(def, s.bodies[body].z_m, s.position_m[i], r, 0.0).overlap_m / r,
            kWorstIsBody, i, static_cast<std::uint32_t>(body));
      }
    }
  };
  team_->run(scan_block);  // one member per block; a team of one runs it here
  std::uint32_t non_finite = kNoParticle;
  WorstContact worst_found;
  for (const HealthScan& hs : scans) {
    non_finite = std::min(non_finite, hs.first_non_finite);
    if (hs.max_speed_m_per_s > h.max_speed_m_per_s) {
      h.max_speed_m_per_s = hs.max_speed_m_per_s;
      h.fastest_particle = hs.fastest_particle;
    }
    worst_found.merge(hs.pairs);
  }
  for (const HealthScan& hs : scans)
    worst_found.merge(hs.surfaces);
  if (non_finite != kNoParticle) {
    throw SimulationError("non-finite state of particle " + std::to_string(non_finite) + " " +
                          where() + " (its neighbours: " + neighbours_of(non_finite) + ")" +
                          advice());
  }
  for (std::size_t b = 0; b < s.bodies.size(); ++b) {
    if (!std::isfinite(s.bodies[b].z_m) || !std::isfinite(s.bodies[b].velocity_z_m_per_s)) {
      throw SimulationError("non-finite state of body '" + m.scene.bodies[b].name + "' " + where() +
                            advice());
    }
  }
  h.max_overlap_fraction = worst_found.fraction;
  switch (worst_found.kind) {
    case kWorstIsPair:
      h.worst_contact = "particles " + std::to_string(worst_found.particle) + " and " +
                        std::to_string(worst_found.other);
      break;
    case kWorstIsFloor:
      h.worst_contact = "particle " + std::to_string(worst_found.particle) + " and the floor";
      break;
    case kWorstIsCylinder:
      h.worst_contact =
          "particle " + std::to_string(worst_found.particle) + " and the cylinder wall";
      break;
    case kWorstIsBody:
      h.worst_contact = "particle " + std::to_string(worst_found.particle) + " and body '" +
                        m.scene.bodies[worst_found.other].name + "'";
      break;
    case kWorstIsNone:  // nothing overlaps
      break;
  }
  health_ = h;
  // Without any overlap left (the pair already flew apart), name the fastest particle's
  // closest neighbour instead: that is the contact that blew up.
  const auto closest_to = [&](std::size_t i) {
    double best_gap = kInfinite;
    std::size_t best = i;
    for (std::uint32_t e = nl.incidence_offset[i]; e < nl.incidence_offset[i + 1]; ++e) {
      const std::uint32_t k = nl.incidence[e] & ~NeighborList::kSecondFlag;
      const std::size_t j = nl.first[k] == i ? nl.second[k] : nl.first[k];
      const double gap = norm(s.position_m[j] - s.position_m[i]) - m.radius_m[i] - m.radius_m[j];
      if (gap < best_gap) {
        best_gap = gap;
        best = j;
      }
    }
    if (best == i) {  // flew out of its list: search everyone (error path only)
      for (std::size_t j = 0; j < particle_count(); ++j) {
        if (j == i)
          continue;
        const double gap = norm(s.position_m[j] - s.position_m[i]) - m.radius_m[i] - m.radius_m[j];
        if (gap < best_gap) {
          best_gap = gap;
          best = j;
        }
      }
    }
    if (best == i)
      return std::string("particle ") + std::to_string(i) + " is alone";
    return "closest pair particles " + std::to_string(std::min(i, best)) + " and " +
           std::to_string(std::max(i, best)) + ", gap " + fmt(1e3 * best_gap) + " mm";
  };
  const std::string worst = h.worst_contact.empty()
                                ? closest_to(h.fastest_particle)
                                : "worst contact " + h.worst_contact + " overlapping by " +
                                      fmt(100.0 * h.max_overlap_fraction) +
                                      " % of the smaller radius";
  if (h.max_overlap_fraction > m.scene.health.max_overlap_fraction) {
    throw SimulationError("excessive overlap " + where() + ": " + worst + " (limit " +
                          fmt(100.0 * m.scene.health.max_overlap_fraction) + " %)" + advice());
  }
  const double speed_limit =
      std::max(m.scene.health.max_speed_m_per_s, 2.0 * m.moisture_speed_bound_m_per_s);
  if (h.max_speed_m_per_s > speed_limit) {
    throw SimulationError("kinetic energy blow-up " + where() + ": particle " +
                          std::to_string(h.fastest_particle) + " moves at " +
                          fmt(h.max_speed_m_per_s) + " m/s (limit " + fmt(speed_limit) + " m/s); " +
                          worst + advice());
  }
}

std::uint64_t World::state_hash() const {
  Fnv1a f;
  const State& s = state_;
  f.vec(s.position_m);
  f.vec(s.velocity_m_per_s);
  f.vec(s.angular_velocity_rad_per_s);
  f.vec(s.neighbors.tangential_overlap_m);
  f.vec(s.floor_tangential_overlap_m);
  f.vec(s.cylinder_tangential_overlap_m);
  for (const auto& h : s.body_tangential_overlap_m)
    f.vec(h);
  for (const BodyState& b : s.bodies) {
    f.bytes(&b.z_m, sizeof b.z_m);
    f.bytes(&b.velocity_z_m_per_s, sizeof b.velocity_z_m_per_s);
  }
  f.bytes(&s.time_s, sizeof s.time_s);
  f.bytes(&s.step, sizeof s.step);
  return f.h;
}

}  // namespace wetbase::sim
