// Moisture Model I (report chapter 5): the toroidal liquid bridge against independent results for
// equal spheres, the force table against the direct solve, the water distribution, and the law
// in the engine.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

#include "sim_core/liquid_bridge.hpp"
#include "sim_core/moisture.hpp"
#include "sim_core/world.hpp"
#include "tests/sim_core/fixtures.hpp"

using namespace wetbase::test;

namespace {

constexpr double kPi = std::numbers::pi;

// Willett et al. (2000, Langmuir 16, 9396), closed form for equal spheres fitted to numerical
// Laplace-Young solutions, perfectly wetting (theta = 0) coefficients:
//   F / (2 pi R gamma) = exp(f1 - f2 exp(f3 ln S+ + f4 ln^2 S+)),  S+ = S / sqrt(V / R)
// with S the half-separation and f1..f4 polynomials in ln(V / R^3).
double willett_force_star(double radius, double half_separation, double volume) {
  const double l = std::log(volume / (radius * radius * radius));
  const double f1 = -0.44507 - 0.1119 * l - 0.012101 * l * l - 0.0005 * l * l * l;
  const double f2 = 1.9222 - 0.0668 * l - 0.0013375 * l * l;
  const double f3 = 1.268 + 0.198 * l + 0.02232 * l * l + 0.0008585 * l * l * l;
  const double f4 = -0.010703 + 0.03345 * l + 0.0018574 * l * l;
  if (half_separation <= 0.0)
    return std::exp(f1);
  const double ls = std::log(half_separation / std::sqrt(volume / radius));
  return std::exp(f1 - f2 * std::exp(f3 * ls + f4 * ls * ls));
}

// Rabinovich et al. (2005, Langmuir 21, 10992), equal spheres, gap D = 2 s:
//   F = 2 pi R gamma cos(theta) / (1 + D / (2 d)),  d = (D/2)(-1 + sqrt(1 + 2 V / (pi R D^2)))
double rabinovich_force_star(double radius, double half_separation, double volume) {
  const double gap = 2.0 * half_separation;
  if (gap <= 0.0)
    return 1.0;
  return 1.0 / (1.0 + 1.0 / (-1.0 + std::sqrt(1.0 + 2.0 * volume / (kPi * radius * gap * gap))));
}

double toroid_force_star(double radius, double half_separation, double volume) {
  return bridge_force_direct_N(radius, half_separation, volume, 0.0, 1.0) / (2.0 * kPi * radius);
}

// Volume of the toroidal bridge by midpoint quadrature of pi rho(z)^2 - the sphere cap, as an
// independent check of the closed form (and of the report's eq 12 for theta = 0).
double toroid_volume_by_quadrature(double R, double s, double phi, double theta) {
  const BridgeShape b = bridge_shape(R, s, phi, theta);
  const double zc = s + R * (1.0 - std::cos(phi));
  const int n = 200000;
  double v = 0.0;
  for (int k = 0; k < n; ++k) {
    const double z = (k + 0.5) * zc / n;
    const double rho = b.meridian_radius_m + b.neck_radius_m -
                       std::sqrt(b.meridian_radius_m * b.meridian_radius_m - z * z);
    const double zs = z - s - R;  // height relative to the sphere centre (negative)
    const double sphere = z > s ? R * R - zs * zs : 0.0;
    v += kPi * (rho * rho - sphere) * zc / n;
  }
  return 2.0 * v;
}

// Eq 12 exactly as printed in the report (theta = 0).
double report_eq12_volume(double R, double s, double phi) {
  const BridgeShape b = bridge_shape(R, s, phi, 0.0);
  const double r1 = b.meridian_radius_m, r2 = b.neck_radius_m;
  return 2.0 * kPi * R *
         (r1 * r1 * ((1.0 + s / R) - (r1 + r2) / R * (0.5 * kPi - phi)) -
          s * s * (s / R + 3.0) / 3.0);
}

}  // namespace

TEST_CASE("Liquid bridge volume: closed form, quadrature and the report's eq 12 agree",
          "[engine][moisture][bridge]") {
  for (double phi : {0.05, 0.2, 0.5}) {
    for (double s : {0.0, 0.01, 0.05}) {
      const double v = bridge_volume_m3(1.0, s, phi, 0.0);
      // Quadrature with 2e5 midpoints: error ~ (zc/n)^2, far below 1e-6 relative.
      CHECK(v == Approx(toroid_volume_by_quadrature(1.0, s, phi, 0.0)).epsilon(1e-6));
      CHECK(v == Approx(report_eq12_volume(1.0, s, phi)).epsilon(1e-12));
      const double theta = 0.3;
      CHECK(bridge_volume_m3(1.0, s, phi, theta) ==
            Approx(toroid_volume_by_quadrature(1.0, s, phi, theta)).epsilon(1e-6));
    }
  }
  // Solving eq 12 for phi gives back the volume; the volume grows with phi at fixed s.
  const auto phi = half_filling_angle_rad(0.01, 1e-4, 2e-9, 0.0);
  REQUIRE(phi);
  CHECK(bridge_volume_m3(0.01, 1e-4, *phi, 0.0) == Approx(2e-9).epsilon(1e-9));
  CHECK(bridge_volume_m3(0.01, 1e-4, *phi * 1.01, 0.0) > 2e-9);
}

TEST_CASE("Liquid bridge force: eq 9 exactly from the bridge shape that holds the volume",
          "[engine][moisture][bridge]") {
  // The gorge method: surface tension around the neck plus the Laplace pressure
  // gamma (1/r1 - 1/r2) on its area, 2 pi gamma r2 + pi r2^2 gamma (1/r1 - 1/r2), which is
  // eq 9's pi gamma r2 (r1 + r2) / r1; r1 and r2 by eqs 10-11 written out here, at the phi
  // whose toroid holds the volume (the volume test above checks that toroid's volume).
  const double gamma = 0.0756;
  for (double theta : {0.0, 0.3}) {
    for (double v_star : {1e-4, 1e-3, 1e-2}) {
      for (double s_star : {0.0, 0.01, 0.03}) {
        const double R = 0.005, s = s_star * R, v = v_star * R * R * R;
        if (2.0 * s > lian_rupture_gap_m(v, theta))
          continue;
        const auto phi = half_filling_angle_rad(R, s, v, theta);
        REQUIRE(phi);
        CHECK(bridge_volume_m3(R, s, *phi, theta) == Approx(v).epsilon(1e-9));
        const double r1 = (s + R * (1.0 - std::cos(*phi))) / std::cos(*phi + theta);
        const double r2 = R * std::sin(*phi) - r1 * (1.0 - std::sin(*phi + theta));
        const double gorge = 2.0 * kPi * gamma * r2 + kPi * r2 * r2 * gamma * (1.0 / r1 - 1.0 / r2);
        INFO("theta " << theta << " V* " << v_star << " s/R " << s_star);
        CHECK(bridge_force_direct_N(R, s, v, theta, gamma) == Approx(gorge).epsilon(1e-12));
      }
    }
  }
}

TEST_CASE("Liquid bridge force: pendular-ring limit 2 pi gamma R cos(theta)",
          "[engine][moisture][bridge]") {
  // At contact the force tends to 2 pi gamma R cos(theta) as V -> 0; the toroid's leading
  // correction is of the order of the half-filling angle phi (here 0.03 to 0.09 rad).
  for (double theta : {0.0, 0.3}) {
    double previous_error = 1.0;
    for (double v_star : {1e-4, 1e-5, 1e-6}) {
      const double f =
          bridge_force_direct_N(1.0, 0.0, v_star, theta, 1.0) / (2.0 * kPi * std::cos(theta));
      const double phi = *half_filling_angle_rad(1.0, 0.0, v_star, theta);
      const double error = std::abs(f - 1.0);
      CHECK(error < phi);
      CHECK(error < previous_error);  // converges as the bridge shrinks
      previous_error = error;
    }
  }
}

TEST_CASE("Liquid bridge force against Willett (2000) and Rabinovich (2005)",
          "[engine][moisture][bridge]") {
  // Regression bounds, not derived ones: the toroidal meridian approximates the Laplace-Young
  // profile and Willett's and Rabinovich's forms are fits to it, none with an accuracy stated
  // here to derive a bound from. Measured (this code, up to half the rupture gap): the toroid
  // within 6.7 % of Willett for V/R^3 in [1e-3, 5e-2] and 10.7 % at 1e-4 (bounds 8 % and 12 %),
  // and within 14.9 % of Rabinovich (bound 15 %). The exact check of eq 9 is the test above.
  for (double v_star : {1e-4, 1e-3, 1e-2, 5e-2}) {
    const double rupture_half = 0.5 * lian_rupture_gap_m(v_star, 0.0);
    const double tol = v_star < 1e-3 ? 0.12 : 0.08;
    for (int k = 0; k <= 10; ++k) {
      const double s = rupture_half * k / 10.0;
      const double f = toroid_force_star(1.0, s, v_star);
      INFO("V* " << v_star << " s/S_cr " << k / 10.0 << " toroid " << f);
      CHECK(f == Approx(willett_force_star(1.0, s, v_star)).epsilon(tol));
      if (k <= 5 && k > 0)
        CHECK(f == Approx(rabinovich_force_star(1.0, s, v_star)).epsilon(0.15));
    }
  }
  // Force falls with separation and is zero beyond Lian's rupture gap (1 + theta/2) V^(1/3).
  const double v = 1e-2;
  for (double theta : {0.0, 0.4}) {
    const double gap = lian_rupture_gap_m(v, theta);
    CHECK(gap == Approx((1.0 + 0.5 * theta) * std::cbrt(v)));
    CHECK(bridge_force_direct_N(1.0, 0.499 * gap, v, theta, 1.0) > 0.0);
    CHECK(bridge_force_direct_N(1.0, 0.501 * gap, v, theta, 1.0) == 0.0);
    double last = 1e9;
    for (int k = 0; k <= 20; ++k) {
      const double f = bridge_force_direct_N(1.0, 0.5 * gap * k / 20.0, v, theta, 1.0);
      CHECK(f < last);
      last = f;
    }
  }
}

TEST_CASE("Liquid bridge table is within 0.5 % of the direct solve", "[engine][moisture][bridge]") {
  // A class5-like radius range (3.15 to 12.1 mm) and the report's kind of volumes.
  for (double volume : {5e-9, 4e-8}) {  // V/R^3 from 0.003 to 1.3
    const LiquidBridgeTable table(volume, 0.0, 3.15e-3, 12.1e-3);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    double worst = 0.0;
    for (int k = 0; k < 400; ++k) {
      const double s = unit(rng) * table.rupture_half_separation_m();
      const double r = 3.15e-3 + unit(rng) * (12.1e-3 - 3.15e-3);
      const double direct = bridge_force_direct_N(r, s, volume, 0.0, 1.0);
      worst = std::max(worst, std::abs(table.force_per_tension_m(s, r) / direct - 1.0));
    }
    INFO("volume " << volume << " worst relative error " << worst);
    CHECK(worst < 0.005);
  }
  // At a contact angle other than 0 and between unequal spheres (through the lanes' path,
  // which takes the Derjaguin radius of the two): the same bound against the direct solve at
  // that radius. (0.5 % is the table's accuracy target, not derived from its node spacing;
  // measured: 0.06 % above, 0.016 % here.)
  for (double theta : {0.0, 0.4}) {
    for (double volume : {5e-9, 4e-8}) {
      const LiquidBridgeTable table(volume, theta, 3.15e-3, 12.1e-3);
      std::mt19937_64 rng(11);
      std::uniform_real_distribution<double> unit(0.0, 1.0);
      double worst = 0.0;
      for (int k = 0; k < 400; ++k) {
        const double s = unit(rng) * 0.999 * table.rupture_half_separation_m();
        const double ra = 3.15e-3 + unit(rng) * (12.1e-3 - 3.15e-3);
        const double rb = 3.15e-3 + unit(rng) * (12.1e-3 - 3.15e-3);
        const double overlap = -2.0 * s;
        double lane = 0.0;
        table.gap_forces_N(1.0, &overlap, &ra, &rb, &lane, 1);
        const double direct =
            bridge_force_direct_N(derjaguin_radius_m(ra, rb), s, volume, theta, 1.0);
        worst = std::max(worst, std::abs(lane / direct - 1.0));
      }
      INFO("theta " << theta << " volume " << volume << " worst relative error " << worst);
      CHECK(worst < 0.005);
    }
  }
  // A bridge too large to be pendular is refused with the quantity named.
  CHECK_THROWS_WITH(LiquidBridgeTable(1e-3, 0.0, 0.005, 0.005),
                    Catch::Contains("beyond the pendular range"));
}

TEST_CASE("Water distribution: V_br N_b = V_w and S_cr consistent with V_br",
          "[engine][moisture][bridge]") {
  // A simple cubic lattice of 10 mm spheres 2 mm apart: 3 bonds per interior sphere along the
  // axes at gap 2 mm, the next shell (face diagonals) at gap 8.3 mm.
  std::vector<Vec3> x;
  std::vector<double> r;
  const int side = 6;
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j)
      for (int k = 0; k < side; ++k) {
        x.push_back({0.022 * i, 0.022 * j, 0.022 * k});
        r.push_back(0.010);
      }
  const std::size_t axis_pairs = 3 * side * side * (side - 1);
  CHECK(pairs_within_half_separation(x, r, 0.00099) == 0);
  CHECK(pairs_within_half_separation(x, r, 0.00101) == axis_pairs);
  CHECK(pairs_within_half_separation(x, r, 0.0041) == axis_pairs);
  // Water for bridges of (2 S)^3 with S between 1 and 4.15 mm over the axis pairs: S = 2.5 mm.
  const double v_br = std::pow(2 * 0.0025, 3);  // per bridge
  const BridgeDistribution d = distribute_water(x, r, v_br * static_cast<double>(axis_pairs), 0.0);
  CHECK(d.bridges == axis_pairs);
  CHECK(d.bridge_volume_m3 * static_cast<double>(d.bridges) ==
        Approx(d.water_volume_m3).epsilon(1e-12));
  CHECK(std::pow(2 * d.critical_half_separation_m, 3) == Approx(d.bridge_volume_m3).epsilon(1e-9));
  CHECK(d.critical_half_separation_m == Approx(0.0025).epsilon(1e-9));
  // Too little water to reach across the 2 mm gaps: no bridge can form.
  CHECK_THROWS_WITH(distribute_water(x, r, 1e-12 * static_cast<double>(axis_pairs), 0.0),
                    Catch::Contains("no two particles"));
  // Gravimetric moisture: 8 % of 1 kg of dry solids is 80 cm^3 of water.
  CHECK(water_volume_m3(0.08, 1.0) == Approx(8e-5));
  // Eq 13: 1 mm prototype, 10 mm DEM, water -> gamma* = 7.56 N/m.
  CHECK(scaled_surface_tension_N_per_m(kWaterSurfaceTensionNPerM, 0.010, 0.001) ==
        Approx(kReferenceSurfaceTensionNPerM));
}

TEST_CASE("Liquid bridges in the engine pull two spheres with the tabulated force",
          "[engine][moisture][bridge]") {
  // Two 10 mm spheres, 1 mm gap, gravity off: each feels the eq 9 force of the Derjaguin radius.
  SceneDef s = free_space_scene();
  s.particles = {sphere({0.0, 0.0, 0.0}, 0.010), sphere({0.021, 0.0, 0.0}, 0.010)};
  World w(s);
  const double volume = 2e-8, gamma = 7.56;
  w.set_moisture(liquid_bridge_law(gamma, volume, 0.0, 0.010, 0.010));
  w.refresh_forces();
  const double expected = bridge_force_direct_N(0.010, 0.0005, volume, 0.0, gamma);
  CHECK(w.state().force_N[0].x == Approx(expected).epsilon(0.005));
  CHECK(w.state().force_N[1].x == Approx(-expected).epsilon(0.005));
  CHECK(w.model().moisture_range_m == Approx(std::cbrt(volume)));
  // Beyond rupture the pair feels nothing.
  w.mutable_state().position_m[1].x = 0.020 + 1.01 * std::cbrt(volume);
  w.refresh_forces();  // rebuilds the neighbour list for the moved sphere
  CHECK(w.state().force_N[0].x == 0.0);
}

TEST_CASE("Liquid bridges: the batched gap forces equal force_N bit for bit",
          "[engine][moisture][bridge]") {
  // The pair pass evaluates the gap pairs of a batch in one vectorised call (the machine's
  // widest clone runs here). Random pairs over the whole gap range and past rupture, radii
  // inside and outside the table's range, and a one-size table, in batches of every length
  // up to the pair pass's 64 (so that the vector loops' remainders run too).
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const auto& [r_min, r_max] : {std::pair{0.00315, 0.0121}, std::pair{0.01, 0.01}}) {
    const LiquidBridgeMoisture law = liquid_bridge_law(7.56, 2e-8, 0.0, r_min, r_max);
    const double rupture_gap = 2.0 * law.table->rupture_half_separation_m();
    int compared = 0, beyond_rupture = 0, mismatched = 0;
    for (std::size_t count = 1; count <= 64; ++count) {
      std::vector<double> overlap(count), ra(count), rb(count), batched(count, -1.0);
      for (std::size_t l = 0; l < count; ++l) {
        overlap[l] = -1.2 * rupture_gap * unit(rng);
        if (overlap[l] == 0.0)
          overlap[l] = -1e-9;
        ra[l] = r_min * (0.8 + 0.4 * unit(rng)) + (r_max - r_min) * unit(rng);
        rb[l] = r_min * (0.8 + 0.4 * unit(rng)) + (r_max - r_min) * unit(rng);
      }
      law.gap_forces_N(overlap.data(), ra.data(), rb.data(), batched.data(), count);
      for (std::size_t l = 0; l < count; ++l) {
        const double scalar = law.force_N(overlap[l], ra[l], rb[l]);
        mismatched += batched[l] == scalar ? 0 : 1;
        beyond_rupture += scalar == 0.0 ? 1 : 0;
        ++compared;
      }
    }
    INFO("radii " << r_min << " to " << r_max << ": " << compared << " pairs");
    CHECK(mismatched == 0);
    CHECK(beyond_rupture > 0);             // the rupture cut was exercised ...
    CHECK(beyond_rupture < compared / 4);  // ... and most pairs hold a bridge
  }
}

TEST_CASE(
    "Liquid bridges: a touching pair takes the force of s = 0, cached per pair and renewed "
    "with the law",
    "[engine][moisture][bridge]") {
  // The contact force depends on the radii alone; World evaluates it at each list build
  // instead of at each step (NeighborList::moisture_contact_force_N).
  const LiquidBridgeMoisture small = liquid_bridge_law(7.56, 2e-8, 0.0, 0.004, 0.012);
  const LiquidBridgeMoisture large = liquid_bridge_law(7.56, 8e-8, 0.0, 0.004, 0.012);
  for (const double ra : {0.004, 0.0071, 0.012}) {
    for (const double rb : {0.004, 0.0093}) {
      const double at_contact = small.force_N(0.0, ra, rb);
      CHECK(small.contact_force_N(ra, rb) == at_contact);  // the same expression, bit for bit
      CHECK(small.force_N(1e-5, ra, rb) == at_contact);    // overlapping: still s = 0
      CHECK(at_contact > small.force_N(-1e-5, ra, rb));    // the force falls with the gap
    }
  }

  // Two 10 mm spheres overlapping by 0.1 mm, gravity off: the bridge adds its contact force to
  // the Hertz repulsion, and a new law replaces the cached value. The Hertz part is about
  // 1 kN, so the difference is good to about 1e-13 N; the margin is 1e-9 N.
  SceneDef s = free_space_scene();
  s.particles = {sphere({0.0, 0.0, 0.0}, 0.010), sphere({0.0199, 0.0, 0.0}, 0.010)};
  World w(s);
  w.refresh_forces();
  const double dry_x = w.state().force_N[0].x;
  REQUIRE(dry_x < -100.0);  // repelled (sphere 1 lies along +x)
  for (const LiquidBridgeMoisture* law : {&small, &large, &small}) {
    w.set_moisture(*law);
    w.refresh_forces();
    CHECK(w.state().force_N[0].x - dry_x ==
          Approx(law->contact_force_N(0.010, 0.010)).margin(1e-9));
  }
  // The two laws' contact forces differ by far more than the margin, so a stale cached value
  // would fail above (at contact the force falls with the bridge volume from the pendular-ring
  // limit 2 pi gamma R: 0.398 N for 2e-8 m^3, 0.367 N for 8e-8 m^3).
  CHECK(small.contact_force_N(0.010, 0.010) - large.contact_force_N(0.010, 0.010) > 0.01);
}
