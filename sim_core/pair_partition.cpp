// The pair partition: what each neighbour-list build derives for the force pass (the per-pair
// coefficients, the particles near the container and the bodies), the split of the particles
// and their pairs among the threads' blocks with their ghosts, the active skins of the pair
// filter, and the balancer that re-splits from measured times.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <stdexcept>
#include <type_traits>
#include <variant>

// kernel_clones.hpp says whether the x86 paths (the ghosts' streamed stores) are compiled.
#include "sim_core/kernel_clones.hpp"
#include "sim_core/load_balance.hpp"
#include "sim_core/world.hpp"
#include "sim_core/world_internal.hpp"

#if WETBASE_X86_INTRINSICS
#include <immintrin.h>
#endif

namespace wetbase::sim {

namespace {

// Steps a particle at its present speed may go before its share of the skin calls for another
// filtering. In the report's drop the top of the falling column moves at about 3 m/s, 3 um a
// step, and the default share (0.0025 r_min, 8 um for class5) would refilter every other step,
// a large share of the phase; a wide range of values runs it alike
// (docs/decisions.md#filter-steps).
constexpr double kFilterSteps = 50.0;

// Each listed pair's Hertz-Mindlin coefficients, and where the moisture law has a per-pair
// contact force, that force.
void derive_pair_coefficients(const Model& m, NeighborList& nl) {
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
}

// Particles within a skin of the floor or the cylinder. The others cannot reach either before
// the next build (it comes before any particle has moved half a skin), so the force pass
// visits only these for the container; the others' container histories are cleared here, as
// that pass would clear them for a particle out of contact.
// (From where the list was built: every position before the next build lies within half a
// skin of it, so a particle judged far stays more than half a skin from both.)
void list_near_walls(const Model& m, State& s, PairPartition& p) {
  const NeighborList& nl = s.neighbors;
  const std::size_t n = m.radius_m.size();
  const ContainerDef& box = m.scene.container;
  const auto& x = nl.position_at_build_m.size() == n ? nl.position_at_build_m : s.position_m;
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
      s.floor_tangential_overlap_m[i] = Vec3{};
    if (near_cylinder)
      p.near_cylinder.particles.push_back(static_cast<std::uint32_t>(i));
    else
      s.cylinder_tangential_overlap_m[i] = Vec3{};
  }
}

// The block that owns `particle`.
std::size_t block_of(const std::vector<std::uint32_t>& block_begin, std::uint32_t particle) {
  return static_cast<std::size_t>(
      std::upper_bound(block_begin.begin(), block_begin.end(), particle) - block_begin.begin() - 1);
}

// Blocks of consecutive particles with about equal total cost.
void split_by_cost(const std::vector<double>& cost, std::size_t blocks,
                   std::vector<std::uint32_t>& block_begin) {
  const std::size_t n = cost.size();
  double total = 0.0;
  for (double c : cost)
    total += c;
  block_begin.assign(blocks + 1, static_cast<std::uint32_t>(n));
  block_begin[0] = 0;
  double done = 0.0;
  std::size_t b = 1;
  for (std::size_t i = 0; i < n && b < blocks; ++i) {
    while (b < blocks && done >= total * static_cast<double>(b) / static_cast<double>(blocks))
      block_begin[b++] = static_cast<std::uint32_t>(i);
    done += cost[i];
  }
}

// Blocks of consecutive particles with about equal work, one split for every pass. The work
// model, in units of one pair: per particle one unit (integration, gravity), a pair in full
// when within the active skin (as now) and next to nothing otherwise (the refiltering, a
// rare pass), counted for the blocks that evaluate it (a cross pair for both, found from a
// first split by pairs alone), and 0.5 per container wall within a skin. Each particle's
// work is scaled by its measured cost rate (rebalance_blocks). Sets block_begin and each
// block's modeled cost.
void split_by_work(const Model& m, const State& s, PairPartition& p, std::size_t blocks) {
  const NeighborList& nl = s.neighbors;
  const std::size_t pairs = nl.size();
  const std::size_t n = m.radius_m.size();
  std::vector<double> cost(n);
  std::vector<double> pair_cost(pairs);
  for (std::size_t k = 0; k < pairs; ++k) {
    pair_cost[k] = pair_within(nl, s.position_m, m.radius_m, k,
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
  split_by_cost(cost, blocks, p.block_begin);
  if (blocks > 1) {
    for (std::size_t i = 0; i < n; ++i)
      cost[i] = particle_cost(i);
    for (std::size_t k = 0; k < pairs; ++k) {
      const std::uint32_t i = nl.first[k], j = nl.second[k];
      cost[i] += pair_cost[k];
      if (block_of(p.block_begin, i) != block_of(p.block_begin, j))
        cost[j] += pair_cost[k];
    }
    for (std::size_t i = 0; i < n; ++i)
      cost[i] *= p.cost_rate[i];
    split_by_cost(cost, blocks, p.block_begin);
  }
  p.modeled_cost.assign(blocks, 0.0);
  for (std::size_t b = 0; b < blocks; ++b) {
    for (std::uint32_t i = p.block_begin[b]; i < p.block_begin[b + 1]; ++i)
      p.modeled_cost[b] += cost[i];
  }
}

// Each block's incoming cross pairs with their history slots and the second particle's copy of
// the history; and the ghosts, every particle of a cross pair, packed by its block for the
// other.
void list_cross_pairs_and_ghosts(const Model& m, const State& s, PairPartition& p) {
  const NeighborList& nl = s.neighbors;
  const std::size_t n = m.radius_m.size();
  const std::size_t blocks = p.block_begin.size() - 1;
  p.incoming.assign(blocks, {});
  p.cross_history_m.clear();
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
        p.incoming[block_of(p.block_begin, nl.second[k])].push_back({k, slot});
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
}

}  // namespace

void World::prepare_pair_pass() {
  derive_pair_coefficients(model_, state_.neighbors);
  PairPartition& p = internals_->partition;
  list_near_walls(model_, state_, p);
  list_near_bodies(model_, state_, p);
  partition_pairs(model_, state_, p);
}

void split_near_list(PairPartition::NearWall& near, const std::vector<std::uint32_t>& block_begin) {
  near.begin.resize(block_begin.size());
  for (std::size_t b = 0; b < block_begin.size(); ++b) {
    near.begin[b] = static_cast<std::uint32_t>(
        std::lower_bound(near.particles.begin(), near.particles.end(), block_begin[b]) -
        near.particles.begin());
  }
}

void list_near_bodies(const Model& m, State& s, PairPartition& p) {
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

void partition_pairs(const Model& m, const State& s, PairPartition& p) {
  const NeighborList& nl = s.neighbors;
  const std::size_t pairs = nl.size();
  const std::size_t n = m.radius_m.size();
  const std::size_t blocks = static_cast<std::size_t>(m.scene.threads);
  p.first_offset.assign(n + 1, 0);
  for (std::size_t k = 0; k < pairs; ++k)
    ++p.first_offset[nl.first[k] + 1];
  for (std::size_t i = 0; i < n; ++i)
    p.first_offset[i + 1] += p.first_offset[i];
  if (p.cost_rate.size() != n)
    p.cost_rate.assign(n, 1.0);
  split_by_work(m, s, p, blocks);
  // The balancer's window goes on across splits: a list build re-splits by the model, which
  // does not tell how long the blocks took (in a falling column the list is rebuilt every
  // 200 steps or so, far more often than a window).
  if (p.busy.size() != blocks)
    p.reset_balance_window(blocks);

  list_cross_pairs_and_ghosts(m, s, p);
  for (std::size_t b = 0; b < blocks; ++b)
    pack_ghosts(m, s, p, b);
  for (PairPartition::NearWall* near : {&p.near_floor, &p.near_cylinder, &p.near_bodies})
    split_near_list(*near, p.block_begin);
  p.active_pairs.resize(blocks);
  p.active_outgoing.resize(blocks);
  p.active_incoming.resize(blocks);
  p.position_at_filter_m.resize(n);
  p.filter_pending = true;
}

void choose_active_skins(const Model& m, const State& s, PairPartition& p) {
  const std::vector<Vec3>& v = s.velocity_m_per_s;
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

void pack_ghosts(const Model& m, const State& s, PairPartition& p, std::size_t block) {
  for (std::uint32_t g = p.ghost_begin[block]; g < p.ghost_begin[block + 1]; ++g) {
    const std::uint32_t i = p.ghost_particle[g];
    const PairPartition::Ghost record{s.position_m[i], s.velocity_m_per_s[i],
                                      s.angular_velocity_rad_per_s[i], m.radius_m[i]};
#if WETBASE_X86_INTRINSICS
    // Non-temporal stores: the other block's core read these lines last step, so an ordinary
    // store first asks that core for each line (and pulls it back into this one) only to
    // overwrite it (docs/decisions.md#ghost-packing). The record is
    // written as the fill reads it, ten doubles (the layout is asserted in force_pass.cpp),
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
#if WETBASE_X86_INTRINSICS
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
  PairPartition& p = internals_->partition;
  p.cost_rate = std::move(rate_per_particle);
  partition_pairs(model_, state_, p);
  p.reset_balance_window(p.busy.size());
}

void rebalance_blocks(const Model& m, const State& s, PairPartition& p) {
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
  partition_pairs(m, s, p);
  p.reset_balance_window(blocks);
}

}  // namespace wetbase::sim
