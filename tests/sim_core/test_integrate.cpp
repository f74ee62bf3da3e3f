// The first half kick and drift (integrate.cpp) against velocity Verlet's formulas written out
// per particle, as World::step computed them before the vectorised pass. Equality is bitwise:
// every path performs the same IEEE operations in the same order, and the state hashes rest on
// that. The displacement flags are compared with the same formulas, at thresholds set at and
// just below the largest displacement so that each comparison is decided by the last bit.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "sim_core/integrate.hpp"
#include "tests/sim_core/fixtures.hpp"

using namespace wetbase::test;

namespace {

struct Particles {
  std::vector<double> inv_mass, inv_inertia;
  std::vector<PaddedVec3> force, torque;  // the force pass's sums
  std::vector<Vec3> velocity, spin, position, at_build, at_filter;
  std::vector<double> filter_limit_sq;  // per particle; empty for one limit for all

  KickDriftArrays arrays(bool with_tests) {
    return {inv_mass.data(),
            inv_inertia.data(),
            force.data(),
            torque.data(),
            velocity.data(),
            spin.data(),
            position.data(),
            with_tests ? at_build.data() : nullptr,
            with_tests ? at_filter.data() : nullptr,
            with_tests && !filter_limit_sq.empty() ? filter_limit_sq.data() : nullptr};
  }
};

Particles random_particles(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), positive(0.5, 2.0);
  const auto vec = [&](double scale) {
    return Vec3{scale * unit(rng), scale * unit(rng), scale * unit(rng)};
  };
  Particles p;
  for (std::size_t i = 0; i < n; ++i) {
    p.inv_mass.push_back(1e3 * positive(rng));
    p.inv_inertia.push_back(1e8 * positive(rng));
    p.force.push_back(vec(1e-2));
    p.torque.push_back(vec(1e-6));
    p.velocity.push_back(vec(0.1));
    p.spin.push_back(vec(10.0));
    p.position.push_back(vec(0.1));
    p.at_build.push_back(p.position.back() + vec(1e-4));
    p.at_filter.push_back(p.position.back() + vec(1e-6));
  }
  return p;
}

// What World::step's loop computed (798c01a), with the largest squared displacements.
struct Reference {
  Particles after;
  double largest_build_sq = 0.0, largest_filter_sq = 0.0;
  std::vector<double> filter_sq;  // each particle's squared displacement since its filtering
};
Reference reference_kick_drift(const Particles& p, std::size_t begin, std::size_t end, double dt) {
  const double half = 0.5 * dt;
  Reference r{p, 0.0, 0.0, {}};
  Particles& q = r.after;
  for (std::size_t i = begin; i < end; ++i) {
    q.velocity[i] += (half * q.inv_mass[i]) * q.force[i];
    q.spin[i] += (half * q.inv_inertia[i]) * q.torque[i];
    q.position[i] += dt * q.velocity[i];
    r.largest_build_sq = std::max(r.largest_build_sq, norm_sq(q.position[i] - q.at_build[i]));
    r.largest_filter_sq = std::max(r.largest_filter_sq, norm_sq(q.position[i] - q.at_filter[i]));
  }
  for (std::size_t i = 0; i < p.position.size(); ++i)
    r.filter_sq.push_back(norm_sq(q.position[i] - q.at_filter[i]));
  return r;
}

}  // namespace

TEST_CASE("the kick and drift equal velocity Verlet's per-particle formulas bit for bit",
          "[engine][integrate]") {
  const double dt = 1e-6;
  // Ranges whose starts and lengths leave every remainder of four to the scalar tail.
  const std::size_t n = 37;
  for (const KickDriftPath path : {KickDriftPath::kMachine, KickDriftPath::kPortable}) {
    for (std::size_t begin : {0u, 1u, 2u, 3u, 5u}) {
      for (std::size_t end : {begin, begin + 1, begin + 3, begin + 4, begin + 7, n}) {
        INFO("path " << static_cast<int>(path) << ", particles [" << begin << ", " << end << ")");
        const Particles start = random_particles(n, static_cast<unsigned>(17 * begin + end));
        const Reference ref = reference_kick_drift(start, begin, end, dt);
        Particles p = start;
        // The limits at the largest displacements: nothing is farther than its limit.
        const DisplacementFlags at_limit = kick_drift(
            p.arrays(true), begin, end, dt, ref.largest_build_sq, ref.largest_filter_sq, path);
        CHECK_FALSE(at_limit.moved);
        CHECK_FALSE(at_limit.moved_active);
        for (std::size_t i = 0; i < n; ++i) {
          INFO("particle " << i);
          CHECK(same_bits(p.velocity[i], ref.after.velocity[i]));
          CHECK(same_bits(p.spin[i], ref.after.spin[i]));
          CHECK(same_bits(p.position[i], ref.after.position[i]));
        }
        if (end == begin)
          continue;
        // One ulp below the largest: exactly that particle is past its limit, wherever in the
        // range (vector part or tail) it lies. The two tests are flagged independently.
        Particles build = start;
        const DisplacementFlags past_build =
            kick_drift(build.arrays(true), begin, end, dt,
                       std::nextafter(ref.largest_build_sq, 0.0), ref.largest_filter_sq, path);
        CHECK(past_build.moved);
        CHECK_FALSE(past_build.moved_active);
        Particles filter = start;
        const DisplacementFlags past_filter =
            kick_drift(filter.arrays(true), begin, end, dt, ref.largest_build_sq,
                       std::nextafter(ref.largest_filter_sq, 0.0), path);
        CHECK_FALSE(past_filter.moved);
        CHECK(past_filter.moved_active);
        // Without the lists' positions nothing is tested, and the motion is the same.
        Particles untested = start;
        const DisplacementFlags none =
            kick_drift(untested.arrays(false), begin, end, dt, 0.0, 0.0, path);
        CHECK_FALSE(none.moved);
        CHECK_FALSE(none.moved_active);
        for (std::size_t i = 0; i < n; ++i)
          CHECK(same_bits(untested.position[i], ref.after.position[i]));
      }
    }
  }
}

TEST_CASE("the kick and drift test each particle against its own filter limit",
          "[engine][integrate]") {
  // The active skin's share differs per particle (by its speed, World::choose_active_skins), so
  // the filter test compares each particle with its own limit: at every particle's own
  // displacement nothing is flagged, and one ulp below for one particle flags exactly that one,
  // wherever it lies (vector part or tail), whatever the scalar limit says.
  const double dt = 1e-6;
  const std::size_t n = 37;
  for (const KickDriftPath path : {KickDriftPath::kMachine, KickDriftPath::kPortable}) {
    for (std::size_t begin : {0u, 3u}) {
      for (std::size_t end : {begin + 1, begin + 6, n}) {
        const Particles start = random_particles(n, static_cast<unsigned>(31 * begin + end));
        const Reference ref = reference_kick_drift(start, begin, end, dt);
        Particles own = start;
        own.filter_limit_sq = ref.filter_sq;
        // A scalar limit of zero would flag every particle: it is not the one used.
        const DisplacementFlags at_limits =
            kick_drift(own.arrays(true), begin, end, dt, ref.largest_build_sq, 0.0, path);
        CHECK_FALSE(at_limits.moved);
        CHECK_FALSE(at_limits.moved_active);
        for (std::size_t i = 0; i < n; ++i)
          CHECK(same_bits(own.position[i], ref.after.position[i]));
        for (std::size_t past = begin; past < end; ++past) {
          INFO("path " << static_cast<int>(path) << ", particles [" << begin << ", " << end
                       << "), particle " << past << " past its limit");
          Particles one = start;
          one.filter_limit_sq = ref.filter_sq;
          one.filter_limit_sq[past] = std::nextafter(ref.filter_sq[past], 0.0);
          // The largest displacement as the scalar limit: alone it would flag nothing.
          const DisplacementFlags flags = kick_drift(
              one.arrays(true), begin, end, dt, ref.largest_build_sq, ref.largest_filter_sq, path);
          CHECK_FALSE(flags.moved);
          CHECK(flags.moved_active);
        }
        // A particle outside the range past its limit is not looked at.
        if (end < n) {
          Particles outside = start;
          outside.filter_limit_sq = ref.filter_sq;
          outside.filter_limit_sq[end] = 0.0;
          CHECK_FALSE(kick_drift(outside.arrays(true), begin, end, dt, ref.largest_build_sq,
                                 ref.largest_filter_sq, path)
                          .moved_active);
        }
      }
    }
  }
}

TEST_CASE("the second half kick equals velocity Verlet's per-particle formulas bit for bit",
          "[engine][integrate]") {
  // half_kick (the AVX2 rows of four particles, read from the padded sums, and the scalar
  // tail) against the kick written out per particle: the velocities and spins of the range
  // change, nothing else does.
  const double dt = 1e-6, half = 0.5 * dt;
  const std::size_t n = 37;
  for (const KickDriftPath path : {KickDriftPath::kMachine, KickDriftPath::kPortable}) {
    for (std::size_t begin : {0u, 1u, 2u, 3u, 5u}) {
      for (std::size_t end : {begin, begin + 1, begin + 3, begin + 4, begin + 7, n}) {
        INFO("path " << static_cast<int>(path) << ", particles [" << begin << ", " << end << ")");
        const Particles start = random_particles(n, static_cast<unsigned>(13 * begin + end));
        Particles want = start;
        for (std::size_t i = begin; i < end; ++i) {
          want.velocity[i] += (half * want.inv_mass[i]) * want.force[i];
          want.spin[i] += (half * want.inv_inertia[i]) * want.torque[i];
        }
        Particles p = start;
        half_kick(p.arrays(false), begin, end, dt, path);
        for (std::size_t i = 0; i < n; ++i) {
          INFO("particle " << i);
          CHECK(same_bits(p.velocity[i], want.velocity[i]));
          CHECK(same_bits(p.spin[i], want.spin[i]));
          CHECK(same_bits(p.position[i], start.position[i]));
        }
      }
    }
  }
}
