// Contact geometry of the container and the moving bodies against analytic distances.
#include <catch2/catch.hpp>
#include <numbers>

#include "sim_core/rigid_bodies.hpp"
#include "tests/sim_core/fixtures.hpp"

using namespace wetbase::test;

TEST_CASE("disc contacts on face, rim, outer and inner side", "[engine][geometry]") {
  BodyDef d;
  d.outer_radius_m = 0.1;
  d.inner_radius_m = 0.02;
  d.thickness_m = 0.02;
  const double z = 0.5, r = 0.005;
  // Below the bottom face: overlap 1 mm, normal up into the disc.
  SurfaceContact s = body_contact(d, z, {0.05, 0, z - 0.004}, r, 0);
  CHECK(s.overlap_m == Approx(0.001));
  CHECK(s.normal.z == Approx(1.0));
  // Above the top face.
  s = body_contact(d, z, {0.05, 0.0, z + 0.02 + 0.004}, r, 0);
  CHECK(s.overlap_m == Approx(0.001));
  CHECK(s.normal.z == Approx(-1.0));
  // Outer side at mid-height.
  s = body_contact(d, z, {0, 0.104, z + 0.01}, r, 0);
  CHECK(s.overlap_m == Approx(0.001));
  CHECK(s.normal.y == Approx(-1.0));
  // Inner side (inside the hole).
  s = body_contact(d, z, {0.016, 0, z + 0.01}, r, 0);
  CHECK(s.overlap_m == Approx(0.001));
  CHECK(s.normal.x == Approx(1.0));
  // Outer bottom rim, diagonal: distance to the edge point is 4 mm.
  const double q = 0.004 / std::sqrt(2.0);
  s = body_contact(d, z, {0.1 + q, 0, z - q}, r, 0);
  CHECK(s.overlap_m == Approx(0.001));
  CHECK(s.normal.x == Approx(-1 / std::sqrt(2.0)));
  CHECK(s.normal.z == Approx(1 / std::sqrt(2.0)));
  CHECK(std::isinf(s.surface_radius_m));
  // Far away: culled.
  CHECK(body_contact(d, z, {0.3, 0, z}, r, 0).overlap_m < -1.0);
}

TEST_CASE("cone-rod contacts on tip sphere, flank and rod", "[engine][geometry]") {
  BodyDef c;
  c.shape = BodyShape::kConeRod;
  c.rod_radius_m = 0.01;
  c.cone_apex_angle_deg = 60;
  c.tip_radius_m = 0.001;
  const double tip_z = 0.1, r = 0.004;
  // Straight below the tip: 1 mm overlap with the tip sphere, which sets the Hertz radius.
  SurfaceContact s = body_contact(c, tip_z, {0, 0, tip_z - 0.003}, r, 0);
  CHECK(s.overlap_m == Approx(0.001));
  CHECK(s.normal.z == Approx(1.0));
  CHECK(s.surface_radius_m == Approx(0.001));
  // Against the flank: a point at distance 3 mm along the flank's outward normal.
  // Half-angle 30 deg; the flank normal in the meridian plane is (cos 30, -sin 30).
  const double a = std::numbers::pi / 6;
  const double apex_h = 0.001 - 0.001 / std::sin(a);  // virtual apex below the tip centre
  const double h_on_flank = 0.01;                     // a point on the flank at this height
  const double rho_on_flank = (h_on_flank - apex_h) * std::tan(a);
  const Vec3 center{rho_on_flank + 0.003 * std::cos(a), 0,
                    tip_z + h_on_flank - 0.003 * std::sin(a)};
  s = body_contact(c, tip_z, center, r, 0);
  CHECK(s.overlap_m == Approx(0.001));
  CHECK(s.normal.x == Approx(-std::cos(a)));
  CHECK(s.normal.z == Approx(std::sin(a)));
  CHECK(std::isinf(s.surface_radius_m));
  // Against the rod side, well above the cone.
  s = body_contact(c, tip_z, {0, -0.013, tip_z + 0.1}, r, 0);
  CHECK(s.overlap_m == Approx(0.001));
  CHECK(s.normal.y == Approx(1.0));
}

TEST_CASE("container floor and cylinder wall", "[engine][geometry]") {
  ContainerDef box;
  box.cylinder_radius_m = 0.13;
  SurfaceContact s = floor_contact(box, {0, 0, 0.004}, 0.005);
  CHECK(s.overlap_m == Approx(0.001));
  s = cylinder_contact(box, {0.0, 0.126, 0.1}, 0.005);
  CHECK(s.overlap_m == Approx(0.001));
  CHECK(s.normal.y == Approx(1.0));
}

TEST_CASE("a body falls freely, then carries its load history", "[engine][geometry][bodies]") {
  SceneDef s = free_space_scene();
  s.gravity_m_per_s2 = {0, 0, -9.81};
  s.particles = {sphere({5, 5, 5}, 0.005)};  // far from the body
  BodyDef plate;
  plate.name = "plate";
  plate.mass_kg = 15.0;
  plate.reference_z_m = 1.0;
  plate.load = {{0.0, 0.0}, {0.02, 150.0}, {0.04, 0.0}};
  s.bodies = {plate};
  s.time_step_s = 2e-6;  // within 5x the automatic step; the load's corners fall on steps
  World w(s);
  w.run_steps(20000);  // 0.04 s
  // Velocity Verlet integrates the piecewise-linear force exactly up to O(dt^2):
  // z = z0 - g t^2 / 2 - (impulse history of the triangle) / m.
  const double t = 0.04;
  const double g_drop = 0.5 * 9.81 * t * t;
  // Triangle load of peak P over T = 0.04: its double time integral at t = T is P T^2 / 4
  // (symmetric triangle: integral of (T - s) F(s) ds = P T^2 / 4).
  const double load_drop = 150.0 * t * t / 4.0 / 15.0;
  CHECK(w.state().bodies[0].z_m == Approx(1.0 - g_drop - load_drop).epsilon(1e-6));
  CHECK(body_load_N(w.model().scene.bodies[0], 0.01) == Approx(75.0));
  CHECK(body_load_N(w.model().scene.bodies[0], 0.05) == 0.0);
}

TEST_CASE("a body meets the particles below it however it comes down",
          "[engine][geometry][bodies]") {
  // The force pass visits only the particles listed as near the lowest body, and lists them
  // again when a body has gone half a skin below where they were listed. Three granite spheres
  // (r = 5 mm, tops at 0, -0.4 and -0.8 mm: several skins of 0.25 mm apart) lie apart in free
  // space under a held steel disc, first parked 10 m up (nothing is listed). Each sphere's only
  // force is the disc's, so each must feel it from the step the disc's face passes its top.
  const double r = 0.005;
  const double tops_m[] = {0.0, -0.0004, -0.0008};
  SceneDef s = free_space_scene();
  s.particles = {sphere({0, 0, tops_m[0] - r}, r), sphere({0.02, 0, tops_m[1] - r}, r),
                 sphere({-0.02, 0, tops_m[2] - r}, r)};
  BodyDef disc;
  disc.name = "disc";
  disc.outer_radius_m = 0.05;
  disc.thickness_m = 0.01;
  disc.mass_kg = 1.0;
  disc.reference_z_m = 10.0;
  disc.held = true;
  s.bodies = {disc};
  s.time_step_s = 1e-6;
  World w(s);
  w.run_steps(10);
  REQUIRE(w.state().bodies[0].contact_force_z_N == 0.0);

  SECTION("put down onto the top sphere") {
    // As a procedure places a plate: the disc moves 10 m in one assignment, overlapping the
    // top sphere by d. The spheres are at rest, so the next step's force is k_n d^1.5 (Hertz,
    // no dashpot term), k_n = 4/3 sqrt(r) E_eff for a sphere on a flat face.
    const double d = 1e-5;
    w.mutable_state().bodies[0].z_m = tops_m[0] - d;
    w.step();
    const double k_n =
        4.0 / 3.0 * std::sqrt(r) * mix_materials(kGranite, kSteel).effective_youngs_modulus_Pa;
    // 1e-6: in the step the sphere moves by F dt^2 / 2m, 1e-7 of d, before the force.
    CHECK(w.state().bodies[0].contact_force_z_N == Approx(k_n * std::pow(d, 1.5)).epsilon(1e-6));
    CHECK(w.state().force_N[0].z < 0.0);
    CHECK(w.state().force_N[1].z == 0.0);  // the others lie below the face
    CHECK(w.state().force_N[2].z == 0.0);
  }
  SECTION("lowered at 1 m/s") {
    // 1 um a step from 2 mm above the top: the face passes top k at step (z0 - top_k) / 1 um
    // of the descent, after the list has gone stale several times.
    const double z0 = 0.002, speed = 1.0;
    w.mutable_state().bodies[0].z_m = z0;
    w.mutable_state().bodies[0].velocity_z_m_per_s = -speed;
    int first_touch[3] = {-1, -1, -1};
    for (int k = 1; k <= 3000; ++k) {
      w.step();
      for (int i = 0; i < 3; ++i) {
        if (first_touch[i] < 0 && w.state().force_N[i].z < 0.0)
          first_touch[i] = k;
      }
    }
    for (int i = 0; i < 3; ++i) {
      INFO("sphere " << i);
      const double expected_step = (z0 - tops_m[i]) / (speed * s.time_step_s);
      // One step either way: the face and the top coincide at a step boundary, and their
      // positions carry round-off of 1e-16 m against a 1e-6 m step.
      CHECK(std::abs(first_touch[i] - expected_step) <= 1.0);
    }
  }
}
