#pragma once

#include <cstddef>

#include "sim_core/vec3.hpp"

namespace wetbase::sim {

// The particles' arrays that the first half kick and drift of velocity Verlet read and write,
// for particles [begin, end).
struct KickDriftArrays {
  const double* inv_mass_per_kg;
  const double* inv_inertia_per_kg_m2;
  const PaddedVec3* force_N;
  const PaddedVec3* torque_N_m;
  Vec3* velocity_m_per_s;
  Vec3* angular_velocity_rad_per_s;
  Vec3* position_m;
  // Where each particle was when the neighbour list was built and when its active pairs were
  // filtered; null when the lists do not match the particles (nothing is tested then).
  const Vec3* position_at_build_m;
  const Vec3* position_at_filter_m;
  // Each particle's squared limit on its displacement since the filtering; null where every
  // particle has the same, kick_drift's filter_limit_sq.
  const double* filter_limit_sq;
};

struct DisplacementFlags {
  bool moved;         // some particle is more than sqrt(build_limit_sq) from its build position
  bool moved_active;  // ... more than its filter limit from where it was filtered
};

// kMachine: AVX2 where the machine has it; kPortable: the scalar loop (for tests: both give the
// same bits).
enum class KickDriftPath { kMachine, kPortable };

// v += (dt/2 / m) F, omega += (dt/2 / I) T, x += dt v for each particle, with the neighbour
// list's displacement tests in the same pass. Every path does the same arithmetic in the same
// order, so the same bits.
DisplacementFlags kick_drift(const KickDriftArrays& a, std::size_t begin, std::size_t end,
                             double dt_s, double build_limit_sq, double filter_limit_sq,
                             KickDriftPath path = KickDriftPath::kMachine);

// v += (dt/2 / m) F, omega += (dt/2 / I) T for each particle of [begin, end): the second half
// kick, after the force pass (the positions are not read). Its arithmetic is kick_drift's kick.
void half_kick(const KickDriftArrays& a, std::size_t begin, std::size_t end, double dt_s,
               KickDriftPath path = KickDriftPath::kMachine);

}  // namespace wetbase::sim
