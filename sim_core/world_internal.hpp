#pragma once

// The engine's machinery behind World (world.hpp): how the pair pass splits among threads, the
// kernels' scratch, and the stages of a step that the World's members call. Included only by
// the engine's own .cpp files (world, pair_partition, force_pass, health_check,
// scene_validation); callers see World's public members alone.
//
// The stages are free functions of what they read and write, (const Model&, State&, ...), so
// that each signature shows what a stage can change.

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "sim_core/contact_batch.hpp"
#include "sim_core/format.hpp"
#include "sim_core/integrate.hpp"
#include "sim_core/neighbor_grid.hpp"
#include "sim_core/thread_team.hpp"
#include "sim_core/world.hpp"

namespace wetbase::sim {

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
    return uniform_active_skin ? uniform_skin_m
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

// Kernel scratch, one per block: its batch, and the moist pass's gap lanes. Each block's sits
// in pages of its own, a guard page past the last. Side by side, the lower block's thread,
// going through the end of its batch, slowed the next block's pair passes on two threads,
// although no line was shared; most likely the hardware prefetchers ran ahead into the next
// lines, which the other thread writes at every lane (docs/decisions.md#block-scratch).
struct alignas(4096) BlockScratch {
  ContactBatch batch;
  ContactBatch gap_batch;
  char guard[4096];
};

// Each block's displacement tests in the step's first pass, a line each.
struct alignas(64) BlockFlags {
  bool moved = false, moved_active = false;
};

// What a World holds besides its Model, State and Health: derived from them, never state
// (a checkpoint does not hold it, and results do not depend on it).
struct WorldInternals {
  explicit WorldInternals(std::size_t threads) : team(threads), block_moved(team.size()) {}

  // The scene's threads, one per block; every parallel pass of the world runs on it.
  ThreadTeam team;
  PairPartition partition;
  std::vector<BlockScratch> scratch;
  // Per block and body: the z forces of the block's lanes with that body, in lane order (by
  // particle), summed after the parallel pass in block order. That is every particle's force
  // in ascending order, bit for bit (from +0, a zero added changes no sum), without the zeros
  // of the particles apart from the body (a serial add per particle per body each step).
  std::vector<std::vector<std::vector<double>>> body_force_terms_N;
  std::vector<BlockFlags> block_moved;
};

// Wall-clock seconds, for the balancer's busy times.
inline double seconds_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

inline std::string fmt(double v) {
  return format_g(v);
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
inline bool pair_within(const NeighborList& nl, const std::vector<Vec3>& x,
                        const std::vector<double>& radius_m, std::size_t k, double gap_m) {
  const std::uint32_t i = nl.first[k], j = nl.second[k];
  const double reach = radius_m[i] + radius_m[j] + gap_m;
  return norm_sq(x[j] - x[i]) < reach * reach;
}

// The squared displacement after which a particle with this share of the active skin calls for
// another filtering: 0.9 of the share, so that two particles each within it of where they were
// filtered come at most 0.9 of their pair's skin closer, which leaves the round-off of the
// filter's test far behind.
inline double filter_limit_sq(double half_skin_m) {
  const double limit_m = 0.9 * half_skin_m;
  return limit_m * limit_m;
}

// The particles' arrays that both half kicks read and write, without the displacement tests'
// positions (null: the second half kick runs no tests; the first sets them where they match).
inline KickDriftArrays kick_arrays(const Model& m, State& s) {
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

// Scene validation (scene_validation.cpp): the moisture law's part, which set_moisture runs
// on its own. Throws SceneError naming the field.
void validate_moisture(const SceneDef& scene);

// The pair partition (pair_partition.cpp); World::prepare_pair_pass runs them at each list
// build.

// Lists the particles that may touch a body (PairPartition::near_bodies) from the bodies'
// present heights, clearing the others' body histories; each block's range of them is the
// split's to set (split_near_list).
void list_near_bodies(const Model& m, State& s, PairPartition& p);
// Each block's range of a list of particles in ascending order (PairPartition::NearWall).
void split_near_list(PairPartition::NearWall& near, const std::vector<std::uint32_t>& block_begin);
// Splits the particles and their pairs into one block per thread, balanced by the work model
// times the measured cost rates; the neighbour list must hold every pair's history (as it
// does between steps).
void partition_pairs(const Model& m, const State& s, PairPartition& p);
// Copies block's ghost particles from the state (after its drift, and at every split).
void pack_ghosts(const Model& m, const State& s, PairPartition& p, std::size_t block);
// Each particle's share of the active skin and its displacement limit, from its speed, at a
// filtering.
void choose_active_skins(const Model& m, const State& s, PairPartition& p);
// Each step on several threads, records each block's busy time per unit of modeled work;
// every kRebalanceWindowSteps steps, when the blocks' median rates predict a step more than
// kRebalanceThreshold over the mean (rebalance_corrections), corrects the cost rates by them
// and splits again.
void rebalance_blocks(const Model& m, const State& s, PairPartition& p);

}  // namespace wetbase::sim
