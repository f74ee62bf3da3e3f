// Moisture laws: force against separation, cutoff, and the engine's use of them.
#include <catch2/catch.hpp>
#include <numbers>

#include "tests/sim_core/fixtures.hpp"

using namespace wetbase::test;

TEST_CASE("exponential (PFC) law: F_max in contact, exponential decay, cutoff at 2 S_cr",
          "[engine][moisture]") {
  const ExponentialMoisture law{0.02, 0.005, 0.0005};  // 20 mN, R_m 5 mm, S_cr 0.5 mm
  CHECK(law.force_N(1e-6, 0.005, 0.005) == 0.02);
  CHECK(law.force_N(0.0, 0.005, 0.005) == Approx(0.02).epsilon(1e-15));
  for (double gap : {1e-4, 5e-4, 9.99e-4}) {
    // Memo eq 10 with delta_n = -gap.
    CHECK(law.force_N(-gap, 0.005, 0.005) == Approx(0.02 * std::exp(-gap / 0.01)).epsilon(1e-14));
  }
  CHECK(law.force_N(-1e-3, 0.005, 0.005) > 0.0);        // -2 S_cr <= delta_n: still attracting
  CHECK(law.force_N(-1.0001e-3, 0.005, 0.005) == 0.0);  // beyond 2 S_cr: ruptured
  CHECK(law.max_range_m(0.01) == 1e-3);
}

TEST_CASE("exponential law: R_m left at 0 is the particles' volume-averaged radius",
          "[engine][moisture]") {
  // Two spheres of 4 and 8 mm, 0.5 mm apart: sum r^4 / sum r^3 = (4^4 + 8^4) / (4^3 + 8^3) mm
  // = 4352 / 576 mm = 7.5556 mm, the PFC scripts' am_volrad (report Fig 106).
  const double r1 = 0.004, r2 = 0.008, gap = 0.5e-3;
  const double volrad = (std::pow(r1, 4) + std::pow(r2, 4)) / (std::pow(r1, 3) + std::pow(r2, 3));
  CHECK(volrad == Approx(4352.0 / 576.0 * 1e-3).epsilon(1e-14));
  SceneDef s = free_space_scene();
  s.particles = {sphere({0, 0, 0}, r1), sphere({r1 + r2 + gap, 0, 0}, r2)};
  s.moisture = ExponentialMoisture{0.2251, 0.0, 1.0647e-3};  // report Fig 106's F_max, S_cr
  World w(s);
  const auto& law = std::get<ExponentialMoisture>(w.model().scene.moisture);
  CHECK(law.bulk_radius_m == Approx(volrad).epsilon(1e-14));
  CHECK(law.bulk_radius_m == Approx(volume_averaged_radius_m({r1, r2})).epsilon(0));
  // The force across the gap uses it: F_max exp(-gap / (2 R_m)).
  CHECK(w.state().force_N[0].x == Approx(0.2251 * std::exp(-gap / (2 * volrad))).epsilon(1e-12));
  // An explicit R_m is kept, also when set after construction.
  w.set_moisture(ExponentialMoisture{0.2251, 0.005, 1.0647e-3});
  CHECK(std::get<ExponentialMoisture>(w.model().scene.moisture).bulk_radius_m == 0.005);
  w.set_moisture(ExponentialMoisture{0.2251, 0.0, 1.0647e-3});
  CHECK(std::get<ExponentialMoisture>(w.model().scene.moisture).bulk_radius_m ==
        Approx(volrad).epsilon(1e-14));
  // A negative R_m is refused with the field and the range.
  s.moisture = ExponentialMoisture{0.2251, -0.001, 1.0647e-3};
  CHECK_THROWS_WITH(
      World(s), Catch::Contains("moisture.bulk_radius_m") && Catch::Contains(">= 0 and finite"));
}

TEST_CASE("suction law: F_max = tau pi R0^2, exp(-s / R0), rupture at 2 s = R0",
          "[engine][moisture]") {
  const SuctionMoisture law{114e3};  // report's 114 kPa model suction
  const double r1 = 0.004, r2 = 0.006, r0 = 0.005;
  const double f_max = 114e3 * std::numbers::pi * r0 * r0;
  CHECK(law.force_N(1e-6, r1, r2) == Approx(f_max).epsilon(1e-14));
  for (double s : {1e-4, 1e-3, 2.4e-3}) {  // half-separation s, gap 2 s
    CHECK(law.force_N(-2 * s, r1, r2) == Approx(f_max * std::exp(-s / r0)).epsilon(1e-14));
  }
  CHECK(law.force_N(-0.999 * r0, r1, r2) > 0.0);
  CHECK(law.force_N(-r0, r1, r2) == 0.0);
  CHECK(law.max_range_m(0.012) == 0.012);
}

TEST_CASE("the engine applies the moisture force across a gap and only within range",
          "[engine][moisture]") {
  const double r = 0.005;
  for (double gap : {0.5e-3, 4.9e-3, 5.1e-3}) {
    SceneDef s = free_space_scene();
    s.moisture = SuctionMoisture{50e3};
    s.particles = {sphere({0, 0, 0}, r), sphere({2 * r + gap, 0, 0}, r)};
    World w(s);
    const double expected = SuctionMoisture{50e3}.force_N(-gap, r, r);
    INFO("gap " << gap);
    // Force on particle 0 points to particle 1 (+x): attraction.
    CHECK(w.state().force_N[0].x == Approx(expected).epsilon(1e-12).margin(1e-15));
    CHECK(w.state().force_N[1].x == Approx(-expected).epsilon(1e-12).margin(1e-15));
  }
}

TEST_CASE("a dry scene carries no moisture range in its neighbour list", "[engine][moisture]") {
  SceneDef s = free_space_scene();
  // 3 mm gap: beyond the dry skin (0.4 x 5 mm = 2 mm), inside the suction range (R0 = 5 mm).
  s.particles = {sphere({0, 0, 0}, 0.005), sphere({0.013, 0, 0}, 0.005)};
  World dry(s);
  CHECK(dry.model().moisture_range_m == 0.0);
  CHECK(dry.state().neighbors.listed_gap_m == Approx(dry.model().skin_m));
  CHECK(dry.state().neighbors.size() == 0);
  s.moisture = SuctionMoisture{1e3};
  World wet(s);
  CHECK(wet.model().moisture_range_m == 0.005);
  CHECK(wet.state().neighbors.size() == 1);
}
