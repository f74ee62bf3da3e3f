#pragma once

#include <cstdint>
#include <vector>

#include "sim_core/material.hpp"
#include "sim_core/thread_team.hpp"
#include "sim_core/vec3.hpp"

namespace wetbase::sim {

// Verlet list of particle pairs (i < j), sorted by (i, j), with the per-pair contact history and
// the per-step pair forces. Built from a cell grid; a pair is listed while its surface gap is
// below range + skin, and the list is rebuilt once any particle has moved half the skin.
//
// Forces are accumulated without atomics and independently of the thread count: every particle
// sums gravity, then its pairs in ascending pair order, then its walls and bodies (see
// force_pass.cpp). Hence the same scene gives bit-identical results on any number
// of threads.
struct NeighborList {
  // Pair arrays, one entry per listed pair (shape: pair count).
  std::vector<std::uint32_t> first;
  std::vector<std::uint32_t> second;
  std::vector<Vec3> tangential_overlap_m;  // contact history; survives rebuilds for kept pairs
  // Hertz-Mindlin coefficients of each pair, evaluated once per build by the World (they
  // depend only on the pair's radii, masses and materials): the step then spends no square
  // root or division on them.
  std::vector<PairCoefficients> coefficients;
  // The moisture law's force on each pair while it touches, where that costs a table lookup
  // (liquid bridges; see moisture.hpp): also once per build, by the World. Empty otherwise.
  std::vector<double> moisture_contact_force_N;
  // For particle p: pair entries incidence[incidence_offset[p] .. incidence_offset[p + 1]),
  // each a pair index with kSecondFlag set when p is the pair's second particle.
  static constexpr std::uint32_t kSecondFlag = 0x80000000u;
  std::vector<std::uint32_t> incidence_offset;
  std::vector<std::uint32_t> incidence;

  std::vector<Vec3> position_at_build_m;  // shape: particle count
  double listed_gap_m = 0.0;              // range + skin used for the last build
  std::uint64_t build_count = 0;

  std::size_t size() const { return first.size(); }
};

// Rebuilds `list` for the given particles, listing pairs whose surface gap is below
// `listed_gap_m`, and carries the tangential history of every pair that stays listed. The
// search runs on `team`'s threads; the list is the same on any number.
void build_neighbor_list(const std::vector<Vec3>& position_m, const std::vector<double>& radius_m,
                         double listed_gap_m, NeighborList& list, ThreadTeam& team);

}  // namespace wetbase::sim
