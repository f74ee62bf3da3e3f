// Instability is stopped with a message that names the time, the worst contact and a stable step.
#include <catch2/catch.hpp>

#include "tests/sim_core/fixtures.hpp"

using namespace wetbase::test;

TEST_CASE("a too-large explicit step stops the run with a useful message", "[engine][health]") {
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

TEST_CASE("the automatic step keeps a violent impact stable", "[engine][health]") {
  const double r = 0.005;
  SceneDef s = free_space_scene();
  s.particles = {sphere({0, 0, 0}, r, {5, 0, 0}), sphere({2 * r + 1e-4, 0, 0}, r, {-5, 0, 0})};
  s.design_impact_speed_m_per_s = 10.0;
  s.health.check_interval_steps = 1;
  World w(s);
  CHECK_NOTHROW(w.run_until(5e-4));
  CHECK(w.last_health().max_overlap_fraction < 0.1);
}

TEST_CASE("a scene that starts deeply overlapped is rejected at load time", "[engine][health]") {
  SceneDef s = free_space_scene();
  s.particles = {sphere({0, 0, 0}, 0.005), sphere({0.008, 0, 0}, 0.005)};  // 40 % overlap
  CHECK_THROWS_WITH(World(s), Catch::Contains("particles 0 and 1"));
}

TEST_CASE("scene validation names the field and the allowed range", "[engine][health]") {
  SceneDef s = free_space_scene();
  s.particles = {sphere({0, 0, 0}, -0.005)};
  CHECK_THROWS_WITH(World(s), Catch::Contains("particles[0].radius_m") && Catch::Contains("> 0"));
  s.particles = {sphere({0, 0, std::nan("")}, 0.005)};
  CHECK_THROWS_WITH(World(s), Catch::Contains("particles[0].position_m"));
  s.particles = {sphere({0, 0, 0}, 0.005)};
  s.damping_alpha = -1;
  CHECK_THROWS_WITH(World(s), Catch::Contains("damping_alpha") && Catch::Contains("[0, 2]"));
}

// The health check scans each thread's block of particles and pairs on its own thread and
// merges what the blocks found in block order (World::check_health): its diagnosis must be the
// one pass over everything would give, whatever the thread count. A row of 100 spheres 62.5 mm
// apart, with two pairs overlapping by exactly the same fraction (the centres' differences are
// powers of two, so both distances round alike), one among the first particles and one among
// the last, in the other thread's block.
TEST_CASE("the health check names the same worst contact on one thread and two",
          "[engine][health]") {
  const double r = 0.005;
  const auto row = [&](int threads, bool first_pair_overlaps) {
    SceneDef s = free_space_scene();
    s.threads = threads;
    for (int i = 0; i < 100; ++i)
      s.particles.push_back(sphere({0.0625 * i, 0, 0}, r));
    // 0.0078125 m apart: an overlap of 0.0021875 m, 43.75 % of the radius (the limit is 10 %).
    if (first_pair_overlaps)
      s.particles[1].position_m.x = s.particles[0].position_m.x + 0.0078125;
    s.particles[99].position_m.x = s.particles[98].position_m.x + 0.0078125;
    return s;
  };
  for (bool both : {true, false}) {
    const std::string expected = both ? "particles 0 and 1" : "particles 98 and 99";
    for (int threads : {1, 2}) {
      INFO("threads " << threads << ", first pair overlapping " << both);
      CHECK_THROWS_WITH(World(row(threads, both)),
                        Catch::Contains(expected) && Catch::Contains("43.75 %"));
    }
  }
  // Below the limit the check reports the worst contact without stopping: the same on both.
  SceneDef slight = row(1, true);
  slight.particles[1].position_m.x = slight.particles[0].position_m.x + 0.0096;
  slight.particles[99].position_m.x = slight.particles[98].position_m.x + 0.00975;
  const World one(slight);
  slight.threads = 2;
  const World two(slight);
  REQUIRE(two.thread_block_begin().size() == 3);
  CHECK(two.thread_block_begin()[1] <= 98);  // the second pair is in the second block
  CHECK(one.last_health().worst_contact == "particles 0 and 1");
  CHECK(two.last_health().worst_contact == one.last_health().worst_contact);
  CHECK(two.last_health().max_overlap_fraction == one.last_health().max_overlap_fraction);
  CHECK(one.last_health().max_overlap_fraction == Approx(0.08).epsilon(1e-9));  // 0.4 mm of 5 mm
}
