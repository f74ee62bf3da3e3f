#pragma once

#include <cstddef>
#include <cstdint>

#include "sim_core/material.hpp"
#include "sim_core/scene.hpp"
#include "sim_core/vec3.hpp"
#include "sim_core/walls.hpp"

namespace wetbase::sim {

// A batch of particle pairs in structure-of-arrays form, for the vectorised contact kernels.
// The pair pass gathers up to kCapacity listed pairs that are within range (lane l), then
//   contact_geometry_batch  normal, overlap, contact-point levers, relative velocity, spin;
//   (the moisture law, scalar, fills moisture_force_N from the overlaps);
//   hertz_mindlin_batch     Hertz-Mindlin force with tangential history, and the torques;
// and the pair pass scatters the results in ascending pair order. Both kernels perform the
// same IEEE operations, in the same order, as the scalar path (World's pair formulas and
// hertz_mindlin_contact in contact_hertz_mindlin.hpp), with branches turned into selects, so
// batched and scalar evaluation give bit-identical forces, histories and state hashes
// (tests/sim_core/test_contact_batch.cpp).
struct alignas(64) ContactBatch {
  static constexpr std::size_t kCapacity = 64;  // 64 lanes x 48 arrays = 24 KiB, within L1

  unsigned pair[kCapacity];  // listed pair index of each lane (where the results go)
  // Each lane's particles (first, second), the ghost records that stand for them where another
  // thread owns them (kNoGhost where not), and history slot, for gather_pair_inputs_batch.
  unsigned first[kCapacity], second[kCapacity], history_slot[kCapacity];
  unsigned first_ghost[kCapacity], second_ghost[kCapacity];

  // Gathered inputs (particle i = the pair's first, j = its second).
  double delta_x[kCapacity], delta_y[kCapacity], delta_z[kCapacity];  // x_j - x_i
  double radius_first_m[kCapacity], radius_second_m[kCapacity];
  double velocity_first_x[kCapacity], velocity_first_y[kCapacity], velocity_first_z[kCapacity];
  double velocity_second_x[kCapacity], velocity_second_y[kCapacity], velocity_second_z[kCapacity];
  double spin_first_x[kCapacity], spin_first_y[kCapacity], spin_first_z[kCapacity];
  double spin_second_x[kCapacity], spin_second_y[kCapacity], spin_second_z[kCapacity];
  double normal_stiffness[kCapacity], tangential_stiffness[kCapacity];
  double normal_damping[kCapacity], tangential_damping[kCapacity];
  // Tangential history: read, and replaced by the updated history.
  double history_x[kCapacity], history_y[kCapacity], history_z[kCapacity];

  // Geometry (contact_geometry_batch).
  double normal_x[kCapacity], normal_y[kCapacity], normal_z[kCapacity];        // unit, i -> j
  double overlap_m[kCapacity];                                                 // delta_n
  double lever_first_m[kCapacity], lever_second_m[kCapacity];                  // x_c - x along n
  double velocity_x[kCapacity], velocity_y[kCapacity], velocity_z[kCapacity];  // at x_c, j - i
  double normal_spin_rad_per_s[kCapacity];
  double moisture_force_N[kCapacity];  // filled by the caller (0 when dry)

  // Results (hertz_mindlin_batch).
  double force_x[kCapacity], force_y[kCapacity], force_z[kCapacity];  // on j; i gets -force
  double torque_first_x[kCapacity], torque_first_y[kCapacity], torque_first_z[kCapacity];
  double torque_second_x[kCapacity], torque_second_y[kCapacity], torque_second_z[kCapacity];

  // Lane l's velocities and spins of both particles (pair lanes).
  void set_motion(std::size_t l, const Vec3& v_first, const Vec3& w_first, const Vec3& v_second,
                  const Vec3& w_second) {
    velocity_first_x[l] = v_first.x;
    velocity_first_y[l] = v_first.y;
    velocity_first_z[l] = v_first.z;
    velocity_second_x[l] = v_second.x;
    velocity_second_y[l] = v_second.y;
    velocity_second_z[l] = v_second.z;
    spin_first_x[l] = w_first.x;
    spin_first_y[l] = w_first.y;
    spin_first_z[l] = w_first.z;
    spin_second_x[l] = w_second.x;
    spin_second_y[l] = w_second.y;
    spin_second_z[l] = w_second.z;
  }
  // A wall lane's particle (floor_lanes_batch, cylinder_lanes_batch): its centre in delta_*
  // (a wall lane has no second particle), its radius, velocity and spin as the first's.
  void set_wall_particle(std::size_t l, const Vec3& center, double radius, const Vec3& v,
                         const Vec3& w) {
    delta_x[l] = center.x;
    delta_y[l] = center.y;
    delta_z[l] = center.z;
    radius_first_m[l] = radius;
    velocity_first_x[l] = v.x;
    velocity_first_y[l] = v.y;
    velocity_first_z[l] = v.z;
    spin_first_x[l] = w.x;
    spin_first_y[l] = w.y;
    spin_first_z[l] = w.z;
  }
  // Lane l's geometry for a contact with a rigid surface (wall and body lanes): what
  // contact_geometry_batch computes for a pair, with no second particle (lever_second_m 0) and
  // no moisture force.
  void set_surface_geometry(std::size_t l, const SurfaceContact& sc, const SurfaceMotion& motion) {
    normal_x[l] = sc.normal.x;
    normal_y[l] = sc.normal.y;
    normal_z[l] = sc.normal.z;
    overlap_m[l] = sc.overlap_m;
    lever_first_m[l] = motion.lever_length_m;
    lever_second_m[l] = 0.0;
    velocity_x[l] = motion.velocity_m_per_s.x;
    velocity_y[l] = motion.velocity_m_per_s.y;
    velocity_z[l] = motion.velocity_m_per_s.z;
    normal_spin_rad_per_s[l] = motion.normal_spin_rad_per_s;
    moisture_force_N[l] = 0.0;
  }
  // Lane l's contact coefficients and stored tangential history (every lane).
  void set_law_inputs(std::size_t l, const PairCoefficients& c, const Vec3& history) {
    normal_stiffness[l] = c.normal_stiffness;
    tangential_stiffness[l] = c.tangential_stiffness;
    normal_damping[l] = c.normal_damping;
    tangential_damping[l] = c.tangential_damping;
    history_x[l] = history.x;
    history_y[l] = history.y;
    history_z[l] = history.z;
  }
};

inline constexpr unsigned kNoGhost = ~0u;

// What gather_pair_inputs_batch reads: the particles' arrays; the ghost records, ten doubles
// each (position, velocity, spin, radius), copies of particles that another thread owns; the
// pairs' coefficients and the history slots.
struct PairSources {
  const Vec3* position_m = nullptr;
  const Vec3* velocity_m_per_s = nullptr;
  const Vec3* angular_velocity_rad_per_s = nullptr;
  const double* radius_m = nullptr;
  const double* ghost_records = nullptr;  // null: no lane names a ghost (none is looked for)
  const PairCoefficients* coefficients = nullptr;
  const Vec3* tangential_history_m = nullptr;
};
inline constexpr std::size_t kGhostRecordDoubles = 10;

// How the lanes are filled: the machine's choice (below), the portable copy, one kind of
// hardware gather, or AVX2 loads of each lane's vectors transposed in registers (the others
// only where pair_gather_supported says so; for tests and benchmarks).
enum class PairGather { kMachine, kPortable, kAvx2, kAvx512, kAvx2Transposed };
bool pair_gather_supported(PairGather path);
// Which fill kMachine runs here: "avx512", "avx2", "avx2-transposed" (chosen on AMD, whose
// hardware gathers are slower) or "portable" (the copy, where neither instruction set exists).
const char* pair_gather_path();

// Fills the gathered inputs of lanes [0, count) (delta, radii, velocities, spins, coefficients
// and history) by each lane's first, second (or their ghosts), pair and history_slot index:
// the same values as a lane-by-lane copy (data only moves; delta is the same subtraction),
// loaded with AVX-512 or AVX2 gathers on Intel machines that have them, with AVX2 loads and
// in-register transposes on AMD machines (chosen once at run time), else by the portable copy.
void gather_pair_inputs_batch(ContactBatch& batch, std::size_t count, const PairSources& from,
                              PairGather path = PairGather::kMachine);
// The same for delta and the radii alone (what contact_normal_batch reads): the moist pass's
// lanes whose spheres are surely apart need no more.
void gather_pair_positions_batch(ContactBatch& batch, std::size_t count, const PairSources& from,
                                 PairGather path = PairGather::kMachine);

// Lanes [0, count). Compiled for several instruction sets (SSE2, AVX2, AVX-512), chosen at run
// time; none contracts into fused multiply-add, so every version rounds as the scalar path.
void contact_geometry_batch(ContactBatch& batch, std::size_t count);
// The normal and the overlap alone, by the same operations as contact_geometry_batch (so the
// same values): a gap lane's force is the moisture force along the normal.
void contact_normal_batch(ContactBatch& batch, std::size_t count);
// Wall lanes [begin, end): each lane's particle (the first) against the container's floor or
// cylinder, at rest. The caller sets the particle (ContactBatch::set_wall_particle); these set the
// normal, overlap, levers (lever_second_m 0), relative velocity at the contact, normal spin and a
// zero moisture force, as floor_contact / cylinder_contact and surface_motion give them for one
// lane (walls.hpp). A lane out of contact (overlap <= 0) goes through hertz_mindlin_batch like any
// other: a zero torque, a zero force and its history cleared. Vectorised like the kernels.
void floor_lanes_batch(ContactBatch& batch, std::size_t begin, std::size_t end,
                       const ContainerDef& box);
void cylinder_lanes_batch(ContactBatch& batch, std::size_t begin, std::size_t end,
                          const ContainerDef& box);

// How hertz_mindlin_batch evaluates the Coulomb slip and cap; every path gives the same bits.
// kStickingFirst: every lane without the slip reset's division and the cap's square root and
// division, then again in full only the lanes within 1 % of the Coulomb limit (where few
// lanes slip: a settled bed); kExact: every lane in full (where many slip: moist beds, the
// loading); kAdaptive: each batch as the previous batch of the thread would have been best.
enum class CoulombPath { kAdaptive, kStickingFirst, kExact };

// rotate_history false: the stored overlap is summed as it is (DEMP-3D), see
// hertz_mindlin_contact.
void hertz_mindlin_batch(ContactBatch& batch, std::size_t count, double friction, double dt_s,
                         bool rotate_history = true, CoulombPath path = CoulombPath::kAdaptive);

// One pair's results added to both particles' sums, in the order each sum keeps: the first's
// force and torque, then the second's.
inline void add_pair_to_sums(PaddedVec3* force_N, PaddedVec3* torque_N_m, std::uint32_t first,
                             std::uint32_t second, const Vec3& on_second, const Vec3& torque_first,
                             const Vec3& torque_second) {
  force_N[first] -= on_second;
  torque_N_m[first] += torque_first;
  force_N[second] += on_second;
  torque_N_m[second] += torque_second;
}

// The results of lanes [0, count) of a block's own pairs, added lane by lane to both particles'
// sums (force_N[first] -= force, torque_N_m[first] += torque_first, force_N[second] += force,
// torque_N_m[second] += torque_second) after each lane's history is stored in
// history[history_slot]: the pair pass's emit, in lane order. Where the machine has AVX-512,
// eight lanes' results are loaded whole and transposed in registers, instead of each lane's
// nine results read one by one; the same additions in the same order, so the same bits.
void add_pair_results_batch(const ContactBatch& batch, std::size_t count, PaddedVec3* force_N,
                            PaddedVec3* torque_N_m, Vec3* history);

}  // namespace wetbase::sim
