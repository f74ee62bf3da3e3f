#include "sim_core/virtual_tests/named_scenes.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "sim_core/hash.hpp"
#include "sim_core/version.hpp"
#include "sim_core/virtual_tests/measure.hpp"
#include "sim_core/virtual_tests/procedures.hpp"
#include "sim_core/virtual_tests/settle.hpp"

namespace wetbase::sim {

SceneDef loose_cylinder_scene(const std::vector<SizeClass>& mixture, std::uint32_t count,
                              double cylinder_radius_m, std::uint64_t seed, double solid_fraction) {
  SceneDef scene;
  scene.seed = seed;
  scene.container.cylinder_radius_m = cylinder_radius_m;
  GenerateDef gen;
  gen.classes = mixture;
  gen.count = count;
  gen.cylinder_radius_m = cylinder_radius_m;
  gen.solid_fraction = solid_fraction;
  std::mt19937_64 rng(seed);
  scene.particles = generate_in_cylinder(gen, rng).particles;
  return scene;
}

SceneDef dense_bed_scene(std::uint32_t count, int threads) {
  SceneDef scene = loose_cylinder_scene(class5_mixture(), count, 0.13, 2026);
  scene.time_step_s = 1e-6;
  scene.threads = threads;
  return scene;
}

namespace {

SceneDef scene_of_state(const World& w) {
  SceneDef scene = w.model().scene;
  const State& s = w.state();
  for (std::size_t i = 0; i < w.particle_count(); ++i) {
    scene.particles[i].position_m = s.position_m[i];
    scene.particles[i].velocity_m_per_s = s.velocity_m_per_s[i];
    scene.particles[i].angular_velocity_rad_per_s = s.angular_velocity_rad_per_s[i];
  }
  scene.bodies.clear();
  return scene;
}

// The bed with the instrument resting on its highest particle within reach_m of the axis and
// loaded by the pulse from kInstrumentLoadStartS.
SceneDef with_instrument(const World& settled_bed, BodyDef instrument, double reach_m,
                         const TriangularPulse& pulse) {
  SceneDef scene = scene_of_state(settled_bed);
  instrument.reference_z_m = highest_top_m(settled_bed, reach_m);
  instrument.load = pulse_load(pulse, kInstrumentLoadStartS);
  scene.bodies.push_back(instrument);
  return scene;
}

}  // namespace

SceneDef lwd_cycle_scene(const World& settled_bed) {
  const LwdDef lwd;
  BodyDef plate;
  plate.name = "plate";
  plate.shape = BodyShape::kDisc;
  plate.mass_kg = lwd.plate_mass_kg;
  plate.outer_radius_m = lwd.plate_radius_m;
  plate.thickness_m = lwd.plate_thickness_m;
  return with_instrument(settled_bed, plate, lwd.plate_radius_m, lwd.pulse);
}

SceneDef dcp_blow_scene(const World& settled_bed) {
  const DcpDef dcp;
  BodyDef cone;
  cone.name = "cone";
  cone.shape = BodyShape::kConeRod;
  cone.mass_kg = dcp.cone_mass_kg;
  return with_instrument(settled_bed, cone, cone.rod_radius_m, dcp.pulse);
}

std::string default_cache_dir() {
  if (const char* d = std::getenv("WETBASE_CACHE_DIR"); d && *d)
    return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d && *d)
    return std::string(d) + "/wetbase";
  if (const char* d = std::getenv("HOME"); d && *d)
    return std::string(d) + "/.cache/wetbase";
  return ".wetbase-cache";
}

namespace {

std::uint64_t scene_key(const World& w) {
  // Everything that made the bed: particles as generated, container, settling protocol and
  // engine version. Positions at t = 0 and radii capture mixture, count and seed.
  Fnv1a h;
  for (const ParticleDef& p : w.model().scene.particles) {
    h.bytes(&p.position_m, sizeof p.position_m);
    h.bytes(&p.radius_m, sizeof p.radius_m);
  }
  h.bytes(&w.model().scene.container.cylinder_radius_m, sizeof(double));
  h.text(std::string("dense-bed-protocol-3 ") + kVersion);
  return h.h;
}

}  // namespace

SettledBed settle_dense_bed(World& world, const std::string& cache_dir,
                            void (*progress)(const char*), double fall_cap_s) {
  const double relax_cap_s = kDenseBedRelaxToFallCap * fall_cap_s;
  SettledBed out;
  char name[96];
  std::snprintf(name, sizeof name, "/dense-bed-%016llx-cap%g-%g.ckpt",
                static_cast<unsigned long long>(scene_key(world)), fall_cap_s, relax_cap_s);
  out.checkpoint_path = cache_dir + name;
  if (std::filesystem::exists(out.checkpoint_path)) {
    try {
      world.load_checkpoint(out.checkpoint_path);
      out.from_cache = true;
      return out;
    } catch (const std::runtime_error& e) {
      // A cache from another build or a damaged file: rebuild it rather than fail.
      if (progress)
        progress((std::string("cached bed refused, rebuilding: ") + e.what()).c_str());
    }
  }
  const auto start = std::chrono::steady_clock::now();
  // Accelerated fall: stronger gravity and damping; only the final packing matters.
  SceneDef fast = world.model().scene;
  fast.gravity_m_per_s2 = {0.0, 0.0, -3.0 * 9.81};
  fast.damping_alpha = 0.3;
  // 2 us while falling: 0.4 of the Rayleigh time of the smallest sphere and about 10 steps per
  // Hertz collision at the 4.5 m/s impacts of a 3 g fall (velocity Verlet needs > 2).
  fast.time_step_s = 2e-6;
  World falling(fast);
  const auto run_phase = [&](World& w, double cap_s, const char* label) {
    SettleMonitor monitor;
    const double end = w.time_s() + cap_s;
    double next_report = w.time_s();
    while (w.time_s() < end && !monitor.sample(w)) {
      w.step();
      if (progress && w.time_s() >= next_report) {
        char line[160];
        std::snprintf(line, sizeof line, "%s: t = %.3f s, mean speed %.4f m/s", label, w.time_s(),
                      monitor.mean_speed_m_per_s());
        progress(line);
        next_report += 0.02;
      }
    }
  };
  run_phase(falling, fall_cap_s, "settling (3 g)");
  // Relax at the real gravity and damping, from the fallen packing at rest.
  const std::string tmp = out.checkpoint_path + ".fall";
  std::filesystem::create_directories(cache_dir);
  falling.save_checkpoint(tmp);
  world.load_checkpoint(tmp);
  std::filesystem::remove(tmp);
  run_phase(world, relax_cap_s, "relaxing (1 g)");
  out.settle_simulated_s = world.time_s();
  // The benchmark starts from a clean clock.
  world.mutable_state().time_s = 0.0;
  world.mutable_state().step = 0;
  world.save_checkpoint(out.checkpoint_path);
  out.settle_wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace wetbase::sim
