// The vectorised contact kernels (contact_batch.cpp) against the scalar path they replace in the
// pair pass: the Vec3 pair geometry and hertz_mindlin_contact (still the kernel of wall and body
// contacts). Equality is bitwise: the batch performs the same IEEE operations in the same order,
// and the state hashes and golden numbers of the engine rest on that.
#include <catch2/catch.hpp>
#include <cmath>
#include <iterator>
#include <random>
#include <vector>

#include "sim_core/contact_batch.hpp"
#include "sim_core/contact_hertz_mindlin.hpp"
#include "sim_core/walls.hpp"
#include "tests/sim_core/fixtures.hpp"

using namespace wetbase::test;

namespace {

struct PairInput {
  Vec3 xi, xj, vi, vj, wi, wj, history;
  double ri, rj, moisture;
};

// What the pair pass computed per pair before the batch (the force pass, force_pass.cpp, at
// 618ba80): the Vec3 formulas, then the scalar kernel.
struct ScalarResult {
  Vec3 force_on_second, torque_first, torque_second, history;
};
ScalarResult scalar_pair(const PairInput& p, const PairCoefficients& c, double mu, double dt,
                         bool rotate) {
  const Vec3 delta = p.xj - p.xi;
  const double dist = std::sqrt(norm_sq(delta));
  const Vec3 n = (1.0 / dist) * delta;
  const double overlap = p.ri + p.rj - dist;
  ScalarResult out;
  out.history = p.history;
  if (overlap <= 0.0) {
    out.force_on_second = (-p.moisture) * n;
    out.history = Vec3{};
    return out;
  }
  const Vec3 lever_i = (p.ri - 0.5 * overlap) * n;
  const Vec3 lever_j = (-(p.rj - 0.5 * overlap)) * n;
  ContactKinematics kin;
  kin.normal = n;
  kin.overlap_m = overlap;
  kin.relative_velocity_m_per_s = (p.vj + cross(p.wj, lever_j)) - (p.vi + cross(p.wi, lever_i));
  kin.normal_spin_rad_per_s = 0.5 * dot(p.wi + p.wj, n);
  const ContactForce f = hertz_mindlin_contact(c, mu, kin, p.moisture, dt, out.history, rotate);
  out.force_on_second = f.normal_N * n + f.tangential_N;
  out.torque_first = cross(lever_i, -f.tangential_N);
  out.torque_second = cross(lever_j, f.tangential_N);
  return out;
}

// Lane l's gathered inputs, as the pair pass fills them.
void set_lane(ContactBatch& batch, std::size_t l, const PairInput& p, const PairCoefficients& c) {
  batch.delta_x[l] = p.xj.x - p.xi.x;
  batch.delta_y[l] = p.xj.y - p.xi.y;
  batch.delta_z[l] = p.xj.z - p.xi.z;
  batch.radius_first_m[l] = p.ri;
  batch.radius_second_m[l] = p.rj;
  batch.set_motion(l, p.vi, p.wi, p.vj, p.wj);
  batch.set_law_inputs(l, c, p.history);
}

// Runs the prepared lanes through every CoulombPath and checks each output against the scalar
// kernel bit for bit; leaves the adaptive path's outputs in batch; returns the scalar results.
std::vector<ScalarResult> run_paths_against_scalar(ContactBatch& batch, std::size_t lanes,
                                                   const std::vector<PairInput>& inputs,
                                                   const PairCoefficients& c, double mu, double dt,
                                                   bool rotate, int round) {
  std::vector<ScalarResult> want;
  for (std::size_t l = 0; l < lanes; ++l)
    want.push_back(scalar_pair(inputs[l], c, mu, dt, rotate));
  const ContactBatch prepared = batch;
  for (const CoulombPath path :
       {CoulombPath::kStickingFirst, CoulombPath::kExact, CoulombPath::kAdaptive}) {
    batch = prepared;
    hertz_mindlin_batch(batch, lanes, mu, dt, rotate, path);
    for (std::size_t l = 0; l < lanes; ++l) {
      INFO("round " << round << " path " << static_cast<int>(path) << " lane " << l << " overlap "
                    << batch.overlap_m[l]);
      const double got[] = {
          batch.force_x[l],         batch.force_y[l],         batch.force_z[l],
          batch.torque_first_x[l],  batch.torque_first_y[l],  batch.torque_first_z[l],
          batch.torque_second_x[l], batch.torque_second_y[l], batch.torque_second_z[l],
          batch.history_x[l],       batch.history_y[l],       batch.history_z[l]};
      const Vec3 expected[] = {want[l].force_on_second, want[l].torque_first, want[l].torque_second,
                               want[l].history};
      for (int v = 0; v < 4; ++v) {
        CHECK(same_bits(got[3 * v], expected[v].x));
        CHECK(same_bits(got[3 * v + 1], expected[v].y));
        CHECK(same_bits(got[3 * v + 2], expected[v].z));
      }
    }
  }
  return want;
}

}  // namespace

TEST_CASE("batched contact kernels equal the scalar kernel bit for bit",
          "[engine][contact][batch]") {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto vec = [&](double scale) {
    return Vec3{scale * unit(rng), scale * unit(rng), scale * unit(rng)};
  };
  const double dt = 1e-6, mu = 0.4;
  const PairCoefficients c =
      pair_coefficients(kGranite, 0.006, sphere_mass_kg(kGranite, 0.006), kGranite, 0.004,
                        sphere_mass_kg(kGranite, 0.004), 0.07);
  int touching = 0, gaps = 0, slipping = 0, fresh = 0;
  for (int round = 0; round < 40; ++round) {
    // Both histories: rotated into the contact plane (PFC) and summed as they are (DEMP-3D).
    const bool rotate = round % 4 != 3;
    ContactBatch batch;
    std::vector<PairInput> inputs;
    const std::size_t lanes = round % 2 ? ContactBatch::kCapacity : 1 + round % 37;
    for (std::size_t l = 0; l < lanes; ++l) {
      PairInput p;
      p.ri = 0.006;
      p.rj = 0.004;
      p.xi = vec(0.05);
      // Overlaps from -0.5 mm (a gap) to 0.2 mm, in a random direction.
      const Vec3 dir = vec(1.0);
      const double gap = 1e-4 * (5.0 * unit(rng) - 3.0);
      p.xj = p.xi + ((p.ri + p.rj + gap) / norm(dir)) * dir;
      p.vi = vec(0.5);
      p.vj = vec(0.5);
      p.wi = vec(50.0);
      p.wj = vec(50.0);
      // Histories: none (a new contact), small (sticking) and large (sliding at once).
      const int kind = static_cast<int>(l % 3);
      p.history = kind == 0 ? Vec3{} : vec(kind == 1 ? 1e-7 : 1e-4);
      p.moisture = l % 4 == 0 ? 0.0 : 0.05 * (1.0 + unit(rng));
      inputs.push_back(p);
      set_lane(batch, l, p, c);
    }
    contact_geometry_batch(batch, lanes);
    for (std::size_t l = 0; l < lanes; ++l)
      batch.moisture_force_N[l] = inputs[l].moisture;
    run_paths_against_scalar(batch, lanes, inputs, c, mu, dt, rotate, round);
    for (std::size_t l = 0; l < lanes; ++l) {
      if (batch.overlap_m[l] > 0.0) {
        ++touching;
        // Sliding: the stored spring alone sits on the Coulomb cap.
        const Vec3 n{batch.normal_x[l], batch.normal_y[l], batch.normal_z[l]};
        const Vec3 force{batch.force_x[l], batch.force_y[l], batch.force_z[l]};
        const double fn = dot(force, n);
        if (fn > 0.0 && norm(force - fn * n) > (1.0 - 1e-9) * mu * fn)
          ++slipping;
        if (inputs[l].history.x == 0.0)
          ++fresh;
      } else {
        ++gaps;
      }
    }
  }
  // Every branch of the kernel was exercised.
  CHECK(touching > 200);
  CHECK(gaps > 200);
  CHECK(slipping > 50);
  CHECK(fresh > 50);
}

// hertz_mindlin_batch can evaluate lanes that surely stick without the slip and cap
// arithmetic and the rest again in full (CoulombPath::kStickingFirst); a lane on either side of the
// Coulomb limit, down to one ulp of history, must come out as the scalar kernel gives it. Three
// batches: the spring force swept from 0.95 to 1.02 of mu F_n, with a tangential velocity (so that
// a lane can stick yet be capped), and two of single-ulp steps of the history across the limit.
TEST_CASE("lanes at the Coulomb limit equal the scalar kernel bit for bit",
          "[engine][contact][batch]") {
  const double dt = 1e-6, mu = 0.4, ri = 0.006, rj = 0.004, overlap = 4e-5;
  const PairCoefficients c = pair_coefficients(kGranite, ri, sphere_mass_kg(kGranite, ri), kGranite,
                                               rj, sphere_mass_kg(kGranite, rj), 0.07);
  const Vec3 xi{0.01, -0.02, 0.03}, xj = xi + Vec3{ri + rj - overlap, 0.0, 0.0};
  // The overlap as the geometry kernel computes it from the centres (it differs from
  // `overlap` by rounding, far more than the ulp steps below).
  ContactBatch probe;
  PairInput centres{};
  centres.xi = xi;
  centres.xj = xj;
  centres.ri = ri;
  centres.rj = rj;
  set_lane(probe, 0, centres, c);
  contact_geometry_batch(probe, 1);
  const double kernel_overlap = probe.overlap_m[0], sqrt_overlap = std::sqrt(kernel_overlap);
  const double limit_history =  // |history| at which the spring force alone is mu F_n
      mu * (c.normal_stiffness * kernel_overlap * sqrt_overlap) /
      (c.tangential_stiffness * sqrt_overlap);
  int below = 0, above = 0;
  for (int round = 0; round < 3; ++round) {
    ContactBatch batch;
    std::vector<PairInput> inputs;
    const std::size_t lanes = ContactBatch::kCapacity;
    double ulp_history = limit_history;
    for (int k = 0; k < 32; ++k)
      ulp_history = std::nextafter(ulp_history, 0.0);
    for (std::size_t l = 0; l < lanes; ++l) {
      PairInput p{};
      p.ri = ri;
      p.rj = rj;
      p.xi = xi;
      p.xj = xj;
      double history = 0.0;
      if (round == 0) {
        history = limit_history * (0.95 + 0.07 * static_cast<double>(l) / (lanes - 1));
        p.vj = {0.0, 2e-3, 0.0};
      } else {
        history = ulp_history;
        ulp_history = std::nextafter(ulp_history, 1.0);
      }
      p.history = round == 2 ? Vec3{0.0, 0.6 * history, -0.8 * history} : Vec3{0.0, history, 0.0};
      inputs.push_back(p);
      set_lane(batch, l, p, c);
    }
    contact_geometry_batch(batch, lanes);
    for (std::size_t l = 0; l < lanes; ++l)
      batch.moisture_force_N[l] = 0.0;
    const std::vector<ScalarResult> want =
        run_paths_against_scalar(batch, lanes, inputs, c, mu, dt, true, round);
    // A slipping lane's history is reset (it differs from the sticking update, which adds
    // dt v_t = 0 to it in the ulp rounds).
    for (std::size_t l = 0; round > 0 && l < lanes; ++l)
      (same_bits(want[l].history.y, inputs[l].history.y) ? below : above) += 1;
  }
  // The ulp rounds straddle the limit: lanes stick and lanes slip.
  CHECK(below > 0);
  CHECK(above > 0);
}

// The dry pair pass hands every listed pair to the kernels without a distance test
// (force_pass.cpp), so a lane apart, or with coincident centres, must come out as
// a skipped pair would: no force or torque, and its history cleared. Coincident centres have no
// normal; they must not turn into NaN.
TEST_CASE("dry lanes apart or with coincident centres carry nothing", "[engine][contact][batch]") {
  const PairCoefficients c =
      pair_coefficients(kGranite, 0.006, sphere_mass_kg(kGranite, 0.006), kGranite, 0.004,
                        sphere_mass_kg(kGranite, 0.004), 0.07);
  ContactBatch batch;
  const Vec3 apart[] = {{0.0, 0.0, 0.0}, {0.0101, 0.0, 0.0}, {0.0, -0.007, 0.0072}};
  const std::size_t lanes = std::size(apart);
  for (std::size_t l = 0; l < lanes; ++l) {
    batch.delta_x[l] = apart[l].x;
    batch.delta_y[l] = apart[l].y;
    batch.delta_z[l] = apart[l].z;
    batch.radius_first_m[l] = 0.006;
    batch.radius_second_m[l] = 0.004;
    batch.set_motion(l, {0.3, -0.2, 0.1}, {40.0, 5.0, -9.0}, {-0.1, 0.2, 0.5}, {-3.0, 20.0, 1.0});
    batch.set_law_inputs(l, c, {2e-6, -1e-6, 3e-7});
  }
  contact_geometry_batch(batch, lanes);
  for (std::size_t l = 0; l < lanes; ++l)
    batch.moisture_force_N[l] = 0.0;  // dry
  hertz_mindlin_batch(batch, lanes, 0.4, 1e-6);
  for (std::size_t l = 0; l < lanes; ++l) {
    INFO("lane " << l);
    CHECK(batch.overlap_m[l] < 0.0);
    const double out[] = {
        batch.force_x[l],         batch.force_y[l],         batch.force_z[l],
        batch.torque_first_x[l],  batch.torque_first_y[l],  batch.torque_first_z[l],
        batch.torque_second_x[l], batch.torque_second_y[l], batch.torque_second_z[l],
        batch.history_x[l],       batch.history_y[l],       batch.history_z[l]};
    for (double v : out)
      CHECK(v == 0.0);  // a zero of either sign
  }
  // The coincident lane's normal is zero rather than undefined.
  CHECK(batch.normal_x[0] == 0.0);
  CHECK(batch.normal_y[0] == 0.0);
  CHECK(batch.normal_z[0] == 0.0);
}

TEST_CASE("wall lanes hold the scalar wall contact's geometry bit for bit",
          "[engine][contact][batch]") {
  // The force pass's floor and cylinder lanes (force_pass.cpp): each listed particle
  // is a lane, touching or not. Their geometry must be what floor_contact / cylinder_contact and
  // surface_motion give one particle (what the pass set lane by lane before); a lane out of
  // contact must carry nothing after the kernel. Ranges start past lane 0 and leave every
  // remainder of the vector loops.
  ContainerDef box;
  box.floor_z_m = -0.01;
  box.cylinder_radius_m = 0.13;
  box.center_x_m = 0.002;
  box.center_y_m = -0.001;
  const PairCoefficients c = pair_coefficients(kGranite, 0.006, sphere_mass_kg(kGranite, 0.006),
                                               kSteel, kInfinite, kInfinite, 0.07);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto vec = [&](double scale) {
    return Vec3{scale * unit(rng), scale * unit(rng), scale * unit(rng)};
  };
  for (const bool floor : {true, false}) {
    for (std::size_t begin : {0u, 3u}) {
      for (std::size_t end = begin + 1; end <= begin + 9; ++end) {
        ContactBatch batch;
        std::vector<Vec3> center(end), v(end), w(end);
        std::vector<double> radius(end);
        for (std::size_t l = begin; l < end; ++l) {
          radius[l] = 0.004 + 0.002 * (unit(rng) + 1.0);
          const double gap = 2e-5 * unit(rng);  // touching about half the time
          if (floor) {
            center[l] = {0.1 * unit(rng), 0.1 * unit(rng), box.floor_z_m + radius[l] + gap};
          } else if (l == begin + 1) {
            center[l] = {box.center_x_m, box.center_y_m, 0.05};  // on the axis: no direction
          } else {
            const double angle = 3.2 * unit(rng);
            const double rho = box.cylinder_radius_m - radius[l] - gap;
            center[l] = {box.center_x_m + rho * std::cos(angle),
                         box.center_y_m + rho * std::sin(angle), 0.1 * unit(rng)};
          }
          v[l] = vec(0.5);
          w[l] = vec(50.0);
          batch.set_wall_particle(l, center[l], radius[l], v[l], w[l]);
          batch.set_law_inputs(l, c, vec(1e-6));
        }
        if (floor)
          floor_lanes_batch(batch, begin, end, box);
        else
          cylinder_lanes_batch(batch, begin, end, box);
        for (std::size_t l = begin; l < end; ++l) {
          INFO((floor ? "floor" : "cylinder")
               << " lanes [" << begin << ", " << end << ") lane " << l);
          const SurfaceContact sc = floor ? floor_contact(box, center[l], radius[l])
                                          : cylinder_contact(box, center[l], radius[l]);
          const SurfaceMotion motion = surface_motion(sc, radius[l], v[l], w[l], Vec3{});
          CHECK(same_bits(batch.normal_x[l], sc.normal.x));
          CHECK(same_bits(batch.normal_y[l], sc.normal.y));
          CHECK(same_bits(batch.normal_z[l], sc.normal.z));
          CHECK(same_bits(batch.overlap_m[l], sc.overlap_m));
          CHECK(same_bits(batch.lever_first_m[l], motion.lever_length_m));
          CHECK(batch.lever_second_m[l] == 0.0);
          CHECK(same_bits(batch.velocity_x[l], motion.velocity_m_per_s.x));
          CHECK(same_bits(batch.velocity_y[l], motion.velocity_m_per_s.y));
          CHECK(same_bits(batch.velocity_z[l], motion.velocity_m_per_s.z));
          CHECK(same_bits(batch.normal_spin_rad_per_s[l], motion.normal_spin_rad_per_s));
          CHECK(batch.moisture_force_N[l] == 0.0);
        }
        // The kernel over the wall's lanes: those out of contact carry nothing.
        ContactBatch lanes_only;
        const std::size_t count = end - begin;
        for (std::size_t k = 0; k < count; ++k) {
          for (const auto field :
               {&ContactBatch::normal_x, &ContactBatch::normal_y, &ContactBatch::normal_z,
                &ContactBatch::overlap_m, &ContactBatch::lever_first_m,
                &ContactBatch::lever_second_m, &ContactBatch::velocity_x, &ContactBatch::velocity_y,
                &ContactBatch::velocity_z, &ContactBatch::normal_spin_rad_per_s,
                &ContactBatch::moisture_force_N, &ContactBatch::normal_stiffness,
                &ContactBatch::tangential_stiffness, &ContactBatch::normal_damping,
                &ContactBatch::tangential_damping, &ContactBatch::history_x,
                &ContactBatch::history_y, &ContactBatch::history_z})
            (lanes_only.*field)[k] = (batch.*field)[begin + k];
        }
        hertz_mindlin_batch(lanes_only, count, 0.3, 1e-6);
        std::size_t apart = 0;
        for (std::size_t k = 0; k < count; ++k) {
          if (lanes_only.overlap_m[k] > 0.0)
            continue;
          ++apart;
          const double out[] = {lanes_only.force_x[k],        lanes_only.force_y[k],
                                lanes_only.force_z[k],        lanes_only.torque_first_x[k],
                                lanes_only.torque_first_y[k], lanes_only.torque_first_z[k],
                                lanes_only.history_x[k],      lanes_only.history_y[k],
                                lanes_only.history_z[k]};
          for (double value : out)
            CHECK(value == 0.0);  // a zero of either sign
        }
        if (!floor && count >= 2)
          CHECK(apart >= 1);  // the lane on the axis
      }
    }
  }
}

TEST_CASE("lanes filled by gathers hold what the pair-by-pair copy writes",
          "[engine][contact][batch]") {
  // gather_pair_inputs_batch (the machine's choice, then each of the AVX-512 and AVX2 gathers,
  // the transposed AVX2 loads and the portable copy that this machine and build can run) against
  // set_motion / set_law_inputs and the pair pass's delta: every batch length from 1 to the
  // capacity, so that the masked and the portable tails run, over scattered indices, with a
  // fifth of the particles read from ghost records (first, second, or both, as the cross
  // pairs of several threads do).
  constexpr std::size_t kParticles = 3000, kPairs = 9000, kSlots = 500, kGhosts = 200;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto random_vec = [&] { return Vec3{u(rng), u(rng), u(rng)}; };
  std::vector<Vec3> x(kParticles), v(kParticles), w(kParticles), history(kSlots);
  std::vector<double> r(kParticles), ghosts(kGhosts * kGhostRecordDoubles);
  std::vector<PairCoefficients> coefficients(kPairs);
  for (std::size_t p = 0; p < kParticles; ++p) {
    x[p] = random_vec();
    v[p] = random_vec();
    w[p] = random_vec();
    r[p] = 0.5 + u(rng);
  }
  for (auto& c : coefficients)
    c = {u(rng), u(rng), u(rng), u(rng)};
  for (auto& h : history)
    h = random_vec();
  for (double& g : ghosts)
    g = u(rng);
  struct Particle {
    Vec3 x, v, w;
    double r;
  };
  const auto ghost = [&](unsigned g) {
    const double* d = &ghosts[g * kGhostRecordDoubles];
    return Particle{{d[0], d[1], d[2]}, {d[3], d[4], d[5]}, {d[6], d[7], d[8]}, d[9]};
  };
  std::uniform_int_distribution<unsigned> particle(0, kParticles - 1), pair(0, kPairs - 1),
      slot(0, kSlots - 1), ghost_index(0, kGhosts - 1);
  std::bernoulli_distribution is_ghost(0.2);
  int mismatched = 0, compared = 0, ghost_lanes = 0;
  // The positions-only gather (the moist pass's gap lanes) and the normal-only geometry: the
  // same delta, radii, normal and overlap as the full gather and contact_geometry_batch, and
  // nothing else written (a sentinel in the velocities and the spins survives).
  int positions_mismatched = 0, positions_compared = 0, written_beyond = 0;
  constexpr double kSentinel = 12345.678;
  int paths_run = 0;
  for (const PairGather path : {PairGather::kMachine, PairGather::kPortable, PairGather::kAvx2,
                                PairGather::kAvx512, PairGather::kAvx2Transposed}) {
    if (!pair_gather_supported(path))
      continue;
    ++paths_run;
    // Without ghost records (one block) no lane may name a ghost, and none is looked for.
    for (const bool with_ghosts : {true, false}) {
      const PairSources from{x.data(),
                             v.data(),
                             w.data(),
                             r.data(),
                             with_ghosts ? ghosts.data() : nullptr,
                             coefficients.data(),
                             history.data()};
      for (std::size_t count = 1; count <= ContactBatch::kCapacity; ++count) {
        static ContactBatch gathered, copied, positions;
        for (std::size_t l = 0; l < count; ++l) {
          const unsigned i = particle(rng), j = particle(rng), k = pair(rng), h = slot(rng);
          const unsigned gi = with_ghosts && is_ghost(rng) ? ghost_index(rng) : kNoGhost;
          const unsigned gj = with_ghosts && is_ghost(rng) ? ghost_index(rng) : kNoGhost;
          ghost_lanes += (gi != kNoGhost) + (gj != kNoGhost);
          gathered.first[l] = i;
          gathered.second[l] = j;
          // Without records the ghost indices are not read: stale values must not matter.
          gathered.first_ghost[l] = with_ghosts ? gi : ghost_index(rng);
          gathered.second_ghost[l] = with_ghosts ? gj : ghost_index(rng);
          gathered.pair[l] = k;
          gathered.history_slot[l] = h;
          const Particle a = gi == kNoGhost ? Particle{x[i], v[i], w[i], r[i]} : ghost(gi);
          const Particle b = gj == kNoGhost ? Particle{x[j], v[j], w[j], r[j]} : ghost(gj);
          const Vec3 delta = b.x - a.x;
          copied.delta_x[l] = delta.x;
          copied.delta_y[l] = delta.y;
          copied.delta_z[l] = delta.z;
          copied.radius_first_m[l] = a.r;
          copied.radius_second_m[l] = b.r;
          copied.set_motion(l, a.v, a.w, b.v, b.w);
          copied.set_law_inputs(l, coefficients[k], history[h]);
        }
        gather_pair_inputs_batch(gathered, count, from, path);
        positions = gathered;
        for (std::size_t l = 0; l < count; ++l) {
          positions.delta_x[l] = positions.delta_y[l] = positions.delta_z[l] = kSentinel;
          positions.radius_first_m[l] = positions.radius_second_m[l] = kSentinel;
          positions.velocity_first_x[l] = positions.spin_second_z[l] = kSentinel;
          positions.normal_stiffness[l] = positions.history_z[l] = kSentinel;
        }
        gather_pair_positions_batch(positions, count, from, path);
        contact_normal_batch(positions, count);
        contact_geometry_batch(gathered, count);
        for (std::size_t l = 0; l < count; ++l) {
          for (const auto& [got, want] : {std::pair{positions.delta_x[l], copied.delta_x[l]},
                                          {positions.delta_y[l], copied.delta_y[l]},
                                          {positions.delta_z[l], copied.delta_z[l]},
                                          {positions.radius_first_m[l], copied.radius_first_m[l]},
                                          {positions.radius_second_m[l], copied.radius_second_m[l]},
                                          {positions.normal_x[l], gathered.normal_x[l]},
                                          {positions.normal_y[l], gathered.normal_y[l]},
                                          {positions.normal_z[l], gathered.normal_z[l]},
                                          {positions.overlap_m[l], gathered.overlap_m[l]}}) {
            positions_mismatched += same_bits(got, want) ? 0 : 1;
            ++positions_compared;
          }
          for (const double left : {positions.velocity_first_x[l], positions.spin_second_z[l],
                                    positions.normal_stiffness[l], positions.history_z[l]})
            written_beyond += left == kSentinel ? 0 : 1;
        }
        const auto inputs = [](const ContactBatch& b) {
          return std::vector<const double*>{b.delta_x,
                                            b.delta_y,
                                            b.delta_z,
                                            b.radius_first_m,
                                            b.radius_second_m,
                                            b.velocity_first_x,
                                            b.velocity_first_y,
                                            b.velocity_first_z,
                                            b.velocity_second_x,
                                            b.velocity_second_y,
                                            b.velocity_second_z,
                                            b.spin_first_x,
                                            b.spin_first_y,
                                            b.spin_first_z,
                                            b.spin_second_x,
                                            b.spin_second_y,
                                            b.spin_second_z,
                                            b.normal_stiffness,
                                            b.tangential_stiffness,
                                            b.normal_damping,
                                            b.tangential_damping,
                                            b.history_x,
                                            b.history_y,
                                            b.history_z};
        };
        const auto a = inputs(gathered), b = inputs(copied);
        for (std::size_t f = 0; f < a.size(); ++f) {
          for (std::size_t l = 0; l < count; ++l) {
            mismatched += same_bits(a[f][l], b[f][l]) ? 0 : 1;
            ++compared;
          }
        }
      }
    }
  }
  INFO(compared << " lane values compared, " << ghost_lanes << " ghost reads, " << paths_run
                << " fills");
  CHECK(paths_run >= 2);  // the machine's choice and the portable copy, at least
  CHECK(compared == paths_run * 2 * 24 * 64 * 65 / 2);
  CHECK(ghost_lanes > paths_run * 400);  // about 0.2 x 2 x 2,080 lanes per fill
  CHECK(mismatched == 0);
  CHECK(positions_compared == paths_run * 2 * 9 * 64 * 65 / 2);
  CHECK(positions_mismatched == 0);
  CHECK(written_beyond == 0);
}

TEST_CASE("a batch's results add to the sums as the pair pass's lane-by-lane adds",
          "[engine][contact][batch]") {
  // add_pair_results_batch (the AVX-512 transposes where this machine has them, else the
  // portable loop) against Vec3 adds lane by lane, bitwise: every batch length from 1 to the
  // capacity (the masked tail of eight lanes), first particles in runs as the sorted list gives
  // them, seconds shared between lanes, and the arrays' last particle, whose sums end the array.
  constexpr unsigned kParticles = 40;
  constexpr std::size_t kSlots = 4 * ContactBatch::kCapacity;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<unsigned> particle(0, kParticles - 1);
  const auto random_vec = [&] { return Vec3{u(rng), u(rng), u(rng)}; };
  for (std::size_t count = 1; count <= ContactBatch::kCapacity; ++count) {
    std::vector<PaddedVec3> force(kParticles), torque(kParticles);
    std::vector<Vec3> history(kSlots);
    for (std::size_t p = 0; p < kParticles; ++p) {
      force[p] = random_vec();
      torque[p] = random_vec();
    }
    ContactBatch b;
    unsigned first = 0;
    for (std::size_t l = 0; l < count; ++l) {
      if (u(rng) > 0.2)  // a run of about five lanes per first particle
        first = particle(rng);
      unsigned second = l == 0 ? kParticles - 1 : particle(rng);
      if (second == first)
        second = (first + 1) % kParticles;
      b.first[l] = first;
      b.second[l] = second;
      b.history_slot[l] = static_cast<unsigned>((l * 7 + count) % kSlots);
      b.force_x[l] = u(rng), b.force_y[l] = u(rng), b.force_z[l] = u(rng);
      b.torque_first_x[l] = u(rng), b.torque_first_y[l] = u(rng), b.torque_first_z[l] = u(rng);
      b.torque_second_x[l] = u(rng), b.torque_second_y[l] = u(rng), b.torque_second_z[l] = u(rng);
      b.history_x[l] = u(rng), b.history_y[l] = u(rng), b.history_z[l] = u(rng);
    }
    std::vector<Vec3> want_force(force.begin(), force.end());
    std::vector<Vec3> want_torque(torque.begin(), torque.end()), want_history = history;
    for (std::size_t l = 0; l < count; ++l) {
      want_history[b.history_slot[l]] = {b.history_x[l], b.history_y[l], b.history_z[l]};
      const Vec3 on_second{b.force_x[l], b.force_y[l], b.force_z[l]};
      want_force[b.first[l]] -= on_second;
      want_torque[b.first[l]] +=
          Vec3{b.torque_first_x[l], b.torque_first_y[l], b.torque_first_z[l]};
      want_force[b.second[l]] += on_second;
      want_torque[b.second[l]] +=
          Vec3{b.torque_second_x[l], b.torque_second_y[l], b.torque_second_z[l]};
    }
    add_pair_results_batch(b, count, force.data(), torque.data(), history.data());
    INFO("count " << count);
    const auto same = [](const auto& got, const std::vector<Vec3>& want) {
      for (std::size_t k = 0; k < got.size(); ++k) {
        if (!same_bits(got[k].x, want[k].x) || !same_bits(got[k].y, want[k].y) ||
            !same_bits(got[k].z, want[k].z))
          return false;
      }
      return true;
    };
    // The padding of each sum stays zero (the 32-byte adds add a zero to it).
    const auto padding_zero = [](const std::vector<PaddedVec3>& sums) {
      for (const PaddedVec3& sum : sums) {
        if (!same_bits(sum.unused, 0.0))
          return false;
      }
      return true;
    };
    CHECK(padding_zero(force));
    CHECK(padding_zero(torque));
    CHECK(same(force, want_force));
    CHECK(same(torque, want_torque));
    CHECK(same(history, want_history));
  }
}

TEST_CASE("summed tangential history is not rotated with the contact (DEMP-3D)",
          "[engine][contact]") {
  // A sticking contact along x sheared along y, then the normal turns to y (the pair has
  // rolled a quarter turn): the rotated history (PFC) loses its component along the new normal,
  // the summed one (DEMP-3D, report 9.5.1) keeps it and so pushes along the normal.
  const double r = 0.005, m = sphere_mass_kg(kGranite, r), dt = 1e-6, overlap = 1e-5;
  const PairCoefficients c = pair_coefficients(kGranite, r, m, kGranite, r, m, 0.07);
  for (const bool rotate : {true, false}) {
    Vec3 history{0.0, 2e-7, 0.0};
    ContactKinematics kin{{0, 1, 0}, overlap, {0, 0, 0}, 0.0};
    hertz_mindlin_contact(c, 0.5, kin, 0.0, dt, history, rotate);
    INFO("rotate " << rotate);
    if (rotate)
      CHECK(history.y == 0.0);  // projected out of the new plane (and nothing left to rescale)
    else
      CHECK(history.y == 2e-7);  // unchanged: no projection, no twist
  }
}
