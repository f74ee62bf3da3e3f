// Instability is stopped with a message that names the time, the worst contact and a stable step.
#include <catch2/catch.hpp>

#include "tests/sim_core/fixtures.hpp"

using namespace wetbase::test;

TEST_CASE("a too-large explicit step stops the run with a useful message", "[health]") {
  const double r = 0.005;
  SceneDef s = free_space_scene();
  s.particles = {sphere({0, 0, 0}, r, {1, 0, 0}), sphere({2 * r + 1e-4, 0, 0}, r, {-1, 0, 0})};
  s.time_step_s = 1e-4;  // t_c at 2 m/s is ~ 4.3e-5 s: less than one step per collision
  s.health.check_interval_steps = 1;
  // Far beyond the stable range: refused before it runs (stability limit ~12x the automatic
  // step), naming the field, the largest accepted step and the automatic one.
  CHECK_THROWS_WITH(World(s),
                    Catch::Contains("time_step_s") && Catch::Contains("5x the automatic"));
  // Accepted (4.5x) but met by a 500 m/s impact the step was not designed for (t_c shrinks as
  // v^(-1/5), so the step is 0.75 t_c there, beyond the stable 0.6 t_c): the health check stops
  // the run with the time, the worst contact and a step to try.
  s.particles[0].velocity_m_per_s = {250, 0, 0};
  s.particles[1].velocity_m_per_s = {-250, 0, 0};
  s.health.max_speed_m_per_s = 1000.0;
  s.time_step_s = 0.0;
  s.time_step_s = 4.5 * World(s).time_step_s();
  World w(s);
  REQUIRE(w.model().stable_step.time_step_s < 2e-6);
  try {
    w.run_steps(100);
    FAIL("expected a SimulationError");
  } catch (const SimulationError& e) {
    const std::string msg = e.what();
    INFO(msg);
    CHECK(msg.find("particles 0 and 1") != std::string::npos);
    CHECK(msg.find("at t = ") != std::string::npos);
    CHECK(msg.find("try ") != std::string::npos);
  }
}

TEST_CASE("the automatic step keeps a violent impact stable", "[health]") {
  const double r = 0.005;
  SceneDef s = free_space_scene();
  s.particles = {sphere({0, 0, 0}, r, {5, 0, 0}), sphere({2 * r + 1e-4, 0, 0}, r, {-5, 0, 0})};
  s.design_impact_speed_m_per_s = 10.0;
  s.health.check_interval_steps = 1;
  World w(s);
  CHECK_NOTHROW(w.run_until(5e-4));
  CHECK(w.last_health().max_overlap_fraction < 0.1);
}

TEST_CASE("a scene that starts deeply overlapped is rejected at load time", "[health]") {
  SceneDef s = free_space_scene();
  s.particles = {sphere({0, 0, 0}, 0.005), sphere({0.008, 0, 0}, 0.005)};  // 40 % overlap
  CHECK_THROWS_WITH(World(s), Catch::Contains("particles 0 and 1"));
}

TEST_CASE("scene validation names the field and the allowed range", "[health]") {
  SceneDef s = free_space_scene();
  s.particles = {sphere({0, 0, 0}, -0.005)};
  CHECK_THROWS_WITH(World(s), Catch::Contains("particles[0].radius_m") && Catch::Contains("> 0"));
  s.particles = {sphere({0, 0, std::nan("")}, 0.005)};
  CHECK_THROWS_WITH(World(s), Catch::Contains("particles[0].position_m"));
  s.particles = {sphere({0, 0, 0}, 0.005)};
  s.damping_alpha = -1;
  CHECK_THROWS_WITH(World(s), Catch::Contains("damping_alpha") && Catch::Contains("[0, 2]"));
}
