// The virtual LWD and DCP procedures: load histories, eq 3, the settle and phase-end logic,
// solid fraction, the specimen cache and resumption.
#include <catch2/catch.hpp>
#include <filesystem>
#include <numbers>

#include "sim_core/rigid_bodies.hpp"
#include "sim_core/virtual_tests/measure.hpp"
#include "sim_core/virtual_tests/procedures.hpp"
#include "tests/sim_core/fixtures.hpp"

using namespace wetbase::test;

namespace {

// A procedure small enough for a unit test (a few seconds): 40 spheres of 24 mm in a 100 mm
// cylinder, short caps, one seating and two measured cycles (LWD), two blows (DCP).
// The cap of a phase of this kind (drop, impacts, settling, placement, cycles, blows).
double phase_cap_s(const ProcedureDef& d, PhaseKind kind) {
  switch (kind) {
    case PhaseKind::kDrop:
      return d.specimen.drop_cap_s;
    case PhaseKind::kCompactionImpact:
      return d.compaction.impact_cap_s;
    case PhaseKind::kLidRemoval:
      return d.compaction.settle_after_removal_cap_s;
    case PhaseKind::kPlatePlacement:
      return d.lwd.placement_cap_s;
    case PhaseKind::kSeatingCycle:
    case PhaseKind::kLoadCycle:
      return d.lwd.cycle_cap_s;
    case PhaseKind::kConePlacement:
      return d.dcp.placement_cap_s;
    case PhaseKind::kBlow:
      return d.dcp.blow_cap_s;
    case PhaseKind::kMoistureOn:
    case PhaseKind::kHold:
      break;
  }
  FAIL("no cap known for phase kind " << static_cast<int>(kind));
  return 0.0;
}

// Every phase says how it ended: a settled phase stops before its cap, a capped one at its cap
// (within the step, the clock's resolution); its name parses back to its kind.
void check_phase_ends(const ProcedureDef& def, const TestResult& r) {
  for (const PhaseRecord& p : r.phases) {
    INFO(p.name << " " << ended_text(p.ended, p.series) << " " << p.simulated_s << " s");
    CHECK(phase_kind_of_name(p.name) == p.kind);
    switch (p.ended) {
      case PhaseEnd::kInstant:
        CHECK(p.simulated_s == 0.0);
        break;
      case PhaseEnd::kSettled:
        CHECK(p.simulated_s < phase_cap_s(def, p.kind) - r.dt_s);
        break;
      case PhaseEnd::kCap:
        CHECK(std::abs(p.simulated_s - phase_cap_s(def, p.kind)) <= r.dt_s);
        break;
      case PhaseEnd::kDuration:
        CHECK(p.kind == PhaseKind::kHold);
        break;
    }
  }
}

ProcedureDef tiny_procedure(TestKind kind) {
  ProcedureDef d = procedure_preset(kind, "quick");
  d.specimen.mixture = {{1.0, 0.012, 0.1, kGraniteMaterial}};
  d.specimen.mixture_name = "mono24";
  d.specimen.particle_count = 40;
  d.specimen.cylinder_radius_m = 0.05;
  d.specimen.drop_cap_s = 0.3;
  d.compaction.max_impacts = 2;
  d.compaction.min_impacts = 2;
  d.compaction.impact_cap_s = 0.08;
  d.compaction.impact_min_s = 0.03;
  d.compaction.mass_kg = 5.0;
  d.compaction.settle_after_removal_cap_s = 0.05;
  d.lwd.plate_radius_m = 0.035;
  d.lwd.plate_mass_kg = 2.0;
  d.lwd.pulse.peak_force_N = 700.0;
  d.lwd.placement_cap_s = 0.06;
  d.lwd.cycle_cap_s = 0.08;
  d.lwd.seating_cycles = 1;
  d.lwd.min_measured_cycles = 2;
  d.lwd.max_measured_cycles = 2;
  d.dcp.placement_cap_s = 0.08;
  d.dcp.blows = 2;
  d.dcp.blow_cap_s = 0.05;
  d.laws.threads = 1;  // tests stay single-threaded: see scripts/test.sh
  return d;
}

std::string fresh_dir(const std::string& name) {
  const std::string dir = scratch_path(name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace

TEST_CASE("LWD and DCP load histories are the report's triangles", "[virtual-tests][procedures]") {
  // Report 4.2.4: 0 -> 6.28 kN in 20 ms -> 0 in the next 20 ms, then zero.
  BodyDef plate;
  plate.load = pulse_load(LwdDef{}.pulse, 1.0);
  CHECK(body_load_N(plate, 0.999) == 0.0);
  CHECK(body_load_N(plate, 1.0) == 0.0);
  CHECK(body_load_N(plate, 1.010) == Approx(3140.0).epsilon(1e-9));
  CHECK(body_load_N(plate, 1.020) == Approx(6280.0).epsilon(1e-12));
  CHECK(body_load_N(plate, 1.030) == Approx(3140.0).epsilon(1e-9));
  CHECK(body_load_N(plate, 1.040) == Approx(0.0).margin(1e-6));
  CHECK(body_load_N(plate, 1.3) == 0.0);
  // Report 4.3.4: 0 -> 105 kN in 0.05 ms -> 0 in the next 0.05 ms.
  BodyDef cone;
  cone.load = pulse_load(DcpDef{}.pulse, 0.5);
  CHECK(body_load_N(cone, 0.5 + 0.025e-3) == Approx(52.5e3).epsilon(1e-6));
  CHECK(body_load_N(cone, 0.5 + 0.05e-3) == Approx(105e3).epsilon(1e-9));
  CHECK(body_load_N(cone, 0.5 + 0.2e-3) == 0.0);
  // The impulse of the blow, 5.25 N s, is the area of the triangle.
  double impulse = 0.0;
  const double h = 1e-8;
  for (double t = 0.5; t < 0.5 + 0.2e-3; t += h)
    impulse += body_load_N(cone, t + 0.5 * h) * h;
  CHECK(impulse == Approx(5.25).epsilon(1e-4));  // midpoint rule on a kinked triangle
}

TEST_CASE("E_LWD from the mean peak deflection reproduces report Table 13",
          "[virtual-tests][procedures]") {
  // The report prints Delta to 3 figures: +/- 0.5 um of 137 um is 0.37 %, so 0.5 % covers the
  // rounding of both columns. sigma = 6.28 kN / (pi 0.1^2) = 0.1999 MPa.
  const LwdDef lwd;
  CHECK(lwd_modulus_MPa(lwd, 137.0) == Approx(203.0).epsilon(0.005));
  CHECK(lwd_modulus_MPa(lwd, 250.0) == Approx(111.0).epsilon(0.005));
  CHECK(lwd_modulus_MPa(lwd, 165.0) == Approx(168.0).epsilon(0.005));
  CHECK(lwd_modulus_MPa(lwd, 590.0) == Approx(47.0).epsilon(0.01));  // 2 figures: 1 %
  // A smaller plate at the same stress: E scales with the plate radius (eq 3).
  LwdDef half = lwd;
  half.plate_radius_m = 0.05;
  half.pulse.peak_force_N = 6280.0 / 4.0;
  CHECK(lwd_modulus_MPa(half, 137.0) == Approx(0.5 * lwd_modulus_MPa(lwd, 137.0)).epsilon(1e-12));
}

TEST_CASE("Sieve analysis of a DEM mixture: coarse classes, implicit fines",
          "[virtual-tests][procedures]") {
  // The grading numbers of report Table 16 from it: tests/service/test_scene_json.cpp.
  const double unknown[3] = {NAN, NAN, NAN};
  // class5: 22, 13 and 7 mm at 15, 46 and 39 % by volume; a class passes when its mean does.
  const Gradation dry = mixture_gradation(named_mixture("class5"), 0.0, unknown);
  CHECK(dry.percent_passing[0] == 100.0);
  CHECK(dry.percent_passing[1] == Approx(85.0).epsilon(1e-12));
  CHECK(dry.percent_passing[2] == Approx(39.0).epsilon(1e-12));
  CHECK(dry.percent_passing[3] == 0.0);
  for (int k = 4; k < 7; ++k)
    CHECK(dry.percent_passing[k] == 0.0);  // no fines at all: known, not unknown
  const Gradation wet = mixture_gradation(named_mixture("class5"), 0.35, unknown);
  CHECK(wet.percent_passing[0] == 100.0);
  CHECK(wet.percent_passing[3] == Approx(35.0).epsilon(1e-12));  // all fines pass 4.75 mm
  for (int k = 4; k < 7; ++k)
    CHECK(std::isnan(wet.percent_passing[k]));  // their own gradation not given
  const double fines[3] = {0.6, 0.3, 0.1};
  const Gradation g = mixture_gradation(named_mixture("class5"), 0.35, fines);
  CHECK(g.percent_passing[4] == Approx(100 * 0.35 * 0.6).epsilon(1e-12));
  CHECK(g.percent_passing[6] == Approx(100 * 0.35 * 0.1).epsilon(1e-12));
  CHECK_THROWS_WITH(named_mixture("class6"), Catch::Contains("bi1"));
}

TEST_CASE("Solid fraction of a simple cubic lattice is pi/6 at layer boundaries and mid-layer",
          "[virtual-tests][procedures]") {
  // Columns of touching spheres (spacing 2r) inside a cylinder. Cut at a layer boundary or
  // through the centres of a layer (caps of exactly half a sphere), each column holds
  // h / (2 r) spheres' worth of volume, so the fraction is ncol (2r)^2 (pi/6) / (pi R^2).
  const double r = 0.005, cylinder = 0.1;
  SceneDef s;
  s.container.cylinder_radius_m = cylinder;
  s.gravity_m_per_s2 = {0, 0, 0};
  int columns = 0;
  for (int i = -12; i <= 12; ++i) {
    for (int j = -12; j <= 12; ++j) {
      const double x = 2 * r * i, y = 2 * r * j;
      if (std::hypot(x, y) > cylinder - 1.001 * r)
        continue;
      ++columns;
      for (int k = 0; k < 6; ++k)
        s.particles.push_back(sphere({x, y, r * (1.0 + 2.0 * k)}, r * (1 - 1e-6)));
    }
  }
  World w(s);
  const double lattice =
      columns * 4 * r * r * (std::numbers::pi / 6) / (std::numbers::pi * cylinder * cylinder);
  // The radii are 1e-6 smaller than touching (so the spheres start apart): volumes are 3e-6
  // smaller; 4e-6 bounds that and round-off.
  CHECK(solid_fraction_below(w, 4 * r) == Approx(lattice).epsilon(4e-6));
  CHECK(solid_fraction_below(w, 5 * r) == Approx(lattice).epsilon(4e-6));
  CHECK(solid_fraction_below(w, 12 * r) == Approx(lattice).epsilon(4e-6));
  CHECK(solid_fraction_below(w, 4 * r) < std::numbers::pi / 6);  // the edge columns are missing
  // Cap volume against a numerical integral of the disc areas (independent of the formula).
  for (double h : {-0.5, 0.1, 0.5, 0.9, 1.5}) {
    const double plane = 0.3 + h * 2 * r - r;
    double integral = 0.0;
    const int n = 200000;
    for (int k = 0; k < n; ++k) {
      const double z = 0.3 - r + (k + 0.5) * 2 * r / n;
      if (z < plane)
        integral += std::numbers::pi * (r * r - (z - 0.3) * (z - 0.3)) * 2 * r / n;
    }
    CHECK(sphere_volume_below(0.3, r, plane) == Approx(integral).epsilon(1e-4).margin(1e-15));
  }
}

TEST_CASE("Settle monitor: a resting sphere settles, a falling one does not, bodies count",
          "[virtual-tests][procedures]") {
  SceneDef s;
  s.particles.push_back(sphere({0, 0, 0.005}, 0.005));
  BodyDef disc;
  disc.name = "disc";
  disc.reference_z_m = 0.5;  // falls freely, far from the sphere
  s.bodies = {disc};
  World w(s);
  SettleMonitor bed_only;
  SettleMonitor with_body(SettleCriterion{}, 0);
  for (int k = 0; k < 30000 && w.time_s() < 0.05; ++k) {
    bed_only.sample(w);
    with_body.sample(w);
    w.step();
  }
  CHECK(bed_only.settled());
  CHECK_FALSE(with_body.settled());  // the falling disc moves at > 1 mm/s
  CHECK(with_body.body_rate_m_per_s() > 0.1);

  SceneDef fall;
  fall.particles.push_back(sphere({0, 0, 0.5}, 0.005));
  World f(fall);
  SettleMonitor m;
  while (f.time_s() < 0.05) {
    m.sample(f);
    f.step();
  }
  CHECK_FALSE(m.settled());
  CHECK(m.height_rate_m_per_s() > 0.1);
  // Sampling twice at one time changes nothing (a resumed phase samples again).
  m.sample(f);
  const SettleMonitor::Memory once = m.memory();
  m.sample(f);
  CHECK(m.memory().count == once.count);
  CHECK(m.memory().sum_height == once.sum_height);
  CHECK(m.memory().next_subsample == once.next_subsample);
}

TEST_CASE("LWD: phases end by their rules, the specimen is cached, and a resumed run matches",
          "[virtual-tests][procedures][slow]") {
  const ProcedureDef def = tiny_procedure(TestKind::kLwd);
  RunControl control;
  control.cache_dir = fresh_dir("lwd-cache");
  const TestResult first = run_procedure(def, control);
  REQUIRE(first.phases.size() >= 8);
  CHECK(first.phases[0].name == "drop");
  CHECK_FALSE(first.specimen_from_cache);
  CHECK(first.phases[1].ended == PhaseEnd::kInstant);
  CHECK(first.phases[1].kind == PhaseKind::kMoistureOn);
  check_phase_ends(def, first);
  REQUIRE(first.peak_deflections_um.size() == 3);  // 1 seating + 2 measured (cap)
  // The plate goes down under its load, and not through the specimen: below the fill height.
  for (double d : first.peak_deflections_um) {
    CHECK(d > 0.0);
    CHECK(d < 1e3 * first.fill_height_mm);
  }
  CHECK(first.deflection_um ==
        Approx((first.peak_deflections_um[1] + first.peak_deflections_um[2]) / 2).epsilon(1e-12));
  CHECK(first.modulus_MPa == Approx(lwd_modulus_MPa(def.lwd, first.deflection_um)));
  // The lowest point while loaded is a point of the cycle: never below the cycle's lowest.
  REQUIRE(first.loading_peak_deflections_um.size() == first.peak_deflections_um.size());
  for (std::size_t k = 0; k < first.peak_deflections_um.size(); ++k) {
    CHECK(first.loading_peak_deflections_um[k] > 0.0);
    CHECK(first.loading_peak_deflections_um[k] <= first.peak_deflections_um[k]);
  }
  CHECK(first.loading_deflection_um ==
        Approx((first.loading_peak_deflections_um[1] + first.loading_peak_deflections_um[2]) / 2)
            .epsilon(1e-12));
  CHECK(first.loading_modulus_MPa == Approx(lwd_modulus_MPa(def.lwd, first.loading_deflection_um)));
  // Below the densest packing of equal spheres, pi / sqrt(18) = 0.7405 (Kepler): radii within
  // +/- 10 % cannot pack denser (small spheres filling the large ones' holes needs a radius
  // ratio below 0.414), nor can walls help. The floor 0.3 is a regression bound:
  // the same 40-sphere specimen through the CLI (tests/cli/tiny-lwd.json) measured 0.389.
  CHECK(first.solid_fraction > 0.3);
  CHECK(first.solid_fraction < std::numbers::pi / std::sqrt(18.0));

  // Second run: the drop comes from the cache; the rest is identical.
  const TestResult second = run_procedure(def, control);
  CHECK(second.specimen_from_cache);
  CHECK(second.phases[0].wall_s == 0.0);
  CHECK(second.phases[0].simulated_s == first.phases[0].simulated_s);
  CHECK(second.state_hash == first.state_hash);
  CHECK(second.deflection_um == first.deflection_um);

  // Interrupted in the middle of a load cycle, then resumed from its checkpoint.
  RunControl stopping = control;
  stopping.checkpoint_dir = fresh_dir("lwd-resume");
  const double cycle_start = first.phases[first.phases.size() - 2].start_s;
  stopping.stop_at_step = static_cast<std::uint64_t>((cycle_start + 0.02) / first.dt_s);
  ProcedureProgress saved;
  stopping.save_progress = [&](const ProcedureProgress& p) { saved = p; };
  CHECK_THROWS_AS(run_procedure(def, stopping), Interrupted);
  REQUIRE(saved.phase.active);
  RunControl resuming = stopping;
  resuming.stop_at_step = 0;
  const TestResult resumed = run_procedure(def, resuming, &saved);
  CHECK(resumed.state_hash == first.state_hash);
  CHECK(resumed.peak_deflections_um == first.peak_deflections_um);
  CHECK(resumed.loading_peak_deflections_um == first.loading_peak_deflections_um);
  CHECK(resumed.phases.size() == first.phases.size());
  // Its wall time is the sum of both legs: at least the phases', which span both.
  double phases_wall_s = 0.0;
  for (const PhaseRecord& p : resumed.phases)
    phases_wall_s += p.wall_s;
  CHECK(resumed.wall_s >= phases_wall_s);
}

TEST_CASE("A hold after the LWD: the specimen stays at rest, and a hold resumes or extends a run",
          "[virtual-tests][procedures][slow]") {
  // The long-run check of issue [accuracy] at unit-test size: after the cycles the plate rests
  // unloaded for 0.6 s (two segments, 0.5 + 0.1 s). A damped bed at rest under gravity must
  // not gain kinetic energy nor creep; the hold must not change what the cycles measured.
  ProcedureDef def = tiny_procedure(TestKind::kLwd);
  RunControl control;
  control.cache_dir = fresh_dir("hold-cache");
  control.checkpoint_dir = fresh_dir("hold-plain");
  ProcedureProgress finished;
  control.save_progress = [&](const ProcedureProgress& p) { finished = p; };
  const TestResult plain = run_procedure(def, control);
  CHECK_FALSE(plain.hold.has_value());

  def.hold_until_s = plain.simulated_s + 0.6;
  RunControl straight;
  straight.cache_dir = control.cache_dir;
  const TestResult held = run_procedure(def, straight);
  // What the cycles measured is untouched.
  CHECK(held.peak_deflections_um == plain.peak_deflections_um);
  CHECK(held.converged == plain.converged);
  CHECK(held.simulated_s == Approx(def.hold_until_s).margin(held.dt_s));
  REQUIRE(held.phases.size() == plain.phases.size() + 2);
  CHECK(held.phases[plain.phases.size()].name == "hold 1");
  CHECK(held.phases[plain.phases.size()].ended == PhaseEnd::kDuration);
  CHECK(held.phases[plain.phases.size()].simulated_s == Approx(kHoldSegmentS).margin(held.dt_s));
  CHECK(held.phases.back().name == "hold 2");
  CHECK(held.phases.back().simulated_s == Approx(0.1).margin(held.dt_s));
  REQUIRE(held.hold.has_value());
  const HoldSummary& h = *held.hold;
  CHECK(h.finite);
  CHECK(h.rows >= 1000);  // 0.6 s at one row per 0.5 ms
  CHECK(h.kinetic_energy_max_J > 0.0);
  // No energy gain: the last quarter's mean kinetic energy is at most the first quarter's.
  CHECK(h.kinetic_energy_last_quarter_J <= h.kinetic_energy_first_quarter_J);
  // Settled: bed and plate drift less than the report's 1 mm/s settle rate over the hold.
  const double hold_s = h.end_s - h.start_s;
  CHECK(std::abs(h.mean_height_change_mm) / hold_s < 1.0);
  CHECK(std::abs(h.instrument_height_change_mm) / hold_s < 1.0);

  // Stopped in the second segment and resumed: the same end.
  RunControl stopping;
  stopping.cache_dir = control.cache_dir;
  stopping.checkpoint_dir = fresh_dir("hold-stop");
  stopping.stop_at_step = static_cast<std::uint64_t>((plain.simulated_s + 0.55) / held.dt_s);
  ProcedureProgress saved;
  stopping.save_progress = [&](const ProcedureProgress& p) { saved = p; };
  CHECK_THROWS_AS(run_procedure(def, stopping), Interrupted);
  REQUIRE(saved.phase.active);
  CHECK(saved.phase.name == "hold 2");
  stopping.stop_at_step = 0;
  const TestResult resumed = run_procedure(def, stopping, &saved);
  CHECK(resumed.state_hash == held.state_hash);
  CHECK(resumed.phases.size() == held.phases.size());

  // A finished run given a hold afterwards continues into it and ends the same.
  RunControl extending = control;
  const TestResult extended = run_procedure(def, extending, &finished);
  CHECK(extended.state_hash == held.state_hash);
  CHECK(extended.peak_deflections_um == plain.peak_deflections_um);
}

TEST_CASE("an interrupted dry drop resumes from its checkpoint",
          "[virtual-tests][procedures][slow]") {
  // A report-size drop runs for most of an hour: stopping it must lose nothing. The resumed run
  // continues the drop (stage -1, the dry world's checkpoint) and ends bit-identical to a
  // straight run, which also drops (its own empty cache).
  const ProcedureDef def = tiny_procedure(TestKind::kDcp);
  RunControl straight;
  straight.cache_dir = fresh_dir("drop-straight-cache");
  const TestResult first = run_procedure(def, straight);
  REQUIRE(!first.specimen_from_cache);
  const double drop_s = first.phases.front().simulated_s;

  RunControl stopping;
  stopping.cache_dir = fresh_dir("drop-stop-cache");
  stopping.checkpoint_dir = fresh_dir("drop-stop-run");
  stopping.stop_at_step = static_cast<std::uint64_t>(0.5 * drop_s / first.dt_s);
  ProcedureProgress saved;
  stopping.save_progress = [&](const ProcedureProgress& p) { saved = p; };
  CHECK_THROWS_AS(run_procedure(def, stopping), Interrupted);
  REQUIRE(saved.phase.active);
  CHECK(saved.phase.name == "drop");
  CHECK(saved.stage == Stage::kDrop);
  CHECK(saved.checkpoint != CheckpointSlot::kNone);

  RunControl resuming = stopping;
  resuming.stop_at_step = 0;
  const TestResult resumed = run_procedure(def, resuming, &saved);
  CHECK(resumed.phases.front().name == "drop");
  CHECK(resumed.phases.front().simulated_s == first.phases.front().simulated_s);
  CHECK(resumed.state_hash == first.state_hash);
  CHECK(resumed.penetrations_mm == first.penetrations_mm);
}

TEST_CASE("DCP: cone placement, blows and a resumed run", "[virtual-tests][procedures][slow]") {
  const ProcedureDef def = tiny_procedure(TestKind::kDcp);
  RunControl control;
  control.cache_dir = fresh_dir("dcp-cache");
  const TestResult first = run_procedure(def, control);
  REQUIRE(first.penetrations_mm.size() == 2);
  check_phase_ends(def, first);
  // The cone goes down into the specimen, and not through it. A single blow may end higher than
  // it began (here -4.9 mm): the blow is capped at 0.05 s, while on this two-layer bed the cone
  // bounces on a particle for longer (tests/cli/branch_cycle.sh); so each blow is bounded by
  // the fill height both ways, and the cone ends below where it was placed.
  INFO("placement " << first.initial_penetration_mm << " mm, blows " << first.penetrations_mm[0]
                    << ", " << first.penetrations_mm[1] << " mm, fill " << first.fill_height_mm
                    << " mm");
  CHECK(first.initial_penetration_mm > 0.0);
  CHECK(first.initial_penetration_mm < first.fill_height_mm);
  double depth_mm = first.initial_penetration_mm;
  for (double p : first.penetrations_mm) {
    CHECK(std::abs(p) < first.fill_height_mm);
    depth_mm += p;
  }
  CHECK(depth_mm > 0.0);
  CHECK(depth_mm < first.fill_height_mm);
  CHECK(first.dpi_mm_per_blow ==
        Approx((first.penetrations_mm[0] + first.penetrations_mm[1]) / 2).epsilon(1e-12));
  RunControl stopping = control;
  stopping.checkpoint_dir = fresh_dir("dcp-resume");
  stopping.stop_at_step =
      static_cast<std::uint64_t>((first.phases.back().start_s + 0.01) / first.dt_s);
  ProcedureProgress saved;
  stopping.save_progress = [&](const ProcedureProgress& p) { saved = p; };
  CHECK_THROWS_AS(run_procedure(def, stopping), Interrupted);
  RunControl resuming = stopping;
  resuming.stop_at_step = 0;
  const TestResult resumed = run_procedure(def, resuming, &saved);
  CHECK(resumed.state_hash == first.state_hash);
  CHECK(resumed.penetrations_mm == first.penetrations_mm);

  // The whole procedure on 2 threads, the drop included (its own cache): the same state and
  // results, as forces are summed in a fixed order whatever the thread count.
  ProcedureDef two = def;
  two.laws.threads = 2;
  RunControl two_control;
  two_control.cache_dir = fresh_dir("dcp-cache-2-threads");
  const TestResult on_two = run_procedure(two, two_control);
  CHECK_FALSE(on_two.specimen_from_cache);
  CHECK(on_two.state_hash == first.state_hash);
  CHECK(on_two.penetrations_mm == first.penetrations_mm);
  CHECK(on_two.initial_penetration_mm == first.initial_penetration_mm);
}

TEST_CASE("Procedure definitions are validated with the field and range",
          "[virtual-tests][procedures]") {
  ProcedureDef d = procedure_preset(TestKind::kLwd, "quick");
  d.lwd.plate_radius_m = 0.2;  // wider than the 130 mm cylinder
  // A SceneError whose field() the CLI reports: "FIELD: MESSAGE".
  CHECK_THROWS_AS(validate_procedure(d), SceneError);
  CHECK_THROWS_WITH(validate_procedure(d), Catch::StartsWith("plate_diameter_mm: must be"));
  d = procedure_preset(TestKind::kDcp, "quick");
  d.dcp.blows = 0;
  CHECK_THROWS_WITH(validate_procedure(d), Catch::StartsWith("dcp.blows: must be in [1, 100]"));
  CHECK_THROWS_AS(procedure_preset(TestKind::kLwd, "fast"), SceneError);
  CHECK_THROWS_WITH(procedure_preset(TestKind::kLwd, "fast"),
                    Catch::Equals("preset: must be quick, standard or report (got 'fast')"));
  // The standard preset is quick at the report's cylinders, plate, loads and lid.
  const ProcedureDef standard_lwd = procedure_preset(TestKind::kLwd, "standard");
  CHECK(standard_lwd.specimen.particle_count == 8 * 170);
  CHECK(standard_lwd.specimen.cylinder_radius_m == Approx(0.13));
  CHECK(standard_lwd.lwd.plate_radius_m == Approx(0.1));
  CHECK(standard_lwd.lwd.plate_mass_kg == Approx(15.0));
  CHECK(standard_lwd.lwd.pulse.peak_force_N == Approx(6280.0));
  CHECK(standard_lwd.compaction.mass_kg == Approx(15.0));
  CHECK(standard_lwd.compaction.thickness_m * 7850.0 * std::numbers::pi * 0.13 * 0.13 ==
        Approx(15.0));
  const ProcedureDef standard_dcp = procedure_preset(TestKind::kDcp, "standard");
  CHECK(standard_dcp.specimen.particle_count == 844);  // 250 x 1.5^3, rounded
  CHECK(standard_dcp.specimen.cylinder_radius_m == Approx(0.075));
  CHECK(standard_dcp.compaction.mass_kg == Approx(16.9).epsilon(0.005));
  // The report preset is the report's scene.
  const ProcedureDef report = procedure_preset(TestKind::kDcp, "report");
  CHECK(report.specimen.particle_count == 17476);
  CHECK(surcharge_mass_kg(report.dcp, report.specimen.cylinder_radius_m) ==
        Approx(16.9).epsilon(0.005));  // report: 16.9 kg (3 figures)
}

TEST_CASE(
    "Checkpoints within a phase: the run goes on unchanged, and one killed after any of "
    "them continues bit-identically",
    "[virtual-tests][procedures][slow]") {
  // A run killed without warning (no Ctrl-C) leaves only its last checkpoint. With
  // checkpoint_every_wall_s that one may lie within a phase. Here one is taken at every chance
  // (every 256 steps), and the first one past 80 % of the drop is copied aside, as a kill would
  // leave it, and resumed after the run has ended. The drop is given time to settle, so the
  // resumed phase must also carry on the settle monitor's windows to end at the same step.
  ProcedureDef def = tiny_procedure(TestKind::kDcp);
  def.specimen.drop_cap_s = 2.0;
  RunControl plain;
  plain.cache_dir = fresh_dir("midphase-cache");
  const TestResult reference = run_procedure(def, plain);
  REQUIRE(reference.phases[0].ended == PhaseEnd::kSettled);
  const double cut_after_s = 0.8 * reference.phases[0].simulated_s;

  RunControl control;
  control.cache_dir = fresh_dir("midphase-cache-2");  // the drop runs again, checkpointed
  control.checkpoint_dir = fresh_dir("midphase-run");
  control.checkpoint_every_wall_s = 1e-9;
  const std::string aside = fresh_dir("midphase-aside");
  int within_phase = 0;
  ProcedureProgress kept;
  control.save_progress = [&](const ProcedureProgress& p) {
    if (!p.phase.active)
      return;
    ++within_phase;
    if (!kept.phase.active && p.phase.name == "drop" && !p.history.empty() &&
        p.history.back().time_s > cut_after_s) {
      kept = p;
      std::filesystem::copy_file(control.checkpoint_dir + "/" + checkpoint_file_name(p.checkpoint),
                                 aside + "/" + checkpoint_file_name(p.checkpoint));
    }
  };
  const TestResult checkpointed = run_procedure(def, control);
  CHECK(checkpointed.state_hash == reference.state_hash);  // saving changes nothing
  CHECK(checkpointed.penetrations_mm == reference.penetrations_mm);
  CHECK(within_phase > 10);
  REQUIRE(kept.phase.active);

  RunControl resuming;
  resuming.cache_dir = fresh_dir("midphase-cache-3");
  resuming.checkpoint_dir = aside;
  const TestResult resumed = run_procedure(def, resuming, &kept);
  CHECK(resumed.phases[0].simulated_s == reference.phases[0].simulated_s);
  CHECK(resumed.state_hash == reference.state_hash);
  CHECK(resumed.penetrations_mm == reference.penetrations_mm);
  CHECK(resumed.phases.size() == reference.phases.size());
  // The phase that was cut keeps the wall time counted before the checkpoint, and so does the
  // run.
  CHECK(resumed.phases[0].wall_s >= kept.phase.wall_s);
  CHECK(kept.wall_s > 0.0);
  CHECK(resumed.wall_s >= kept.wall_s);
}

TEST_CASE("The virtual tests' names parse back to their enums", "[virtual-tests][procedures]") {
  // The saved stage numbers of both tests (progress.json's "stage"), drop = -1.
  CHECK(stage_number(TestKind::kLwd, Stage::kDrop) == -1);
  CHECK(stage_number(TestKind::kLwd, Stage::kLoadCycles) == 3);
  CHECK(stage_number(TestKind::kDcp, Stage::kBlows) == 2);
  CHECK(stage_number(TestKind::kLwd, Stage::kDone) == 5);
  CHECK(stage_number(TestKind::kDcp, Stage::kDone) == 4);
  for (const TestKind kind : {TestKind::kLwd, TestKind::kDcp}) {
    for (int n = -1; n <= (kind == TestKind::kLwd ? 5 : 4); ++n)
      CHECK(stage_number(kind, stage_from_number(kind, n)) == n);
  }
  CHECK_THROWS(stage_from_number(TestKind::kDcp, 5));
  CHECK_THROWS(stage_number(TestKind::kDcp, Stage::kLidRemoval));
  // Phase ends as result files print them.
  CHECK(ended_text(PhaseEnd::kCap, SeriesEnd::kDeflectionConverged) == "cap, deflection converged");
  PhaseEnd end = PhaseEnd::kCap;
  SeriesEnd series = SeriesEnd::kNone;
  parse_ended_text("settled, compaction converged", end, series);
  CHECK(end == PhaseEnd::kSettled);
  CHECK(series == SeriesEnd::kCompactionConverged);
  CHECK_THROWS(parse_ended_text("settled, converged", end, series));
  // Phase names.
  CHECK(phase_kind_of_name("hold 12") == PhaseKind::kHold);
  CHECK(phase_kind_of_name("load cycle 3") == PhaseKind::kLoadCycle);
  CHECK(phase_kind_of_name("moisture on (liquid-bridge)") == PhaseKind::kMoistureOn);
  CHECK(phase_kind_of_name("settle after lid removal") == PhaseKind::kLidRemoval);
  CHECK_THROWS(phase_kind_of_name("holdover"));
  CHECK_THROWS(phase_kind_of_name("hold "));
  // Presets, models and checkpoint files.
  CHECK(parse_preset("standard") == Preset::kStandard);
  CHECK_FALSE(parse_preset("custom").has_value());
  CHECK(std::string(preset_name(Preset::kCustom)) == "custom");
  for (const char* m : {"none", "exponential", "suction", "hybrid", "composition", "liquid-bridge"})
    CHECK(std::string(moisture_model_name(*parse_moisture_model(m))) == m);
  CHECK_FALSE(parse_moisture_model("wet").has_value());
  CHECK(next_checkpoint_slot(CheckpointSlot::kNone) == CheckpointSlot::kA);
  CHECK(next_checkpoint_slot(CheckpointSlot::kA) == CheckpointSlot::kB);
  CHECK(next_checkpoint_slot(CheckpointSlot::kB) == CheckpointSlot::kA);
  CHECK(parse_checkpoint_file_name("state-b.ckpt") == CheckpointSlot::kB);
  CHECK(parse_checkpoint_file_name("") == CheckpointSlot::kNone);
  CHECK_THROWS(parse_checkpoint_file_name("state-c.ckpt"));
}
