#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim_core/material.hpp"
#include "sim_core/neighbor_grid.hpp"
#include "sim_core/scene.hpp"
#include "sim_core/time_step.hpp"
#include "sim_core/vec3.hpp"

namespace wetbase::sim {

// Invalid scene definition. field() names the offending member, e.g. "particles[3].radius_m".
class SceneError : public std::invalid_argument {
 public:
  SceneError(std::string field, const std::string& message)
      : std::invalid_argument(field + ": " + message), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

// The run became unstable (non-finite state, excessive overlap, runaway speed). The message
// names the time, the step, the worst contact and a step that would be stable.
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Everything fixed for the duration of a run, derived once from the SceneDef (MuJoCo's
// mjModel): per-particle constants, mixed material pairs, geometry, force laws, the step.
// Largest explicit time step accepted, as a multiple of the automatic estimate.
inline constexpr int kMaxStepOverAutomatic = 5;
// Active skin as a fraction of the smallest radius: the force pass visits only the listed pairs
// within it, so a settled bed evaluates little more than its contacts. The refilters it costs
// in motion are cheaper than the lanes it saves (docs/decisions.md#active-skin). Results do not
// depend on it.
inline constexpr double kActiveSkinFractionOfMinRadius = 0.005;

struct Model {
  SceneDef scene;  // the definition it was built from (bodies, container, laws, settings)

  // Per particle (shape: particle count); constant during the run.
  std::vector<double> radius_m;
  std::vector<double> mass_kg;
  std::vector<double> inv_mass_per_kg;
  std::vector<double> inv_inertia_per_kg_m2;  // solid sphere, I = 2/5 m r^2
  std::vector<std::uint32_t> material;
  // Coefficients of each particle against the container's floor and cylinder (flat surfaces
  // of the container material, memo eq 17), evaluated once.
  std::vector<PairCoefficients> wall_coefficients;

  // Material pairs, row-major (shape: materials x materials).
  std::vector<MaterialPair> material_pairs;
  std::size_t material_count = 0;

  double time_step_s = 0.0;
  StableStep stable_step;  // the automatic estimate, reported even when overridden
  double min_radius_m = 0.0;
  double max_radius_m = 0.0;
  double skin_m = 0.0;  // Verlet skin
  // Narrower skin of the pairs each step evaluates: the listed pairs within it of their range
  // at the last filtering (min(skin, kActiveSkinFractionOfMinRadius r_min)). It is the least:
  // a pair of fast particles gets a wider one (choose_active_skins, pair_partition.cpp).
  double active_skin_m = 0.0;
  double moisture_range_m = 0.0;  // largest gap with a moisture force (0 when dry)
  // Upper bound on the relative speed the moisture force alone can give two of the smallest
  // particles (its largest force over its whole range); the health check's speed limit is
  // at least twice it, since such speeds are physics, not blow-up.
  double moisture_speed_bound_m_per_s = 0.0;

  const MaterialPair& pair(std::uint32_t a, std::uint32_t b) const {
    return material_pairs[a * material_count + b];
  }
};

// State of one vertically moving body.
struct BodyState {
  double z_m = 0.0;  // reference height (disc bottom / cone tip)
  double velocity_z_m_per_s = 0.0;
  double contact_force_z_N = 0.0;  // sum of particle forces on the body, last step
  double load_N = 0.0;             // applied downward load, last step
  bool held = false;
};

// Everything that changes (MuJoCo's mjData). Written by World::step.
struct State {
  // Per particle (shape: particle count). Forces and torques are written by the force pass
  // and read by both half kicks of the next velocity-Verlet step; they are padded to 32 bytes
  // (PaddedVec3) for the pair pass's adds.
  std::vector<Vec3> position_m;
  std::vector<Vec3> velocity_m_per_s;
  std::vector<Vec3> angular_velocity_rad_per_s;
  std::vector<PaddedVec3> force_N;
  std::vector<PaddedVec3> torque_N_m;
  // Contact history with the container and bodies, one slot per particle (and body).
  std::vector<Vec3> floor_tangential_overlap_m;
  std::vector<Vec3> cylinder_tangential_overlap_m;
  std::vector<std::vector<Vec3>> body_tangential_overlap_m;  // [body][particle]

  std::vector<BodyState> bodies;
  NeighborList neighbors;

  double time_s = 0.0;
  std::uint64_t step = 0;
  std::mt19937_64 rng;
};

// Diagnostics of the latest health check.
struct Health {
  double max_overlap_fraction = 0.0;  // largest overlap / smaller radius
  std::string worst_contact;          // who has it
  double max_speed_m_per_s = 0.0;
  std::uint32_t fastest_particle = 0;
};

struct WorldInternals;

class World {
 public:
  // Validates the scene (throws SceneError naming the field), derives the model and the initial
  // state, builds the neighbour list and evaluates the forces at t = 0.
  explicit World(const SceneDef& scene);
  // Movable (a bench replaces its world by assignment), not copyable: it owns its threads.
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  ~World();

  // One velocity-Verlet step. Throws SimulationError when the health check fails.
  void step();
  // Steps until time_s() >= t (at most one step past it).
  void run_until(double time_s);
  void run_steps(std::uint64_t steps);

  const Model& model() const { return model_; }
  const State& state() const { return state_; }
  // Direct access for test procedures (moving a lid, changing a load). Callers that change
  // positions should call invalidate_neighbors().
  State& mutable_state() { return state_; }
  BodyDef& mutable_body_def(std::size_t body) { return model_.scene.bodies[body]; }
  void invalidate_neighbors() { rebuild_pending_ = true; }
  // Replaces the moisture law, e.g. with liquid bridges sized from the settled specimen; the
  // neighbour list is rebuilt for the new range before the next force evaluation. Throws
  // SceneError like the constructor for an invalid law.
  void set_moisture(const MoistureLaw& law);
  // Rebuilds the neighbour list and re-evaluates the forces, e.g. after a checkpoint from a
  // scene with other laws (the dry drop) was loaded into this one.
  void refresh_forces() {
    rebuild_neighbors();
    compute_forces();
  }

  double time_s() const { return state_.time_s; }
  double time_step_s() const { return model_.time_step_s; }
  std::size_t particle_count() const { return model_.radius_m.size(); }

  double kinetic_energy_J() const;
  double gravitational_energy_J() const;  // relative to z = 0
  // Hertz normal potential (2/5) k_n delta^(5/2) of the particle-particle, floor and cylinder
  // contacts; tangential springs and body contacts are not included (for energy checks of
  // frictionless, body-free scenes).
  double elastic_energy_J() const;
  std::size_t contact_count() const;  // particle-particle pairs with overlap > 0
  // Listed pairs the force pass visited at the last step (those within the active skin).
  std::size_t active_pair_count() const;
  // Of those, the pairs whose particles lie in different threads' blocks: each is evaluated
  // by both blocks, so the force pass runs active_pair_count() + this many lanes.
  std::size_t active_cross_pair_count() const;
  // Particles that another block reads as a ghost record.
  std::size_t ghost_count() const;
  // How often the threads' split was redone from measured times (rebalance_blocks).
  std::uint64_t thread_rebalance_count() const;
  // Each particle's share of the active skin at the last filtering (choose_active_skins).
  const std::vector<double>& active_half_skins_m() const;
  // Steps timed in the balancer's current window (list builds do not restart it).
  std::uint64_t balance_window_steps() const;
  // How often the force pass refiltered the active pairs (after every list build, and when a
  // particle had moved 0.45 active skins since the last filtering).
  std::uint64_t active_pair_filter_count() const;
  // Re-splits the particles among threads as if particle i cost rate_per_particle[i] times the
  // work model (the balancer's own estimate otherwise). For tests: results do not depend on it.
  void set_thread_cost_rates(std::vector<double> rate_per_particle);
  // The first particle of each thread's block, and the particle count at the end.
  const std::vector<std::uint32_t>& thread_block_begin() const;
  const Health& last_health() const { return health_; }
  // Runs the health check now; throws SimulationError when it fails.
  void check_health();

  // 64-bit FNV-1a hash of positions, velocities, spins, contact histories, bodies and time.
  std::uint64_t state_hash() const;

  // Versioned binary checkpoint of the whole state (see checkpoint.cpp for the layout).
  void save_checkpoint(const std::string& path) const;
  // Restores a checkpoint written for a world with the same particles and bodies. The model
  // (laws, step, loads) comes from this world's scene, so a restored run with the same scene
  // continues bit-identically.
  void load_checkpoint(const std::string& path);

 private:
  // Forces and torques of the current state; with second_half_kick, also the second half kick
  // of velocity Verlet for the particles, fused into the same pass (force_pass.cpp).
  void compute_forces(bool second_half_kick = false);
  void rebuild_neighbors();
  // Derives from a new neighbour list what the pair pass needs: the per-pair coefficients, the
  // particles near the container and the split of the work among threads (pair_partition.cpp).
  void prepare_pair_pass();
  // Makes `law` the scene's, with what it leaves to the particles filled in, and derives its
  // range and speed bound (constructor and set_moisture).
  void adopt_moisture(const MoistureLaw& law);

  Model model_;
  State state_;
  Health health_;
  bool rebuild_pending_ = false;
  // The threads, the split of the pair pass among them and its scratch (world_internal.hpp).
  std::unique_ptr<WorldInternals> internals_;
};

// Validates a scene; throws SceneError for the first problem found.
void validate_scene(const SceneDef& scene);

// sum r^4 / sum r^3: the radius averaged over the particles' volume (the exponential law's
// default decay length R_m, report Fig 106).
double volume_averaged_radius_m(const std::vector<double>& radius_m);

}  // namespace wetbase::sim
