// The health check (docs/step.md, step 6): non-finite state, excessive overlap and runaway
// speed, each failure a SimulationError naming the time, the worst contact and a stable step.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "sim_core/rigid_bodies.hpp"
#include "sim_core/walls.hpp"
#include "sim_core/world.hpp"
#include "sim_core/world_internal.hpp"

namespace wetbase::sim {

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

// What the health check found in all blocks.
struct HealthFindings {
  std::uint32_t first_non_finite = kNoParticle;
  double max_speed_m_per_s = 0.0;
  std::uint32_t fastest_particle = 0;
  WorstContact worst;
};

std::string when(const State& s) {
  return "at t = " + fmt(s.time_s) + " s (step " + std::to_string(s.step) + ")";
}

// The step a failure suggests: the automatic estimate when the step is above it, else half
// the step.
std::string step_advice(const Model& m) {
  const double suggested =
      m.time_step_s > m.stable_step.time_step_s ? m.stable_step.time_step_s : 0.5 * m.time_step_s;
  return "; time step " + fmt(m.time_step_s) + " s, try " + fmt(suggested) +
         " s (automatic estimate " + fmt(m.stable_step.time_step_s) + " s, limited by " +
         m.stable_step.limiting_contact + ")";
}

// Up to eight of particle i's listed neighbours.
std::string neighbours_of(const State& s, std::size_t i) {
  std::string list;
  const NeighborList& nl = s.neighbors;
  for (std::uint32_t e = nl.incidence_offset[i];
       e < nl.incidence_offset[i + 1] && e < nl.incidence_offset[i] + 8; ++e) {
    const std::uint32_t k = nl.incidence[e] & ~NeighborList::kSecondFlag;
    list +=
        (list.empty() ? "" : ", ") + std::to_string(nl.first[k] == i ? nl.second[k] : nl.first[k]);
  }
  return list.empty() ? std::string("none") : "particles " + list;
}

// Block b's particles and the pairs whose first particle it owns.
void scan_block(const Model& m, const State& s, const PairPartition& p, std::size_t b,
                HealthScan& hs) {
  const NeighborList& nl = s.neighbors;
  const ContainerDef& box = m.scene.container;
  const std::uint32_t begin = p.block_begin[b], end = p.block_begin[b + 1];
  for (std::uint32_t k = p.first_offset[begin]; k < p.first_offset[end]; ++k) {
    const std::uint32_t i = nl.first[k], j = nl.second[k];
    const double overlap = m.radius_m[i] + m.radius_m[j] - norm(s.position_m[j] - s.position_m[i]);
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
}

// The blocks' findings in block order, pairs before surfaces, keeping the first maximum as one
// pass over everything would: the diagnosis does not depend on the thread count.
HealthFindings merge_scans(const std::vector<HealthScan>& scans) {
  HealthFindings found;
  for (const HealthScan& hs : scans) {
    found.first_non_finite = std::min(found.first_non_finite, hs.first_non_finite);
    if (hs.max_speed_m_per_s > found.max_speed_m_per_s) {
      found.max_speed_m_per_s = hs.max_speed_m_per_s;
      found.fastest_particle = hs.fastest_particle;
    }
    found.worst.merge(hs.pairs);
  }
  for (const HealthScan& hs : scans)
    found.worst.merge(hs.surfaces);
  return found;
}

// Who has the worst contact (Health::worst_contact); empty when nothing overlaps.
std::string describe(const Model& m, const WorstContact& worst) {
  switch (worst.kind) {
    case kWorstIsPair:
      return "particles " + std::to_string(worst.particle) + " and " + std::to_string(worst.other);
    case kWorstIsFloor:
      return "particle " + std::to_string(worst.particle) + " and the floor";
    case kWorstIsCylinder:
      return "particle " + std::to_string(worst.particle) + " and the cylinder wall";
    case kWorstIsBody:
      return "particle " + std::to_string(worst.particle) + " and body '" +
             m.scene.bodies[worst.other].name + "'";
    case kWorstIsNone:  // nothing overlaps
      break;
  }
  return {};
}

// Without any overlap left (the pair already flew apart), the fastest particle's closest
// neighbour stands for the contact that blew up.
std::string closest_pair(const Model& m, const State& s, std::size_t i) {
  const NeighborList& nl = s.neighbors;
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
    for (std::size_t j = 0; j < m.radius_m.size(); ++j) {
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
}

}  // namespace

void World::check_health() {
  const Model& m = model_;
  const State& s = state_;
  // The scan, in the force pass's blocks on their threads (it runs every check interval, and on
  // one thread the other waited for it; docs/decisions.md#health-check-threads), each block over
  // its particles and the pairs whose first particle it owns.
  // Every list build splits the pairs (prepare_pair_pass), so the split matches the list.
  const PairPartition& p = internals_->partition;
  std::vector<HealthScan> scans(p.block_begin.size() - 1);
  const auto scan = [&](std::size_t b) { scan_block(m, s, p, b, scans[b]); };
  internals_->team.run(scan);  // one member per block; a team of one runs it here
  const HealthFindings found = merge_scans(scans);
  if (found.first_non_finite != kNoParticle) {
    throw SimulationError(
        "non-finite state of particle " + std::to_string(found.first_non_finite) + " " + when(s) +
        " (its neighbours: " + neighbours_of(s, found.first_non_finite) + ")" + step_advice(m));
  }
  for (std::size_t b = 0; b < s.bodies.size(); ++b) {
    if (!std::isfinite(s.bodies[b].z_m) || !std::isfinite(s.bodies[b].velocity_z_m_per_s)) {
      throw SimulationError("non-finite state of body '" + m.scene.bodies[b].name + "' " + when(s) +
                            step_advice(m));
    }
  }
  Health h;
  h.max_speed_m_per_s = found.max_speed_m_per_s;
  h.fastest_particle = found.fastest_particle;
  h.max_overlap_fraction = found.worst.fraction;
  h.worst_contact = describe(m, found.worst);
  health_ = h;
  const std::string worst = h.worst_contact.empty()
                                ? closest_pair(m, s, h.fastest_particle)
                                : "worst contact " + h.worst_contact + " overlapping by " +
                                      fmt(100.0 * h.max_overlap_fraction) +
                                      " % of the smaller radius";
  if (h.max_overlap_fraction > m.scene.health.max_overlap_fraction) {
    throw SimulationError("excessive overlap " + when(s) + ": " + worst + " (limit " +
                          fmt(100.0 * m.scene.health.max_overlap_fraction) + " %)" +
                          step_advice(m));
  }
  const double speed_limit =
      std::max(m.scene.health.max_speed_m_per_s, 2.0 * m.moisture_speed_bound_m_per_s);
  if (h.max_speed_m_per_s > speed_limit) {
    throw SimulationError("kinetic energy blow-up " + when(s) + ": particle " +
                          std::to_string(h.fastest_particle) + " moves at " +
                          fmt(h.max_speed_m_per_s) + " m/s (limit " + fmt(speed_limit) + " m/s); " +
                          worst + step_advice(m));
  }
}

}  // namespace wetbase::sim
