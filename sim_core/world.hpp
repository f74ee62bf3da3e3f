#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim_core/contact_batch.hpp"
#include "sim_core/material.hpp"
#include "sim_core/neighbor_grid.hpp"
#include "sim_core/scene.hpp"
#include "sim_core/thread_team.hpp"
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
// Active skin as a fraction of the smallest radius. On the settled dense bed 0.005 leaves 4.86
// of the 7.60 listed pairs per particle to evaluate (4.47 in contact; 5.50 at 0.05). The
// refilters it costs in motion are cheaper than the lanes it saves: against 0.05, 1.078 on the
// dense bed and 1.073 on the plate's loading (one thread), 1.13 on two threads, 1.017 on the
// liquid-bridge bed; 0.002 gains at most 1 % more (docs/performance.md). Results do not depend
// on it.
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
  // a pair of fast particles gets a wider one (World::choose_active_skins).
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

class World {
 public:
  // Validates the scene (throws SceneError naming the field), derives the model and the initial
  // state, builds the neighbour list and evaluates the forces at t = 0.
  explicit World(const SceneDef& scene);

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
  std::size_t ghost_count() const { return partition_.ghost.size(); }
  // How often the threads' split was redone from measured times (rebalance_blocks).
  std::uint64_t thread_rebalance_count() const { return partition_.rebalances; }
  // Each particle's share of the active skin at the last filtering (choose_active_skins).
  const std::vector<double>& active_half_skins_m() const { return partition_.active_half_skin_m; }
  // Steps timed in the balancer's current window (list builds do not restart it).
  std::uint64_t balance_window_steps() const { return partition_.steps_timed; }
  // How often the force pass refiltered the active pairs (after every list build, and when a
  // particle had moved 0.45 active skins since the last filtering).
  std::uint64_t active_pair_filter_count() const { return partition_.filters; }
  // Re-splits the particles among threads as if particle i cost rate_per_particle[i] times the
  // work model (the balancer's own estimate otherwise). For tests: results do not depend on it.
  void set_thread_cost_rates(std::vector<double> rate_per_particle);
  // The first particle of each thread's block, and the particle count at the end.
  const std::vector<std::uint32_t>& thread_block_begin() const { return partition_.block_begin; }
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
  // of velocity Verlet for the particles, fused into the same pass.
  void compute_forces(bool second_half_kick = false);
  template <class Moisture>
  void compute_forces_with(const Moisture& law, bool second_half_kick);
  void rebuild_neighbors();
  // Derives from a new neighbour list what the pair pass needs: the per-pair coefficients, the
  // particles near the container and the split of the work among threads.
  void prepare_pair_pass();
  // Splits the particles and their pairs into one block per thread, balanced by the work model
  // times the measured cost rates; the neighbour list must hold every pair's history (as it
  // does between steps).
  void partition_pairs();
  // Lists the particles that may touch a body (PairPartition::near_bodies) from the bodies'
  // present heights; each block's range of them is the split's to set (split_near_list).
  void list_near_bodies();
  // Copies block's ghost particles from the state (after its drift, and at every split).
  void pack_ghosts(std::size_t block);
  // Each particle's share of the active skin and its displacement limit, from its speed, at a
  // filtering.
  void choose_active_skins();
  // Each step on several threads, records each block's busy time per unit of modeled work;
  // every kRebalanceWindowSteps steps, when the blocks' median rates predict a step more than
  // kRebalanceThreshold over the mean (rebalance_corrections), corrects the cost rates by them
  // and splits again.
  void rebalance_blocks();
  // Makes `law` the scene's, with what it leaves to the particles filled in, and derives its
  // range and speed bound (constructor and set_moisture).
  void adopt_moisture(const MoistureLaw& law);

  Model model_;
  State state_;
  // How the pair pass splits among threads (derived from the neighbour list, not state).
  // Block b owns particles [block_begin[b], block_begin[b + 1]) and the pairs whose first
  // particle it owns. A pair whose second particle lies in a later block ("cross" pair) is
  // evaluated by both blocks, as LAMMPS does with newton off for ghost pairs: the second's
  // block first (for the second particle only, its history copy in a slot), the first's among
  // its pairs (for the first only, its history copy in the list). Both evaluate the same
  // values in the same way, so the copies stay bit-identical, no result crosses between
  // threads, and every particle sums its pairs in ascending pair order.
  // One split serves every pass of a step (integration, both phases), so that a particle's
  // data stay in one core's cache from step to step.
  struct PairPartition {
    std::vector<std::uint32_t> block_begin;
    // Particles within a skin of the floor (near_floor) and of the cylinder (near_cylinder)
    // when the list was built, ascending; those of block b are [begin[b], begin[b + 1]).
    // walls_near: how many of the two each particle was near (a term of the split's work model).
    struct NearWall {
      std::vector<std::uint32_t> particles;
      std::vector<std::uint32_t> begin;
    };
    NearWall near_floor, near_cylinder;
    // Particles that may touch a body before the bodies are listed again (near_bodies): those
    // whose top came within a skin of near_bodies_z_m, the lowest body's lowest point (a disc's
    // bottom face, the cone-rod's tip) when they were listed, from where the neighbour list was
    // built. A particle moves less than half a skin from there before the next build, so the
    // listing holds while no body has gone more than half a skin below near_bodies_z_m; the
    // force pass lists them again when one has. The others lie below every body and are not
    // visited: their body histories were cleared at the listing, as a visit would clear them.
    NearWall near_bodies;
    double near_bodies_z_m = 0.0;
    std::vector<std::uint8_t> walls_near;
    std::vector<std::uint32_t> first_offset;  // pairs of first particle i: [i], [i + 1])
    std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> incoming;  // (pair, slot)
    // Per cross pair, in ascending pair order: the second particle's copy of its tangential
    // history (the first's is in the list).
    std::vector<Vec3> cross_history_m;
    // The pairs the force pass visits, per block: those whose first particle it owns (its own,
    // both particles in the block, and apart from them its outgoing cross pairs, the second in
    // a later block), and its incoming cross pairs as (pair, slot); those within the active
    // skin of their range when filtered, in ascending pair order. A pair's active skin is the
    // sum of its particles' shares (active_half_skin_m). Refiltered after every list build and
    // when a particle has moved 0.9 of its share since the last filtering, so no pair left out
    // can come into range before the next: the forces are those of the whole list, bit for
    // bit.
    std::vector<std::vector<std::uint32_t>> active_pairs;
    std::vector<std::vector<std::uint32_t>> active_outgoing;
    std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> active_incoming;
    std::vector<Vec3> position_at_filter_m;
    // Per particle, at the last filtering: its share of the active skin (a pair is visited when
    // within the sum of its particles' shares of its range) and the squared displacement after
    // which the pairs are filtered again.
    std::vector<double> active_half_skin_m;
    std::vector<double> filter_limit_sq;
    bool uniform_active_skin = true;
    // The active skin of listed pair k: the sum of its particles' shares (`uniform_skin_m`, the
    // model's active skin, when every particle has the least share).
    double pair_active_skin_m(const NeighborList& nl, std::size_t k, double uniform_skin_m) const {
      return uniform_active_skin
                 ? uniform_skin_m
                 : active_half_skin_m[nl.first[k]] + active_half_skin_m[nl.second[k]];
    }
    bool filter_pending = true;
    std::uint64_t filters = 0;
    // Ghosts: the particles of cross pairs, packed by their own block right after its drift
    // and at every split (ghost_particle ascending, block b's are [ghost_begin[b], [b + 1])),
    // so that the other block reads them as one contiguous run instead of scattered lines
    // another core has just written.
    // 16-byte aligned for the packing's streamed stores (pack_ghosts).
    struct alignas(16) Ghost {
      Vec3 position_m, velocity_m_per_s, angular_velocity_rad_per_s;
      double radius_m;
    };
    std::vector<Ghost> ghost;
    std::vector<std::uint32_t> ghost_particle;
    std::vector<std::uint32_t> ghost_begin;
    std::vector<std::uint32_t> ghost_of_particle;  // per particle, ~0 for none
    // Balancing: each particle's relative cost per unit of the work model, corrected from the
    // blocks' measured busy times (rebalance_blocks); not state, results do not depend on it.
    std::vector<double> cost_rate;
    std::vector<double> modeled_cost;  // per block, at the split
    // The balancer's window, which list builds do not interrupt: per block, the seconds its
    // passes took in this step, and for every step of the window that time per unit of the
    // modeled cost of the split the step ran with.
    struct alignas(64) BusyTime {
      double seconds = 0.0;
    };
    std::vector<BusyTime> busy;
    std::vector<std::vector<double>> seconds_per_cost;
    std::uint64_t steps_timed = 0;
    std::uint64_t rebalances = 0;
    void reset_balance_window(std::size_t blocks) {
      busy.assign(blocks, {});
      seconds_per_cost.resize(blocks);
      for (auto& samples : seconds_per_cost)
        samples.clear();
      steps_timed = 0;
    }
  };
  PairPartition partition_;
  // Kernel scratch, one per block: its batch, and the moist pass's gap lanes. Each block's sits
  // in pages of its own, a guard page past the last. Side by side, the lower block's thread,
  // going through the end of its batch, slowed the next block's pair passes by a third on two
  // threads (their lane listing by half), although no line was shared; most likely the
  // hardware prefetchers ran ahead into the next lines, which the other thread writes at every
  // lane (docs/performance.md, "The blocks' batches a page apart").
  struct alignas(4096) BlockScratch {
    ContactBatch batch;
    ContactBatch gap_batch;
    char guard[4096];
  };
  std::vector<BlockScratch> scratch_;
  // Per block and body: the z forces of the block's lanes with that body, in lane order (by
  // particle), summed after the parallel pass in block order. That is every particle's force
  // in ascending order, bit for bit (from +0, a zero added changes no sum), without the zeros
  // of the particles apart from the body (a serial add per particle per body each step).
  std::vector<std::vector<std::vector<double>>> body_force_terms_N_;
  Health health_;
  bool rebuild_pending_ = false;
  // The scene's threads, one per block; every parallel pass of the world runs on it.
  std::unique_ptr<ThreadTeam> team_;
  // Each block's displacement tests in the step's first pass, a line each.
  struct alignas(64) BlockFlags {
    bool moved = false, moved_active = false;
  };
  std::vector<BlockFlags> block_moved_;
};

// Validates a scene; throws SceneError for the first problem found.
void validate_scene(const SceneDef& scene);

// sum r^4 / sum r^3: the radius averaged over the particles' volume (the exponential law's
// default decay length R_m, report Fig 106).
double volume_averaged_radius_m(const std::vector<double>& radius_m);

}  // namespace wetbase::sim
