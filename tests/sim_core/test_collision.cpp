// Two-body and one-body closed forms: Hertz contact duration, energy, restitution, static
// overlap, sliding-to-rolling.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "sim_core/time_step.hpp"
#include "tests/sim_core/fixtures.hpp"

using namespace wetbase::test;

namespace {

struct Collision {
  double contact_duration_s = 0.0;
  double restitution = 0.0;
  double energy_ratio = 0.0;  // kinetic energy after / before
};

// Head-on collision of two equal granite spheres (radius 5 mm) approaching at relative speed v.
Collision head_on(double v, double alpha, double steps_per_contact) {
  const double r = 0.005;
  SceneDef s = free_space_scene();
  s.damping_alpha = alpha;
  s.particles = {sphere({0, 0, 0}, r, {0.5 * v, 0, 0}),
                 sphere({2 * r + 1e-5, 0, 0}, r, {-0.5 * v, 0, 0})};
  const double m = sphere_mass_kg(kGranite, r);
  const double t_c = hertz_collision_time_s(
      0.5 * m, 0.5 * r, mix_materials(kGranite, kGranite).effective_youngs_modulus_Pa, v);
  s.time_step_s = t_c / steps_per_contact;
  World w(s);
  const double e0 = w.kinetic_energy_J();
  Collision out;
  bool touching = false;
  int touching_steps = 0;
  for (int k = 0; k < 100000000; ++k) {
    w.step();
    const double gap = norm(w.state().position_m[1] - w.state().position_m[0]) - 2 * r;
    if (gap < 0) {
      touching = true;
      ++touching_steps;
    } else if (touching) {
      break;
    }
  }
  out.contact_duration_s = touching_steps * s.time_step_s;
  const double v_after = w.state().velocity_m_per_s[1].x - w.state().velocity_m_per_s[0].x;
  out.restitution = v_after / v;
  out.energy_ratio = w.kinetic_energy_J() / e0;
  return out;
}

}  // namespace

TEST_CASE("head-on collision: Hertz contact duration and energy (alpha = 0)",
          "[engine][collision]") {
  const double r = 0.005, m = sphere_mass_kg(kGranite, r);
  const double e_eff = mix_materials(kGranite, kGranite).effective_youngs_modulus_Pa;
  for (double v : {0.1, 1.0, 5.0}) {
    const Collision c = head_on(v, 0.0, 2000.0);
    // Closed form t_c = C (m*^2 / (R* E*^2 v))^(1/5), m* = m/2, R* = r/2, with Hertz's constant
    // C = 2 (15/16)^(2/5) sqrt(pi) Gamma(7/5) / Gamma(9/10) = 2.8683 exactly (the half-period
    // of the Hertz oscillator; 2.868 is its rounding).
    const double hertz_c = 2.0 * std::pow(15.0 / 16.0, 0.4) * std::sqrt(std::numbers::pi) *
                           std::tgamma(1.4) / std::tgamma(0.9);
    CHECK(hertz_c == Approx(2.868).margin(5e-4));
    const double t_c = hertz_c * std::pow((0.25 * m * m) / (0.5 * r * e_eff * e_eff * v), 0.2);
    INFO("v = " << v << " m/s: contact " << c.contact_duration_s << " s vs Hertz " << t_c << " s");
    std::printf(
        "head-on at %.1f m/s: contact %.6g s vs Hertz %.6g s (%+.3f %%), energy %+.2e, e %.9f\n", v,
        c.contact_duration_s, t_c, 100 * (c.contact_duration_s / t_c - 1), c.energy_ratio - 1,
        c.restitution);
    // Counting the steps with the spheres overlapping misses at most one step, 1/2000 of t_c;
    // velocity Verlet's own error in the duration is O((dt/t_c)^2) = 2.5e-7: 5.1e-4 in all.
    CHECK(near_rel(c.contact_duration_s, t_c, 1.0 / 2000 + 1e-5));
    // Velocity Verlet is symplectic: after the contact the kinetic energy returns to within
    // O((dt/t_c)^2) ~ 2.5e-7; the bound is 1e-6.
    CHECK(std::abs(c.energy_ratio - 1.0) < 1e-6);
    CHECK(near_rel(c.restitution, 1.0, 1e-6));
  }
}

TEST_CASE("restitution for alpha = 0.07 is independent of impact speed", "[engine][collision]") {
  double lo = 1e9, hi = 0.0;
  for (double v : {0.1, 0.3, 1.0, 2.0, 5.0}) {
    const Collision c = head_on(v, 0.07, 1000.0);
    std::printf("restitution (alpha 0.07, two 10 mm granite spheres) at %.1f m/s: %.5f\n", v,
                c.restitution);
    lo = std::min(lo, c.restitution);
    hi = std::max(hi, c.restitution);
  }
  // Tsuji damping (eta d^0.25) makes e independent of speed in theory; 0.5 % is the bound.
  CHECK(hi / lo - 1.0 < 0.005);
  // Report appendix A: alpha 0.07 "corresponds to a typical restitution coefficient of 0.9";
  // the report gives one significant figure, so accept 0.85 to 0.95.
  CHECK(lo > 0.85);
  CHECK(hi < 0.95);
}

TEST_CASE("a sphere resting on the floor sits at the Hertz static overlap", "[engine][collision]") {
  const double r = 0.005;
  SceneDef s;
  s.container.has_cylinder = false;
  s.damping_alpha = 0.5;  // damping does not change the static overlap; it settles faster
  s.particles = {sphere({0, 0, r}, r)};
  World w(s);
  w.run_until(0.05);
  const double m = sphere_mass_kg(kGranite, r);
  const PairCoefficients c = pair_coefficients(kGranite, r, m, kSteel, kInfinite, kInfinite, 0.0);
  const double expected = std::pow(m * 9.81 / c.normal_stiffness, 2.0 / 3.0);
  const double overlap = r - w.state().position_m[0].z;
  INFO("overlap " << overlap << " m, (m g / k_n)^(2/3) = " << expected << " m");
  std::printf("resting sphere: overlap %.6g m vs (m g / k_n)^(2/3) = %.6g m (%+.4f %%)\n", overlap,
              expected, 100 * (overlap / expected - 1));
  CHECK(near_rel(overlap, expected, 0.01));  // the 1 %; residual motion is ~1e-9
  CHECK(std::abs(w.state().velocity_m_per_s[0].z) < 1e-6);
}

TEST_CASE("a sliding sphere starts rolling at 5/7 of its speed", "[engine][collision]") {
  const double r = 0.005, v0 = 1.0, mu = 0.3;
  SceneDef s;
  s.container.has_cylinder = false;
  s.wall_friction = mu;
  const double m = sphere_mass_kg(kGranite, r);
  const PairCoefficients c = pair_coefficients(kGranite, r, m, kSteel, kInfinite, kInfinite, 0.07);
  const double static_overlap = std::pow(m * 9.81 / c.normal_stiffness, 2.0 / 3.0);
  s.particles = {sphere({0, 0, r - static_overlap}, r, {v0, 0, 0})};
  World w(s);
  // Sliding phase: the friction force stays at mu F_n (F_n = contact force normal to the floor).
  // Theory: sliding lasts 2 v0 / (7 mu g) = 0.097 s.
  int sliding_samples = 0;
  double worst_ratio = 0.0;
  while (w.time_s() < 0.08) {
    w.step();
    const Vec3 f = w.state().force_N[0];
    const double normal = f.z + m * 9.81;  // total force = contact + gravity
    const double tangential = std::hypot(f.x, f.y);
    if (w.time_s() > 0.005) {  // past the first elastic transient
      ++sliding_samples;
      worst_ratio = std::max(worst_ratio, std::abs(tangential / (mu * normal) - 1));
      REQUIRE(near_rel(tangential, mu * normal, 0.01));
    }
  }
  CHECK(sliding_samples > 1000);
  std::printf("sliding sphere: |F_t / (mu F_n) - 1| <= %.2e over %d steps of sliding\n",
              worst_ratio, sliding_samples);
  // Rolling phase: average over 20 ms to smooth the tangential-spring oscillation.
  w.run_until(0.15);
  double mean_v = 0.0;
  int samples = 0;
  while (w.time_s() < 0.17) {
    w.step();
    mean_v += w.state().velocity_m_per_s[0].x;
    ++samples;
  }
  mean_v /= samples;
  INFO("rolling speed " << mean_v << " m/s vs 5/7 v0 = " << 5.0 / 7.0 * v0);
  std::printf("sliding sphere: rolling speed %.6f m/s vs 5/7 v0 = %.6f m/s (%+.3f %%)\n", mean_v,
              5.0 / 7.0 * v0, 100 * (mean_v / (5.0 / 7.0 * v0) - 1));
  CHECK(near_rel(mean_v, 5.0 / 7.0 * v0, 0.01));
  // Rolling without slipping: v = omega r.
  CHECK(near_rel(w.state().angular_velocity_rad_per_s[0].y * r, mean_v, 0.02));
}

TEST_CASE("free fall conserves kinetic plus gravitational energy", "[engine][collision]") {
  SceneDef s = free_space_scene();
  s.gravity_m_per_s2 = {0.0, 0.0, -9.81};
  s.particles = {sphere({0, 0, 1.0}, 0.005, {0.3, 0, 0})};
  World w(s);
  const double e0 = w.kinetic_energy_J() + w.gravitational_energy_J();
  w.run_until(0.2);
  const double e1 = w.kinetic_energy_J() + w.gravitational_energy_J();
  // Velocity Verlet is exact for a constant force up to round-off (~1e-16 per step, 1.3e5 steps).
  CHECK(std::abs(e1 - e0) <= 1e-10 * std::abs(e0));
  CHECK(w.state().position_m[0].z ==
        Approx(1.0 - 0.5 * 9.81 * w.time_s() * w.time_s()).epsilon(1e-12));
}

TEST_CASE("a sphere thrown from far off meets the cylinder and the floor, elastically",
          "[engine][collision][walls]") {
  // The force pass tests only the particles that were within a skin of the floor or the
  // cylinder when the list was built; this sphere starts 25 mm (12 skins) from both, so it is
  // judged far at the first build and must be taken up at a later one before it arrives. With
  // alpha = 0 and no friction every bounce is elastic: the speed returns to 1.414 m/s after each
  // (Hertz conserves energy; the Verlet error over a 7 us contact at 1 us is below 1e-4, the
  // bound is 1e-3). A missed wall would let the sphere leave the container.
  const double r = 0.005, cylinder = 0.050;
  SceneDef s;
  s.container.cylinder_radius_m = cylinder;
  s.gravity_m_per_s2 = {0.0, 0.0, 0.0};
  s.damping_alpha = 0.0;
  s.wall_friction = 0.0;
  s.particles = {sphere({0.020, 0.0, 0.030}, r, {1.0, 0.0, -1.0})};
  World w(s);
  int x_reversals = 0, z_reversals = 0;
  double deepest_m = 0.0;
  Vec3 previous = w.state().velocity_m_per_s[0];
  while (w.time_s() < 0.2) {
    w.step();
    const Vec3 x = w.state().position_m[0], v = w.state().velocity_m_per_s[0];
    x_reversals += (v.x > 0.0) != (previous.x > 0.0) ? 1 : 0;
    z_reversals += (v.z > 0.0) != (previous.z > 0.0) ? 1 : 0;
    deepest_m = std::max({deepest_m, r - x.z, std::hypot(x.x, x.y) + r - cylinder});
    previous = v;
  }
  INFO("x reversals " << x_reversals << ", z reversals " << z_reversals << ", deepest overlap "
                      << deepest_m << " m, builds " << w.state().neighbors.build_count);
  CHECK(x_reversals >= 2);  // 0.2 s at 1 m/s across a 90 mm span: at least two wall bounces
  CHECK(z_reversals == 1);  // and one off the floor (no gravity: then it rises for good)
  CHECK(deepest_m > 0.0);   // it did touch
  CHECK(deepest_m < 1e-4);  // Hertz overlap at 1 m/s, about 30 um; a missed wall gives cm
  CHECK(std::abs(norm(w.state().velocity_m_per_s[0]) - std::sqrt(2.0)) < 1e-3 * std::sqrt(2.0));
}
