// The World's construction, its step and what it reports of its state (energies, counts,
// the hash). The stages a step runs live in files of their own: pair_partition.cpp (what a
// neighbour-list build derives, the threads' split), force_pass.cpp, health_check.cpp, and
// scene_validation.cpp for the scene's checks.

#include "sim_core/world.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <type_traits>
#include <variant>

#include "sim_core/hash.hpp"
#include "sim_core/integrate.hpp"
#include "sim_core/walls.hpp"
#include "sim_core/world_internal.hpp"

namespace wetbase::sim {

namespace {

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

namespace {

// The particles' constants, the mixed material pairs and the particles' wall coefficients.
void derive_particle_constants(Model& m) {
  const SceneDef& scene = m.scene;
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
}

// The time step (refused beyond kMaxStepOverAutomatic times the automatic estimate) and the
// skins.
void derive_step_and_skins(Model& m) {
  const SceneDef& scene = m.scene;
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
}

// The particles and bodies as the scene sets them, with zero forces and histories.
void set_initial_state(const SceneDef& scene, State& s) {
  const std::size_t n = scene.particles.size();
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
}

}  // namespace

World::World(const SceneDef& scene) {
  validate_scene(scene);
  model_.scene = scene;
  derive_particle_constants(model_);
  derive_step_and_skins(model_);
  adopt_moisture(scene.moisture);
  set_initial_state(scene, state_);

  internals_ = std::make_unique<WorldInternals>(static_cast<std::size_t>(scene.threads));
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
                      state_.neighbors, internals_->team);
  prepare_pair_pass();
  rebuild_pending_ = false;
}

World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;
World::~World() = default;

namespace {

double body_acceleration(const BodyDef& def, const BodyState& bs, double gravity_z) {
  return (bs.contact_force_z_N - bs.load_N) / def.mass_kg + gravity_z;
}

// A half kick of every body that is not held, from its last forces.
void half_kick_bodies(const Model& m, State& s, double half_dt) {
  for (std::size_t b = 0; b < s.bodies.size(); ++b) {
    BodyState& bs = s.bodies[b];
    if (!bs.held) {
      bs.velocity_z_m_per_s +=
          half_dt * body_acceleration(m.scene.bodies[b], bs, m.scene.gravity_m_per_s2.z);
    }
  }
}

// What the first pass of a step found: whether the lists match the particles, and the
// displacement tests.
struct FirstPass {
  bool filter_matches = false;
  bool moved = false, moved_active = false;
};

// Velocity Verlet, first half kick and drift of the particles, with the neighbour list's
// displacement test (has any particle moved half the skin since the last build?) in the same
// pass; on several threads, each block then packs its ghosts.
FirstPass kick_drift_particles(const Model& m, State& s, WorldInternals& in) {
  const double dt = m.time_step_s;
  const std::int64_t n = static_cast<std::int64_t>(m.radius_m.size());
  const NeighborList& nl = s.neighbors;
  const bool list_matches = nl.position_at_build_m.size() == s.position_m.size();
  const double limit_sq = 0.25 * m.skin_m * m.skin_m;
  // With one skin for all, every particle's share is half the active skin.
  const double active_limit_sq = filter_limit_sq(0.5 * m.active_skin_m);
  PairPartition& part = in.partition;
  const std::vector<Vec3>& at_filter = part.position_at_filter_m;
  FirstPass pass;
  pass.filter_matches = list_matches && at_filter.size() == s.position_m.size();
  const bool per_particle = !part.uniform_active_skin;
  // In the force pass's blocks, so that each thread moves the particles whose forces it sums.
  const std::size_t blocks = part.busy.size();
  KickDriftArrays arrays = kick_arrays(m, s);
  if (pass.filter_matches) {
    arrays.position_at_build_m = nl.position_at_build_m.data();
    arrays.position_at_filter_m = at_filter.data();
    arrays.filter_limit_sq = per_particle ? part.filter_limit_sq.data() : nullptr;
  }
  const auto integrate = [&](std::uint32_t begin, std::uint32_t end) {
    return kick_drift(arrays, begin, end, dt, limit_sq, active_limit_sq);
  };
  if (blocks > 1) {
    in.team.run([&](std::size_t b) {
      const double start_s = seconds_now();
      const auto [moved_b, moved_active_b] =
          integrate(part.block_begin[b], part.block_begin[b + 1]);
      in.block_moved[b] = {moved_b, moved_active_b};
      pack_ghosts(m, s, part, b);
      part.busy[b].seconds += seconds_now() - start_s;
    });
    for (const BlockFlags& f : in.block_moved) {
      pass.moved = pass.moved || f.moved;
      pass.moved_active = pass.moved_active || f.moved_active;
    }
  } else {
    const auto [moved_all, moved_active_all] = integrate(0, static_cast<std::uint32_t>(n));
    pass.moved = moved_all;
    pass.moved_active = moved_active_all;
  }
  return pass;
}

}  // namespace

void World::step() {
  const Model& m = model_;
  State& s = state_;
  const double dt = m.time_step_s;
  const double half = 0.5 * dt;

  const FirstPass first = kick_drift_particles(m, s, *internals_);
  half_kick_bodies(m, s, half);
  for (BodyState& bs : s.bodies)
    bs.z_m += dt * bs.velocity_z_m_per_s;
  s.time_s += dt;
  ++s.step;

  if (rebuild_pending_ || !first.filter_matches || first.moved)
    rebuild_neighbors();
  else if (first.moved_active)
    internals_->partition.filter_pending = true;
  // Forces, and the particles' second half kick in the same pass.
  compute_forces(true);
  rebalance_blocks(m, s, internals_->partition);

  // The bodies' second half kick with their new forces.
  half_kick_bodies(m, s, half);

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
  const PairPartition& p = internals_->partition;
  std::size_t count = 0;
  // A cross pair is visited by both its blocks; count it once.
  for (std::size_t b = 0; b < p.active_pairs.size(); ++b)
    count += p.active_pairs[b].size() + p.active_outgoing[b].size();
  return count;
}

std::size_t World::active_cross_pair_count() const {
  std::size_t count = 0;
  for (const auto& incoming : internals_->partition.active_incoming)
    count += incoming.size();
  return count;
}

std::size_t World::ghost_count() const {
  return internals_->partition.ghost.size();
}

std::uint64_t World::thread_rebalance_count() const {
  return internals_->partition.rebalances;
}

const std::vector<double>& World::active_half_skins_m() const {
  return internals_->partition.active_half_skin_m;
}

std::uint64_t World::balance_window_steps() const {
  return internals_->partition.steps_timed;
}

std::uint64_t World::active_pair_filter_count() const {
  return internals_->partition.filters;
}

const std::vector<std::uint32_t>& World::thread_block_begin() const {
  return internals_->partition.block_begin;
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
