// The force pass (docs/step.md, step 4): per block, gravity, the particles' pairs, their walls
// and bodies, and the fused second half kick, on the world's thread team; then the bodies'
// forces, summed in a fixed order. Instantiated per moisture law, so that a dry scene runs no
// moisture code.

#include <cstddef>
#include <type_traits>
#include <variant>

#include "sim_core/contact_batch.hpp"
#include "sim_core/integrate.hpp"
#include "sim_core/rigid_bodies.hpp"
#include "sim_core/walls.hpp"
#include "sim_core/world.hpp"
#include "sim_core/world_internal.hpp"

namespace wetbase::sim {

namespace {

static_assert(sizeof(PairPartition::Ghost) == kGhostRecordDoubles * sizeof(double) &&
                  offsetof(PairPartition::Ghost, velocity_m_per_s) == 3 * sizeof(double) &&
                  offsetof(PairPartition::Ghost, angular_velocity_rad_per_s) ==
                      6 * sizeof(double) &&
                  offsetof(PairPartition::Ghost, radius_m) == 9 * sizeof(double),
              "gather_pair_inputs_batch reads a ghost as ten doubles");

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

// The parts of the pass below were the lambdas of one function; their definitions outside the
// classes are `inline`, as a lambda's call operator is, so that GCC's inliner treats them
// alike: without it the dry pass kept its flush out of line, its lane counts in memory, and
// the dense bed's step was 2-3 % slower.

// What every part of one force pass reads: the model, the state it writes, the split, and the
// pair law's constants.
template <class Moisture>
struct ForcePass {
  ForcePass(const Moisture& moisture, const Model& model, State& state, WorldInternals& internals)
      : law(moisture),
        m(model),
        s(state),
        nl(state.neighbors),
        part(internals.partition),
        in(internals),
        dt(model.time_step_s),
        mu(model.scene.particle_friction),
        rotate_history(model.scene.tangential_history == TangentialHistory::kRotated),
        x(state.position_m),
        v(state.velocity_m_per_s),
        w(state.angular_velocity_rad_per_s),
        range(Moisture::kActive ? model.moisture_range_m : 0.0) {}

  void run(bool second_half_kick);
  void filter_pairs(std::size_t b);
  void pair_forces(std::size_t b, bool filter);
  void surface_forces_and_kick(std::size_t b, bool second_half_kick);
  void sum_body_forces();
  // The pairs of `pairs` in order through PairBatches, slot_of(entry) giving (pair, history
  // slot); first_ghost(i) and second_ghost(j) the ghost standing for each particle.
  template <bool kGhosts, class Pairs, class Slot, class FirstGhost, class SecondGhost, class Emit>
  void evaluate_pairs(const Pairs& pairs, const Slot& slot_of, Vec3* history, ContactBatch& batch,
                      ContactBatch& gap_batch, const FirstGhost& first_ghost,
                      const SecondGhost& second_ghost, const Emit& emit);

  const Moisture& law;
  const Model& m;
  State& s;
  NeighborList& nl;
  PairPartition& part;
  WorldInternals& in;
  const double dt;
  const double mu;
  const bool rotate_history;
  const std::vector<Vec3>& x;
  const std::vector<Vec3>& v;
  const std::vector<Vec3>& w;
  const double range;
};

// Pairs in batches of the vectorised kernel: add(k, slot, ...) lists pair k, in order, with the
// index of its tangential history in `history`. A pair out of range gets its history cleared;
// every other pair's contribution goes, in the same order, to emit(i, j, force on second, torque
// on first, torque on second). Ghosts gi and gj stand for particles of another block (kNoGhost
// for the block's own); kGhosts false (a block's own pairs) compiles the pass without them. The
// lanes keep the pair's indices, and the flush fills them with gathers (gather_pair_inputs_batch).
template <class Moisture, bool kGhosts, class Emit>
class PairBatches {
 public:
  // `from` names the arrays the gathers read; it lies outside this object, whose address then
  // does not escape into the kernels' calls, so that the lane counts stay in registers.
  PairBatches(const ForcePass<Moisture>& pass, const PairSources& from, ContactBatch& batch,
              ContactBatch& gap_batch, Vec3* history, const Emit& emit)
      : pass_(pass),
        nl_(pass.nl),
        from_(from),
        ghost_(pass.part.ghost.data()),
        batch_(batch),
        gap_batch_(gap_batch),
        history_(history),
        emit_(emit) {}

  // Lists pair k of particles i and j (ghosts gi and gj), flushing a full batch.
  void add(std::uint32_t k, std::uint32_t slot, std::uint32_t i, std::uint32_t j, std::uint32_t gi,
           std::uint32_t gj);
  void flush();

 private:
  // Moist laws with a cached contact force: a pair whose spheres are surely apart (beyond
  // their radii's sum by a relative margin far above the rounding of the distance) gets the
  // contact law's outcome for a gap, the moisture force along the normal with no torque and
  // its history cleared; its positions and radii suffice. Those lanes (most of the moist
  // ones: the bridges reach about a millimetre) go to gap_batch, the others to batch, where
  // the law decides; the flush emits both in lane order, the order of the sums.
  static constexpr bool kSplitGaps = CachesContactForce<Moisture>;
  static constexpr double kApartMargin = 1.0 + 1e-9;

  // Parts of flush, inlined into it: GCC would otherwise keep them out of line, and keep the
  // flush itself out of line where the whole used to be inlined.
  [[gnu::always_inline]] void contact_moisture_forces();
  [[gnu::always_inline]] void evaluate_gap_lanes_and_emit();
  [[gnu::always_inline]] void emit_lane(const ContactBatch& b, std::size_t r) {
    history_[b.history_slot[r]] = {b.history_x[r], b.history_y[r], b.history_z[r]};
    emit_(b.first[r], b.second[r], Vec3{b.force_x[r], b.force_y[r], b.force_z[r]},
          Vec3{b.torque_first_x[r], b.torque_first_y[r], b.torque_first_z[r]},
          Vec3{b.torque_second_x[r], b.torque_second_y[r], b.torque_second_z[r]});
  }

  const ForcePass<Moisture>& pass_;
  const NeighborList& nl_;
  const PairSources& from_;
  const PairPartition::Ghost* ghost_;
  ContactBatch& batch_;
  ContactBatch& gap_batch_;
  Vec3* history_;
  const Emit& emit_;
  // Lanes in range so far: contact_lanes_ + gap_lanes_ (gap_lanes_ stays 0 without the split).
  std::size_t contact_lanes_ = 0, gap_lanes_ = 0;
  bool lane_in_contact_batch_[ContactBatch::kCapacity];
};

template <class Moisture, bool kGhosts, class Emit>
inline void PairBatches<Moisture, kGhosts, Emit>::add(std::uint32_t k, std::uint32_t slot,
                                                      std::uint32_t i, std::uint32_t j,
                                                      std::uint32_t gi, std::uint32_t gj) {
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
  add_lane(batch_, contact_lanes_);
  // The fill waited most on these two lines (the listed pairs' arrays, visited sparsely):
  // asked for as the lane is listed, their misses overlap the rest of the batch's listing.
  __builtin_prefetch(&nl_.coefficients[k]);
  __builtin_prefetch(&history_[slot]);
  if constexpr (kGhosts) {
    // A ghost record was written by the other block's core after its drift: its lines
    // come from that core's cache, the slowest of the fill's reads.
    const std::uint32_t g = gi != kNoGhost ? gi : gj;
    __builtin_prefetch(reinterpret_cast<const char*>(ghost_ + g));
    __builtin_prefetch(reinterpret_cast<const char*>(ghost_ + g) + 64);
  }
  if constexpr (!Moisture::kActive) {
    // Dry: every listed pair is a lane, with no test here. The kernel's outcome for a lane
    // out of contact (a zero force and torque, its history cleared) is what skipping it
    // would give, and coincident centres have no normal and count as apart
    // (contact_geometry_batch). A test here loads both positions before the gathers do,
    // and its branch mispredicts as often as a listed pair is not touching.
    if (++contact_lanes_ == ContactBatch::kCapacity)
      flush();
    return;
  }
  const std::vector<double>& radius_m = pass_.m.radius_m;
  const double ri = gi == kNoGhost ? radius_m[i] : ghost_[gi].radius_m;
  const double rj = gj == kNoGhost ? radius_m[j] : ghost_[gj].radius_m;
  const Vec3& xi = gi == kNoGhost ? pass_.x[i] : ghost_[gi].position_m;
  const Vec3& xj = gj == kNoGhost ? pass_.x[j] : ghost_[gj].position_m;
  const double dist_sq = norm_sq(xj - xi);
  const double reach = ri + rj + pass_.range;
  const bool in_range = dist_sq < reach * reach && dist_sq != 0.0;
  // The flush reads the history of the lanes in range, and they get it back from the
  // kernel; a pair out of range (rare after the active-pair filter) has it cleared.
  if (!in_range)
    history_[slot] = Vec3{};
  if constexpr (kSplitGaps) {
    const double apart = (ri + rj) * kApartMargin;
    const bool contact = dist_sq < apart * apart;
    add_lane(gap_batch_, gap_lanes_);
    lane_in_contact_batch_[contact_lanes_ + gap_lanes_] = contact;
    // Counted in integers: GCC turns `in_range && contact ? 1 : 0` into a branch, which
    // mispredicts as often as a pair touches or not.
    const std::size_t in = in_range ? 1 : 0, touch = contact ? 1 : 0;
    contact_lanes_ += in & touch;
    gap_lanes_ += in & (touch ^ 1);
  } else {
    contact_lanes_ += in_range ? 1 : 0;
  }
  if (contact_lanes_ + gap_lanes_ == ContactBatch::kCapacity)
    flush();
}

template <class Moisture, bool kGhosts, class Emit>
inline void PairBatches<Moisture, kGhosts, Emit>::flush() {
  ContactBatch& batch = batch_;
  gather_pair_inputs_batch(batch, contact_lanes_, from_);
  contact_geometry_batch(batch, contact_lanes_);
  contact_moisture_forces();
  hertz_mindlin_batch(batch, contact_lanes_, pass_.mu, pass_.dt, pass_.rotate_history);
  if constexpr (kSplitGaps) {
    evaluate_gap_lanes_and_emit();
  } else if constexpr (std::is_same_v<Emit, BothSums>) {
    add_pair_results_batch(batch, contact_lanes_, emit_.force_N, emit_.torque_N_m, history_);
  } else {
    for (std::size_t l = 0; l < contact_lanes_; ++l)
      emit_lane(batch, l);
  }
  contact_lanes_ = gap_lanes_ = 0;
}

// The moisture force of each lane of the contact batch, between its geometry and its law.
template <class Moisture, bool kGhosts, class Emit>
inline void PairBatches<Moisture, kGhosts, Emit>::contact_moisture_forces() {
  ContactBatch& batch = batch_;
  const Moisture& law = pass_.law;
  if constexpr (CachesContactForce<Moisture>) {
    // Touching lanes take their pair's cached force (the value force_N would return); the
    // others are listed without a branch, since touching or not is unpredictable, and
    // evaluated after in one vectorised call.
    const double* contact_force = nl_.moisture_contact_force_N.data();
    static_assert(ContactBatch::kCapacity <= 256, "lane numbers are stored in a byte");
    std::uint8_t gap_lane[ContactBatch::kCapacity];
    double gap_overlap_m[ContactBatch::kCapacity], gap_radius_first_m[ContactBatch::kCapacity];
    double gap_radius_second_m[ContactBatch::kCapacity], gap_force_N[ContactBatch::kCapacity];
    std::size_t gaps = 0;
    for (std::size_t l = 0; l < contact_lanes_; ++l) {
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
    for (std::size_t l = 0; l < contact_lanes_; ++l) {
      batch.moisture_force_N[l] =
          Moisture::kActive
              ? law.force_N(batch.overlap_m[l], batch.radius_first_m[l], batch.radius_second_m[l])
              : 0.0;
    }
  }
}

// The gap batch's lanes (kSplitGaps), then both batches' lanes emitted in lane order.
template <class Moisture, bool kGhosts, class Emit>
inline void PairBatches<Moisture, kGhosts, Emit>::evaluate_gap_lanes_and_emit() {
  ContactBatch& g = gap_batch_;
  gather_pair_positions_batch(g, gap_lanes_, from_);
  contact_normal_batch(g, gap_lanes_);
  pass_.law.gap_forces_N(g.overlap_m, g.radius_first_m, g.radius_second_m, g.moisture_force_N,
                         gap_lanes_);
  // hertz_mindlin_batch's outcome for a gap lane. Its torques and history are zero: the
  // gap batch's arrays for them are zero from its construction, and nothing writes them.
  for (std::size_t l = 0; l < gap_lanes_; ++l) {
    g.force_x[l] = -g.moisture_force_N[l] * g.normal_x[l];
    g.force_y[l] = -g.moisture_force_N[l] * g.normal_y[l];
    g.force_z[l] = -g.moisture_force_N[l] * g.normal_z[l];
  }
  // Indexed by the lane's kind rather than chosen by a branch, which would mispredict:
  // touching or not is unpredictable (docs/decisions.md#branchless-lanes).
  const ContactBatch* const from_batch[2] = {&g, &batch_};
  std::size_t next[2] = {0, 0};
  for (std::size_t l = 0; l < contact_lanes_ + gap_lanes_; ++l) {
    const std::size_t kind = lane_in_contact_batch_[l] ? 1 : 0;
    emit_lane(*from_batch[kind], next[kind]++);
  }
}

template <class Moisture>
template <bool kGhosts, class Pairs, class Slot, class FirstGhost, class SecondGhost, class Emit>
inline void ForcePass<Moisture>::evaluate_pairs(const Pairs& pairs, const Slot& slot_of,
                                                Vec3* history, ContactBatch& batch,
                                                ContactBatch& gap_batch,
                                                const FirstGhost& first_ghost,
                                                const SecondGhost& second_ghost, const Emit& emit) {
  const PairSources from{x.data(),
                         v.data(),
                         w.data(),
                         m.radius_m.data(),
                         kGhosts ? reinterpret_cast<const double*>(part.ghost.data()) : nullptr,
                         nl.coefficients.data(),
                         history};
  PairBatches<Moisture, kGhosts, Emit> batches(*this, from, batch, gap_batch, history, emit);
  for (const auto& entry : pairs) {
    const auto [k, slot] = slot_of(entry);
    const std::uint32_t i = nl.first[k];
    const std::uint32_t j = nl.second[k];
    batches.add(k, slot, i, j, first_ghost(i), second_ghost(j));
  }
  batches.flush();
}

// Block b's pairs within the active skin of their range; a pair left out is out of range, so
// its history is cleared as the force pass would clear it.
template <class Moisture>
inline void ForcePass<Moisture>::filter_pairs(std::size_t b) {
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
}

// Phase 1 of block b: gravity; its incoming cross pairs (the second particle's share); its own
// pairs (both shares) and outgoing cross pairs (the first's share), in pair order.
template <class Moisture>
inline void ForcePass<Moisture>::pair_forces(std::size_t b, bool filter) {
  const std::uint32_t block_end = part.block_begin[b + 1];
  if (filter)
    filter_pairs(b);
  const Vec3 g = m.scene.gravity_m_per_s2;
  for (std::uint32_t i = part.block_begin[b]; i < block_end; ++i) {
    s.force_N[i] = m.mass_kg[i] * g;
    s.torque_N_m[i] = Vec3{};
  }
  ContactBatch& batch = in.scratch[b].batch;
  ContactBatch& gap_batch = in.scratch[b].gap_batch;
  const auto own = [](std::uint32_t) { return kNoGhost; };
  const std::uint32_t* ghost_of_particle = part.ghost_of_particle.data();
  const auto ghost_of = [ghost_of_particle](std::uint32_t p) { return ghost_of_particle[p]; };
  // Incoming cross pairs, for their second particle: the first is a ghost, the history the
  // second's copy in the pair's slot.
  evaluate_pairs<true>(
      part.active_incoming[b], [](const std::pair<std::uint32_t, std::uint32_t>& e) { return e; },
      part.cross_history_m.data(), batch, gap_batch, ghost_of, own,
      [&](std::uint32_t, std::uint32_t j, const Vec3& on_second, const Vec3&,
          const Vec3& torque_second) {
        s.force_N[j] += on_second;
        s.torque_N_m[j] += torque_second;
      });
  // The block's own pairs, added to both particles, by the visit and fill compiled without
  // ghosts (none of these lanes names one); then its outgoing cross pairs, added to the first
  // only (the second is a ghost). Each particle's sum keeps ascending pair order: its pairs as
  // second particle (incoming, then own) precede its pairs as first, and its own pairs as
  // first precede its outgoing ones (the list is sorted by second within first).
  const auto in_list = [](std::uint32_t k) {
    return std::pair<std::uint32_t, std::uint32_t>{k, k};
  };
  evaluate_pairs<false>(part.active_pairs[b], in_list, nl.tangential_overlap_m.data(), batch,
                        gap_batch, own, own, BothSums{s.force_N.data(), s.torque_N_m.data()});
  if (!part.active_outgoing[b].empty()) {
    evaluate_pairs<true>(part.active_outgoing[b], in_list, nl.tangential_overlap_m.data(), batch,
                         gap_batch, own, ghost_of,
                         [&](std::uint32_t i, std::uint32_t, const Vec3& on_second,
                             const Vec3& torque_first, const Vec3&) {
                           s.force_N[i] -= on_second;
                           s.torque_N_m[i] += torque_first;
                         });
  }
}

// Container and body contacts of one block, added after the particles' pairs (floor, cylinder,
// then bodies, for each particle), in batches of the same kernel; the history slots belong to
// the particle. The floor's and the cylinder's are those of the particles near each
// (PairPartition::near_floor, near_cylinder), the bodies' those of the particles that may reach
// one (near_bodies).
class SurfaceBatches {
 public:
  SurfaceBatches(const Model& m, State& s, const PairPartition& part, std::size_t block,
                 ContactBatch& batch, std::vector<std::vector<double>>& body_terms)
      : m_(m),
        s_(s),
        part_(part),
        block_(block),
        batch_(batch),
        body_terms_(body_terms),
        dt_(m.time_step_s),
        mu_wall_(m.scene.wall_friction),
        rotate_history_(m.scene.tangential_history == TangentialHistory::kRotated) {
    for (std::vector<double>& terms : body_terms_)
      terms.clear();
  }

  // Each wall's listed particles are lanes, touching or not (95 % of those near the floor
  // touch it, 83 % of those near the cylinder), with no branch: a loop copies each one's
  // centre, motion, coefficients and history into the batch, and the wall's geometry runs
  // vectorised over its lanes (floor_lanes_batch, cylinder_lanes_batch). All floor lanes
  // precede all cylinder lanes, so a particle's sum still runs pairs, floor, cylinder, bodies.
  template <class WallGeometry>
  void add_near_wall(const PairPartition::NearWall& near, std::vector<Vec3>& histories,
                     const WallGeometry& wall_geometry);
  void add_body_contacts();
  void flush();

 private:
  // The particles near a wall lie scattered through the arrays, and their wall coefficients
  // and histories were where this pass waited most (perf): their lines are asked for this
  // many particles ahead.
  static constexpr std::uint32_t kNearAhead = 8;
  static constexpr std::size_t kContainer = ~std::size_t{0};

  void add_body_lane(std::uint32_t i, const SurfaceContact& sc, const PairCoefficients& c,
                     const Vec3& surface_velocity, Vec3& history, std::size_t body);

  const Model& m_;
  State& s_;
  const PairPartition& part_;
  const std::size_t block_;
  ContactBatch& batch_;
  std::vector<std::vector<double>>& body_terms_;
  const double dt_;
  const double mu_wall_;
  const bool rotate_history_;
  Vec3* history_of_[ContactBatch::kCapacity];
  std::size_t body_of_[ContactBatch::kCapacity];
  std::size_t lanes_ = 0;
};

inline void SurfaceBatches::flush() {
  ContactBatch& batch = batch_;
  hertz_mindlin_batch(batch, lanes_, mu_wall_, dt_, rotate_history_);
  for (std::size_t l = 0; l < lanes_; ++l) {
    const std::uint32_t i = batch.pair[l];
    const Vec3 on_surface{batch.force_x[l], batch.force_y[l], batch.force_z[l]};
    s_.force_N[i] -= on_surface;
    s_.torque_N_m[i] +=
        Vec3{batch.torque_first_x[l], batch.torque_first_y[l], batch.torque_first_z[l]};
    *history_of_[l] = {batch.history_x[l], batch.history_y[l], batch.history_z[l]};
    if (body_of_[l] != kContainer)
      body_terms_[body_of_[l]].push_back(on_surface.z);
  }
  lanes_ = 0;
}

template <class WallGeometry>
inline void SurfaceBatches::add_near_wall(const PairPartition::NearWall& near,
                                          std::vector<Vec3>& histories,
                                          const WallGeometry& wall_geometry) {
  const std::vector<Vec3>& x = s_.position_m;
  std::size_t first_lane = lanes_;  // this wall's lanes of the batch: [first_lane, lanes_)
  const std::uint32_t end = near.begin[block_ + 1];
  for (std::uint32_t k = near.begin[block_]; k < end; ++k) {
    const std::uint32_t i = near.particles[k];
    if (k + kNearAhead < end) {
      const std::uint32_t ahead = near.particles[k + kNearAhead];
      __builtin_prefetch(&x[ahead]);
      __builtin_prefetch(&m_.wall_coefficients[ahead]);
      __builtin_prefetch(&histories[ahead]);
    }
    const std::size_t l = lanes_;
    batch_.pair[l] = i;
    batch_.set_wall_particle(l, x[i], m_.radius_m[i], s_.velocity_m_per_s[i],
                             s_.angular_velocity_rad_per_s[i]);
    batch_.set_law_inputs(l, m_.wall_coefficients[i], histories[i]);
    history_of_[l] = &histories[i];
    body_of_[l] = kContainer;
    if (++lanes_ == ContactBatch::kCapacity) {
      wall_geometry(first_lane, lanes_);
      flush();
      first_lane = 0;
    }
  }
  wall_geometry(first_lane, lanes_);
}

// Contact of particle i with body `body`, whose surface moves at surface_velocity (the walls'
// lanes are set by add_near_wall).
inline void SurfaceBatches::add_body_lane(std::uint32_t i, const SurfaceContact& sc,
                                          const PairCoefficients& c, const Vec3& surface_velocity,
                                          Vec3& history, std::size_t body) {
  if (sc.overlap_m <= 0.0) {
    history = Vec3{};
    return;
  }
  batch_.pair[lanes_] = i;
  batch_.set_surface_geometry(lanes_, sc,
                              surface_motion(sc, m_.radius_m[i], s_.velocity_m_per_s[i],
                                             s_.angular_velocity_rad_per_s[i], surface_velocity));
  batch_.set_law_inputs(lanes_, c, history);
  history_of_[lanes_] = &history;
  body_of_[lanes_] = body;
  if (++lanes_ == ContactBatch::kCapacity)
    flush();
}

inline void SurfaceBatches::add_body_contacts() {
  const std::vector<Vec3>& x = s_.position_m;
  const std::size_t body_count = m_.scene.bodies.size();
  const std::uint32_t near_end = part_.near_bodies.begin[block_ + 1];
  for (std::uint32_t k = part_.near_bodies.begin[block_]; k < near_end; ++k) {
    const std::uint32_t i = part_.near_bodies.particles[k];
    const double r = m_.radius_m[i];
    for (std::size_t b = 0; b < body_count; ++b) {
      const BodyDef& def = m_.scene.bodies[b];
      const BodyState& bs = s_.bodies[b];
      // Most listed particles lie below the body (the listing is for the lowest): no call
      // (body_contact's own first test, inline).
      const SurfaceContact sc = below_body(bs.z_m, x[i], r, 0.0)
                                    ? SurfaceContact{}
                                    : body_contact(def, bs.z_m, x[i], r, 0.0);
      const PairCoefficients c =
          sc.overlap_m > 0.0
              ? pair_coefficients(m_.pair(m_.material[i], def.material), r, m_.mass_kg[i],
                                  sc.surface_radius_m, kInfinite, m_.scene.damping_alpha)
              : PairCoefficients{};
      add_body_lane(i, sc, c, {0.0, 0.0, bs.velocity_z_m_per_s}, s_.body_tangential_overlap_m[b][i],
                    b);
    }
  }
}

// Phase 2 of block b, right after its phase 1: its particles' walls and bodies, then their
// second half kick.
template <class Moisture>
inline void ForcePass<Moisture>::surface_forces_and_kick(std::size_t b, bool second_half_kick) {
  const ContainerDef& box = m.scene.container;
  ContactBatch& batch = in.scratch[b].batch;
  SurfaceBatches surfaces(m, s, part, b, batch, in.body_force_terms_N[b]);
  if (box.has_floor) {
    surfaces.add_near_wall(
        part.near_floor, s.floor_tangential_overlap_m,
        [&](std::size_t begin, std::size_t end) { floor_lanes_batch(batch, begin, end, box); });
  }
  if (box.has_cylinder) {
    surfaces.add_near_wall(
        part.near_cylinder, s.cylinder_tangential_overlap_m,
        [&](std::size_t begin, std::size_t end) { cylinder_lanes_batch(batch, begin, end, box); });
  }
  surfaces.add_body_contacts();
  surfaces.flush();
  if (second_half_kick)
    half_kick(kick_arrays(m, s), part.block_begin[b], part.block_begin[b + 1], dt);
}

// Body forces: fixed-order sums, so independent of the thread count.
template <class Moisture>
inline void ForcePass<Moisture>::sum_body_forces() {
  const std::size_t blocks = part.incoming.size();
  for (std::size_t b = 0; b < m.scene.bodies.size(); ++b) {
    double total = 0.0;
    for (std::size_t block = 0; block < blocks; ++block) {
      for (double f : in.body_force_terms_N[block][b])
        total += f;
    }
    s.bodies[b].contact_force_z_N = total;
    s.bodies[b].load_N = body_load_N(m.scene.bodies[b], s.time_s);
  }
}

// Every particle's sum runs gravity, pairs in ascending pair order, surfaces, whatever the
// number of blocks: one thread and many give bit-identical results.
template <class Moisture>
inline void ForcePass<Moisture>::run(bool second_half_kick) {
  const std::size_t body_count = m.scene.bodies.size();
  const std::size_t blocks = part.incoming.size();
  if (in.scratch.size() < blocks)
    in.scratch.resize(blocks);
  if (in.body_force_terms_N.size() < blocks)
    in.body_force_terms_N.resize(blocks);
  for (std::size_t b = 0; b < blocks; ++b)
    in.body_force_terms_N[b].resize(body_count);
  for (const BodyState& bs : s.bodies) {
    if (bs.z_m < part.near_bodies_z_m - 0.5 * m.skin_m) {
      list_near_bodies(m, s, part);
      split_near_list(part.near_bodies, part.block_begin);
      break;
    }
  }
  const bool filter = part.filter_pending;
  part.filters += filter ? 1 : 0;
  if (filter)
    choose_active_skins(m, s, part);
  if (blocks == 1) {
    pair_forces(0, filter);
    surface_forces_and_kick(0, second_half_kick);
  } else {
    // The ghosts hold the state as it is now: each block packed its own after its drift (step)
    // or the split did (partition_pairs). Each block reads only its own particles and them.
    in.team.run([&](std::size_t b) {
      const double start_s = seconds_now();
      pair_forces(b, filter);
      surface_forces_and_kick(b, second_half_kick);
      part.busy[b].seconds += seconds_now() - start_s;
    });
  }
  part.filter_pending = false;
  sum_body_forces();
}

}  // namespace

void World::compute_forces(bool second_half_kick) {
  std::visit(
      [&](const auto& law) {
        ForcePass<std::decay_t<decltype(law)>>(law, model_, state_, *internals_)
            .run(second_half_kick);
      },
      model_.scene.moisture);
}

}  // namespace wetbase::sim
