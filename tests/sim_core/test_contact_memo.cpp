// The PFC memo's own checks of the tangential law (memo 1.4.4 and 1.4.5), on the kernel alone.
#include <catch2/catch.hpp>
#include <cstdio>

#include "sim_core/contact_hertz_mindlin.hpp"
#include "tests/sim_core/fixtures.hpp"

using namespace wetbase::test;

namespace {

// Rotation of v about unit axis a by angle t (Rodrigues).
Vec3 rotate(const Vec3& v, const Vec3& a, double t) {
  return std::cos(t) * v + std::sin(t) * cross(a, v) + (1 - std::cos(t)) * dot(a, v) * a;
}

}  // namespace

TEST_CASE("tangential force stays fixed relative to a rigidly rotating pair (memo 1.4.4)",
          "[engine][contact][memo]") {
  const double r = 0.005, m = sphere_mass_kg(kGranite, r), dt = 1e-6;
  const PairCoefficients c = pair_coefficients(kGranite, r, m, kGranite, r, m, 0.07);
  const double overlap = 1e-5;
  // Rotation about an axis perpendicular to the normal and about the normal itself; both
  // must carry the stored overlap with the pair.
  const Vec3 axes[] = {{0, 0, 1}, {1, 0, 0}, Vec3{1, 1, 1} * (1 / std::sqrt(3.0))};
  for (const Vec3& axis : axes) {
    INFO("rotation axis (" << axis.x << ", " << axis.y << ", " << axis.z << ")");
    // Pair along x, centre at the origin. Build a tangential overlap by shearing along y.
    Vec3 x1{-(r - overlap / 2), 0, 0}, x2{r - overlap / 2, 0, 0};
    Vec3 history;
    ContactForce f;
    for (int k = 0; k < 20; ++k) {
      ContactKinematics kin{{1, 0, 0}, overlap, {0, 0.01, 0}, 0.0};
      f = hertz_mindlin_contact(c, 0.5, kin, 0.0, dt, history);
    }
    // Quasi-static reference: the spring force alone (the dashpot vanishes at zero velocity).
    const Vec3 spring_force = (-c.tangential_stiffness * std::sqrt(overlap)) * history;
    REQUIRE(norm(spring_force) > 0);
    REQUIRE(norm(spring_force) < 0.5 * f.normal_N);  // well inside the friction cone
    // Rigid rotation at 50 rad/s for a quarter turn.
    const double omega = 50.0;
    const int steps = static_cast<int>(std::round(0.5 * 3.14159265358979 / omega / dt));
    for (int k = 1; k <= steps; ++k) {
      const double angle = omega * k * dt;
      const Vec3 p1 = rotate(x1, axis, angle), p2 = rotate(x2, axis, angle);
      const Vec3 n = (1.0 / norm(p2 - p1)) * (p2 - p1);
      const Vec3 w = omega * axis;
      const Vec3 xc = 0.5 * (p1 + p2);
      // Rigid motion: relative velocity at the contact point is zero.
      const Vec3 v_rel = (cross(w, p2) + cross(w, xc - p2)) - (cross(w, p1) + cross(w, xc - p1));
      ContactKinematics kin{n, overlap, v_rel, dot(w, n)};
      f = hertz_mindlin_contact(c, 0.5, kin, 0.0, dt, history);
    }
    const double angle = omega * steps * dt;
    const Vec3 expected = rotate(spring_force, axis, angle);
    INFO("force " << f.tangential_N.x << ", " << f.tangential_N.y << ", " << f.tangential_N.z
                  << " expected " << expected.x << ", " << expected.y << ", " << expected.z);
    // The magnitude is kept exactly; the direction follows the pair to first order in the
    // rotation per step (omega dt = 5e-5 rad), so after 31,416 steps the error stays below
    // 1e-3 of the force.
    CHECK(norm(f.tangential_N - expected) < 1e-3 * norm(expected));
    std::printf("rigid rotation about (%.2f, %.2f, %.2f): |F_t - R F_t0| / |F_t0| = %.2e\n", axis.x,
                axis.y, axis.z, norm(f.tangential_N - expected) / norm(expected));
    CHECK(near_rel(norm(f.tangential_N), norm(spring_force), 1e-9));
  }
}

TEST_CASE("reversing a sliding contact lowers the tangential force at once (memo 1.4.5)",
          "[engine][contact][memo]") {
  // Memo: ball on a wall with 1 mm normal overlap, moved horizontally until sliding, then back.
  const double r = 0.005, m = sphere_mass_kg(kGranite, r), dt = 1e-6, mu = 0.3;
  const double overlap = 1e-3;
  const PairCoefficients c = pair_coefficients(kGranite, r, m, kSteel, kInfinite, kInfinite, 0.07);
  const Vec3 n{0, 0, -1};    // from the ball down to the wall
  const double speed = 0.1;  // reaches the cap (0.22 mm of tangential overlap) in ~2,200 steps
  Vec3 history;
  ContactForce f;
  // Ball moves +x: the wall moves -x relative to it.
  for (int k = 0; k < 20000; ++k) {
    f = hertz_mindlin_contact(c, mu, {n, overlap, {-speed, 0, 0}, 0.0}, 0.0, dt, history);
  }
  const double cap = mu * f.normal_N;
  REQUIRE(near_rel(f.tangential_N.x, cap, 1e-9));  // sliding, force on the wall along +x
  // Reverse. The force must drop on the first step and then rebuild in the other direction.
  double previous = f.tangential_N.x;
  f = hertz_mindlin_contact(c, mu, {n, overlap, {speed, 0, 0}, 0.0}, 0.0, dt, history);
  // Elastic unloading: the spring alone loses k_t d^0.5 u dt in one step (the dashpot, which
  // changes sign, only adds to the drop). The pre-1.4.5 model (total overlap) kept the cap.
  const double spring_drop = c.tangential_stiffness * std::sqrt(overlap) * speed * dt;
  CHECK(previous - f.tangential_N.x >= spring_drop);
  bool monotone = true;
  for (int k = 0; k < 40000; ++k) {
    previous = f.tangential_N.x;
    f = hertz_mindlin_contact(c, mu, {n, overlap, {speed, 0, 0}, 0.0}, 0.0, dt, history);
    if (f.tangential_N.x > previous + 1e-12 * cap)
      monotone = false;
  }
  CHECK(monotone);
  CHECK(near_rel(f.tangential_N.x, -cap, 1e-9));
  // A gap zeroes the stored overlap (memo eq 11).
  hertz_mindlin_contact(c, mu, {n, -1e-6, {speed, 0, 0}, 0.0}, 0.0, dt, history);
  CHECK(norm(history) == 0.0);
}

TEST_CASE("Coulomb cap uses the net normal force and vanishes in tension", "[engine][contact]") {
  const double r = 0.005, m = sphere_mass_kg(kGranite, r);
  const PairCoefficients c = pair_coefficients(kGranite, r, m, kGranite, r, m, 0.0);
  Vec3 history;
  // Moisture force larger than the elastic force: net tension, so no tangential force.
  const double overlap = 1e-7;
  const double elastic = c.normal_stiffness * std::pow(overlap, 1.5);
  const ContactForce f = hertz_mindlin_contact(c, 0.4, {{1, 0, 0}, overlap, {0, 1, 0}, 0.0},
                                               2 * elastic, 1e-6, history);
  CHECK(near_rel(f.normal_N, -elastic, 1e-12));
  CHECK(norm(f.tangential_N) == 0.0);
}
