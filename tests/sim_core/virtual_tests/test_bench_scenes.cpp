// The instrument scenes of `wetbase bench` (lwd-cycle, dcp-blow): built as the report's
// instruments on a settled bed, loaded by their pulses, and bit-identical on 1 and 2 threads.
#include <catch2/catch.hpp>

#include "sim_core/rigid_bodies.hpp"
#include "sim_core/virtual_tests/measure.hpp"
#include "sim_core/virtual_tests/named_scenes.hpp"
#include "tests/sim_core/fixtures.hpp"

using namespace wetbase::sim;

namespace {

// A thin dense bed (about two layers of class5 in the 260 mm cylinder), settled by this build
// once per test process. Its cache folder is the process's own scratch folder (removed at exit),
// never one shared with other processes or earlier runs: settle_dense_bed's cache key names the
// engine by its version string only, so a shared folder would hand a bed settled by older code
// to newer code, and the test cases, run as parallel processes, would race on its files.
const World& settled_bed() {
  static const World bed = [] {
    World w(dense_bed_scene(1500, 1));
    const SettledBed settled =
        settle_dense_bed(w, wetbase::test::scratch_path("bench-bed"), nullptr, 0.05);
    REQUIRE_FALSE(settled.from_cache);
    return w;
  }();
  return bed;
}

void run_to(World& w, double time_s) {
  while (w.time_s() < time_s - 0.5 * w.time_step_s())
    w.step();
}

}  // namespace

TEST_CASE("bench lwd-cycle: the report's plate rests on the bed and carries its load",
          "[virtual-tests][bench]") {
  const World& bed = settled_bed();
  World w(lwd_cycle_scene(bed));
  REQUIRE(w.model().scene.bodies.size() == 1);
  const BodyDef& plate = w.model().scene.bodies[0];
  CHECK(plate.mass_kg == 15.0);
  CHECK(plate.outer_radius_m == 0.1);
  // Resting on the highest particle under it: touching, not overlapping.
  CHECK(w.state().bodies[0].z_m == highest_top_m(bed, 0.1));
  const double peak_s = kInstrumentLoadStartS + 0.02;
  CHECK(body_load_N(plate, kInstrumentLoadStartS) == 0.0);
  CHECK(body_load_N(plate, peak_s) == Approx(6280.0).epsilon(1e-12));

  // A third of the rise: the plate, released onto the bed's highest particle, rings on it with
  // a period of about 8 ms (contact force 0.5 to 1.8 times the load and weight on this
  // two-layer bed), so only the direction is checked; on the thin bed the floor contacts
  // near the peak reach the health check's 10 % overlap, which the report's 173 mm bed does not.
  const double start_z = w.state().bodies[0].z_m;
  run_to(w, kInstrumentLoadStartS + 0.007);
  CHECK(w.state().bodies[0].load_N == Approx(6280.0 * 0.35).epsilon(1e-9));
  CHECK(w.state().bodies[0].z_m < start_z);
  CHECK(w.state().bodies[0].contact_force_z_N > 0.0);
}

TEST_CASE("bench dcp-blow: the cone takes the 105 kN blow's impulse, less what the bed resists",
          "[virtual-tests][bench]") {
  const World& bed = settled_bed();
  World w(dcp_blow_scene(bed));
  REQUIRE(w.model().scene.bodies.size() == 1);
  const BodyDef& cone = w.model().scene.bodies[0];
  CHECK(cone.shape == BodyShape::kConeRod);
  CHECK(cone.mass_kg == 13.0);
  CHECK(w.state().bodies[0].z_m == highest_top_m(bed, cone.rod_radius_m));

  run_to(w, kInstrumentLoadStartS);
  const double v_before = w.state().bodies[0].velocity_z_m_per_s;
  const double z_before = w.state().bodies[0].z_m;
  const double pulse_s = 0.1e-3;
  run_to(w, kInstrumentLoadStartS + pulse_s);
  // Impulse of the triangular pulse, 0.5 x 105 kN x 0.1 ms = 5.25 N s: a free cone would gain
  // 5.25 / 13 m/s plus gravity's share; the bed only pushes back, so the cone is slower, and it
  // moves down.
  const double free_gain = 0.5 * 105e3 * pulse_s / 13.0 + 9.81 * pulse_s;
  const double gained = v_before - w.state().bodies[0].velocity_z_m_per_s;  // downward
  CHECK(gained > 0.0);
  CHECK(gained < free_gain);
  run_to(w, kInstrumentLoadStartS + 2e-3);
  CHECK(w.state().bodies[0].z_m < z_before);
}

TEST_CASE("bench instrument scenes give the same state on 1 and 2 threads",
          "[virtual-tests][bench]") {
  const World& bed = settled_bed();
  for (int scene = 0; scene < 2; ++scene) {
    std::uint64_t hash[2] = {0, 0};
    for (int threads = 1; threads <= 2; ++threads) {
      SceneDef def = scene == 0 ? lwd_cycle_scene(bed) : dcp_blow_scene(bed);
      def.threads = threads;
      World w(def);
      run_to(w, kInstrumentLoadStartS + 0.3e-3);
      hash[threads - 1] = w.state_hash();
    }
    CHECK(hash[0] == hash[1]);
  }
}
