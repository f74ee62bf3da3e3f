// Numerical stability on stiff and extreme cases (issue [accuracy]): the automatic step keeps
// them stable, a step that is too large stops the run with the health message, and a closed
// undamped frictionless bed conserves energy with an error that scales as dt^2.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "sim_core/moisture.hpp"
#include "sim_core/virtual_tests/generate.hpp"
#include "tests/sim_core/fixtures.hpp"

using namespace wetbase::test;

namespace {

struct Pair {
  const char* name;
  Material a, b;
  double radius_a_m, radius_b_m;
};

// Head-on collision of two spheres in free space, alpha 0, frictionless.
SceneDef collision(const Pair& p, double speed_m_per_s) {
  SceneDef s = free_space_scene();
  s.materials = {p.a, p.b};
  s.damping_alpha = 0.0;
  s.particle_friction = 0.0;
  const double gap = 1e-5;
  s.particles = {sphere({0, 0, 0}, p.radius_a_m, {0.5 * speed_m_per_s, 0, 0}),
                 sphere({p.radius_a_m + p.radius_b_m + gap, 0, 0}, p.radius_b_m,
                        {-0.5 * speed_m_per_s, 0, 0})};
  s.particles[1].material = 1;
  s.health.check_interval_steps = 1;
  return s;
}

const Pair kPairs[] = {
    {"granite-granite 10 mm", kGranite, kGranite, 0.005, 0.005},
    {"steel-steel 10 mm (E 210 GPa)", kSteel, kSteel, 0.005, 0.005},
    {"granite on steel", kGranite, kSteel, 0.005, 0.005},
    {"1 mm among 22 mm (size ratio 22)", kGranite, kGranite, 0.0005, 0.011},
    {"DCP tip: 1 mm steel sphere on 10 mm granite", kSteel, kGranite, 0.0005, 0.005},
};

// `count` granite spheres of 10 mm (+/- 10 %) suspended loosely in a 60 mm cylinder.
SceneDef small_drop(std::uint32_t count, std::uint64_t seed) {
  SceneDef s;
  s.container.cylinder_radius_m = 0.03;
  GenerateDef gen;
  gen.cylinder_radius_m = 0.03;
  gen.classes = {{1.0, 0.005, 0.1, 0}};
  gen.count = count;
  gen.solid_fraction = 0.3;
  std::mt19937_64 rng(seed);
  s.particles = generate_in_cylinder(gen, rng).particles;
  return s;
}

}  // namespace

TEST_CASE("The automatic step keeps stiff, small and fast contacts stable", "[engine][stability]") {
  for (const Pair& p : kPairs) {
    // 2 m/s is the design speed of the automatic step; 10 m/s is five times it (the step is
    // not told). Without damping the collision must give back its kinetic energy: the Verlet
    // error is ~(dt / t_c)^2 with >= 20 steps per contact (bound 1e-3), and t_c shrinks as
    // v^(-1/5), to 14 steps at 10 m/s (bound 3e-3; measured up to 1.1e-3, steel on steel).
    for (double speed : {2.0, 10.0}) {
      World w(collision(p, speed));
      const double e0 = w.kinetic_energy_J();
      INFO(p.name << " at " << speed << " m/s, dt " << w.time_step_s());
      double max_overlap = 0.0;
      for (int k = 0; k < 200000 && w.state().position_m[1].x - w.state().position_m[0].x <
                                        p.radius_a_m + p.radius_b_m + 2e-5;
           ++k) {
        REQUIRE_NOTHROW(w.run_steps(1));
        max_overlap = std::max(max_overlap, w.last_health().max_overlap_fraction);
      }
      CHECK(w.kinetic_energy_J() == Approx(e0).epsilon(speed > 2.0 ? 3e-3 : 1e-3));
      CHECK(max_overlap < 0.1);
      CHECK(max_overlap > 0.0);  // they did collide
    }
    // A step as long as the contact itself (25x the automatic one, which is at most t_c / 20)
    // is refused at load, naming the field and the largest accepted step.
    SceneDef s = collision(p, 2.0);
    s.time_step_s = 25.0 * World(s).time_step_s();
    INFO(p.name << ", explicit dt " << s.time_step_s);
    CHECK_THROWS_WITH(World(s), Catch::Contains("time_step_s") && Catch::Contains("5x"));
  }
}

TEST_CASE("Extreme moisture and friction stay finite on a settling bed", "[engine][stability]") {
  // 60 granite spheres dropped into a 60 mm cylinder with suction 10x the report's largest
  // (2500 kPa) at friction 0, 1 and 0.4, and liquid bridges at 20 % moisture: no health stop,
  // overlaps below 10 %, and no particle faster than the moisture force can make it (2500 kPa
  // pulls two spheres together at up to sqrt(3 tau / rho) = 53 m/s, a physical speed that the
  // health check allows for; the drop alone reaches 1 m/s).
  for (int variant = 0; variant < 4; ++variant) {
    SceneDef s = small_drop(60, 3);
    if (variant < 3) {
      s.moisture = SuctionMoisture{2500e3};
      s.particle_friction = variant == 0 ? 0.0 : (variant == 1 ? 1.0 : 0.4);
    }
    World w(s);
    if (variant == 3) {
      BridgeDistribution d;
      LiquidBridgeSpec spec;
      spec.moisture_fraction = 0.20;
      w.set_moisture(
          liquid_bridge_law(spec, w.state().position_m, w.model().radius_m, w.model().mass_kg, d));
      INFO("bridges " << d.bridges << ", V_br " << d.bridge_volume_m3);
      CHECK(d.bridges > 0);
    }
    INFO("variant " << variant);
    CHECK_NOTHROW(w.run_until(0.15));
    CHECK(w.last_health().max_overlap_fraction < 0.1);
    double fastest = 0.0;
    for (const Vec3& v : w.state().velocity_m_per_s)
      fastest = std::max(fastest, std::sqrt(norm_sq(v)));
    CHECK(std::isfinite(w.kinetic_energy_J()));
    CHECK(fastest < std::max(2.0, w.model().moisture_speed_bound_m_per_s));
  }
  // 0 % moisture is not a liquid-bridge scene: refused with the range.
  LiquidBridgeSpec dry;
  dry.moisture_fraction = 0.0;
  BridgeDistribution d;
  const std::vector<Vec3> x = {{0, 0, 0}, {0.0101, 0, 0}};
  const std::vector<double> r = {0.005, 0.005}, m = {1e-3, 1e-3};
  CHECK_THROWS_WITH(liquid_bridge_law(dry, x, r, m, d), Catch::Contains("(0, 100] %"));
}

TEST_CASE("A particle starting 10 % overlapped is pushed apart without blow-up",
          "[engine][stability]") {
  // 10 % of the radius is the health limit; at load the scene is accepted (the check is
  // "more than 10 %"), and the pair separates with the energy the overlap stored, no more. The
  // release is violent, each sphere leaves at 40 m/s (an 80 m/s impact run backwards, 40x the
  // step's design speed), so the Verlet error (dt / t_c)^2 is larger than in a design impact:
  // measured 0.7 %, bound 1.5 %.
  SceneDef s = free_space_scene();
  s.damping_alpha = 0.0;
  s.particles = {sphere({0, 0, 0}, 0.005), sphere({0.0095 + 1e-7, 0, 0}, 0.005)};
  World w(s);
  const double stored = w.elastic_energy_J();
  REQUIRE(stored > 0.0);
  CHECK_NOTHROW(w.run_until(2e-4));
  CHECK(w.elastic_energy_J() == 0.0);
  CHECK(w.kinetic_energy_J() == Approx(stored).epsilon(0.015));
}

TEST_CASE("Energy of a closed undamped frictionless bed: bounded error scaling as dt^2",
          "[engine][stability][energy]") {
  // 80 spheres falling into a cylinder (closed by gravity: none climbs back to its start),
  // alpha 0, mu 0 everywhere: kinetic + gravitational + Hertz potential is conserved up to the
  // integrator's error. Measured over the first 0.03 s (the first impacts on the floor and
  // each other; later the trajectories of different steps part ways and the largest excursion
  // becomes a matter of which collisions happen), sampled every 10 steps, relative to the
  // largest kinetic energy. Velocity Verlet is second order: the error should fall 4x per
  // halving of dt once dt is in the asymptotic range (below half the automatic step).
  struct Result {
    double error, steps;
  };
  const auto max_error = [](double dt_fraction) {
    SceneDef s = small_drop(80, 11);
    s.damping_alpha = 0.0;
    s.particle_friction = 0.0;
    s.wall_friction = 0.0;
    s.time_step_s = dt_fraction * World(s).time_step_s();
    World w(s);
    const auto total = [&] {
      return w.kinetic_energy_J() + w.gravitational_energy_J() + w.elastic_energy_J();
    };
    const double e0 = total();
    double worst = 0.0, kinetic = 0.0;
    const auto steps = static_cast<std::uint64_t>(std::llround(0.03 / w.time_step_s()));
    for (std::uint64_t k = 0; k < steps; k += 10) {
      w.run_steps(10);
      worst = std::max(worst, std::abs(total() - e0));
      kinetic = std::max(kinetic, w.kinetic_energy_J());
    }
    return Result{worst / kinetic, static_cast<double>(steps)};
  };
  const Result automatic = max_error(1.0), half = max_error(0.5), quarter = max_error(0.25),
               eighth = max_error(0.125);
  const double slope1 = std::log2(half.error / quarter.error);
  const double slope2 = std::log2(quarter.error / eighth.error);
  INFO("relative energy error " << automatic.error << ", " << half.error << ", " << quarter.error
                                << ", " << eighth.error << "; slopes " << slope1 << ", " << slope2
                                << "; finest run " << eighth.steps << " steps");
  CHECK(eighth.steps > 1e5);
  CHECK(automatic.error < 1e-4);  // measured 2e-5
  CHECK(slope1 > 1.6);            // 2 +/- 0.4: the excursions are single sampled events
  CHECK(slope1 < 2.4);
  CHECK(slope2 > 1.6);
  CHECK(slope2 < 2.4);
}
