// wetbase_golden_gen: makes the golden data of tests/sim_core/golden/ (README.md there).
//   configuration OUT           a new configuration (spheres settled around the bodies)
//   forces CONFIG OUTDIR        each law's forces file for a configuration
//   compare OLDDIR NEWDIR       per law, how far NEWDIR's forces are from OLDDIR's; exit status 1
//                               when any law moved beyond the tolerance
//   sensitivity CONFIG          how far the forces move when every position moves by one unit
//                               in the last place (the tolerance's floor)
//   counts CONFIG               the contacts of each kind at the snapshots
// Engine headers only (tests/CMakeLists.txt links it with wetbase_sim_core alone).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "sim_core/rigid_bodies.hpp"
#include "tests/sim_core/golden/golden.hpp"

using namespace wetbase::golden;

namespace {

// Uniform in [lo, hi) from the top 53 bits (std::uniform_real_distribution is not the same on
// every standard library; mt19937_64 is).
double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

// ---------------------------------------------------------------------------------------------
// A new configuration: about 300 spheres of three sizes and two materials dropped from a grid
// into a cylinder around a held cone-rod whose tip sits in the lower half, under a free
// annular disc (a plate round the rod); settled under gravity, the motion quenched, then the
// radii grown by kInflation so that every near contact overlaps, and last the velocities and
// spins set at random so that damping and the tangential terms act from the first step.

constexpr std::size_t kParticles = 300;
constexpr double kCylinderRadius = 0.040;
constexpr double kInflation = 1e-4;  // relative growth of the radii after settling

Configuration base_configuration() {
  Configuration c;
  SceneDef& s = c.scene;
  // Granite, steel (container and bodies) and a softer, lighter stone.
  s.materials = {kGranite, kSteel, Material{20e9, 0.25, 2400.0}};
  s.container.floor_z_m = 0.0;
  s.container.cylinder_radius_m = kCylinderRadius;
  s.container.material = 1;

  BodyDef cone;
  cone.name = "cone";
  cone.shape = BodyShape::kConeRod;
  cone.mass_kg = 8.0;
  cone.material = 1;
  cone.reference_z_m = 0.030;
  cone.rod_radius_m = 0.010;
  cone.rod_length_m = 0.3;
  cone.cone_apex_angle_deg = 60.0;
  cone.tip_radius_m = 0.001;
  cone.held = true;  // while settling

  BodyDef plate;
  plate.name = "plate";
  plate.shape = BodyShape::kDisc;
  plate.mass_kg = 0.5;
  plate.material = 1;
  plate.outer_radius_m = 0.032;
  plate.inner_radius_m = 0.013;  // round the rod
  plate.thickness_m = 0.010;
  s.bodies = {plate, cone};

  c.laws.exponential = ExponentialMoisture{0.2251, 0.0, 0.5e-3};  // report Fig 106's F_max
  c.laws.suction_Pa = 20e3;
  c.laws.bridge_surface_tension_N_per_m = kReferenceSurfaceTensionNPerM;
  c.laws.bridge_volume_m3 = 1e-9;  // rupture gap (1 + theta / 2) V^(1/3) = 1 mm
  c.laws.bridge_contact_angle_rad = 0.1;
  return c;
}

Configuration make_configuration() {
  Configuration c = base_configuration();
  SceneDef& s = c.scene;
  std::mt19937_64 rng(20261225);
  const double radii[3] = {0.004, 0.005, 0.006};
  const double spacing = 0.0125;
  // Grid points outside the cone-rod and the cylinder, layer by layer from the floor.
  BodyDef& cone = s.bodies[1];
  for (int layer = 0; s.particles.size() < kParticles; ++layer) {
    const double z = 0.0065 + spacing * layer;
    const double offset = (layer % 2) * 0.5 * spacing;
    for (int ix = -4; ix <= 4 && s.particles.size() < kParticles; ++ix) {
      for (int iy = -4; iy <= 4 && s.particles.size() < kParticles; ++iy) {
        ParticleDef p;
        p.radius_m = radii[rng() % 3];
        p.material = uniform(rng, 0.0, 1.0) < 0.6 ? 0u : 2u;
        p.position_m = {offset + spacing * ix + uniform(rng, -5e-4, 5e-4),
                        offset + spacing * iy + uniform(rng, -5e-4, 5e-4), z};
        const double rho = std::hypot(p.position_m.x, p.position_m.y);
        if (rho + p.radius_m + 5e-4 > kCylinderRadius)
          continue;
        if (body_contact(cone, cone.reference_z_m, p.position_m, p.radius_m, 5e-4).overlap_m >
            -5e-4)
          continue;
        p.velocity_m_per_s = {uniform(rng, -0.1, 0.1), uniform(rng, -0.1, 0.1), 0.0};
        s.particles.push_back(p);
      }
    }
  }
  double top = 0.0;
  for (const ParticleDef& p : s.particles)
    top = std::max(top, p.position_m.z + p.radius_m);
  s.bodies[0].reference_z_m = top + 0.002;

  // Settle: fall for 0.25 s, then 0.15 s with the motion quenched every 200 steps.
  World w(s);
  std::fprintf(stderr, "settling %zu particles, step %.3g s\n", w.particle_count(),
               w.time_step_s());
  w.run_until(0.25);
  const auto quench = [&] {
    State& st = w.mutable_state();
    for (std::size_t i = 0; i < w.particle_count(); ++i) {
      st.velocity_m_per_s[i] = {};
      st.angular_velocity_rad_per_s[i] = {};
    }
    st.bodies[0].velocity_z_m_per_s = 0.0;
  };
  while (w.time_s() < 0.40) {
    w.run_steps(200);
    quench();
  }
  w.run_steps(200);
  std::fprintf(stderr, "settled: kinetic energy %.3g J after 200 free steps, %zu contacts\n",
               w.kinetic_energy_J(), w.contact_count());

  // The settled state, grown, with random motion.
  Configuration out = base_configuration();
  SceneDef& o = out.scene;
  o.particles = s.particles;
  double r_min = kInfinite, r_max = 0.0;
  for (std::size_t i = 0; i < o.particles.size(); ++i) {
    ParticleDef& p = o.particles[i];
    p.position_m = w.state().position_m[i];
    p.radius_m *= 1.0 + kInflation;
    p.velocity_m_per_s = {uniform(rng, -0.02, 0.02), uniform(rng, -0.02, 0.02),
                          uniform(rng, -0.02, 0.02)};
    p.angular_velocity_rad_per_s = {uniform(rng, -20.0, 20.0), uniform(rng, -20.0, 20.0),
                                    uniform(rng, -20.0, 20.0)};
    r_min = std::min(r_min, p.radius_m);
    r_max = std::max(r_max, p.radius_m);
  }
  // The plate where it came to rest, pressed 2 um further into the bed under a 20 N load;
  // the cone free, moving down.
  BodyDef& plate = o.bodies[0];
  plate.reference_z_m = w.state().bodies[0].z_m - 2e-6;
  plate.velocity_z_m_per_s = -0.01;
  plate.load = {{0.0, 20.0}, {1e3, 20.0}};
  BodyDef& cone_out = o.bodies[1];
  cone_out.held = false;
  cone_out.velocity_z_m_per_s = -0.05;
  out.laws.bridge_min_radius_m = r_min;
  out.laws.bridge_max_radius_m = r_max;
  // A fixed step: the automatic one rounded down to two digits, so that the estimate's formula
  // is not part of what the files test.
  World probe(o);
  const double automatic = probe.time_step_s();
  const double decade = std::pow(10.0, std::floor(std::log10(automatic)) - 1.0);
  o.time_step_s = std::floor(automatic / decade) * decade;
  return out;
}

// Each law's record, with its contact counts at both snapshots as the file's comment.
void write_forces(const Configuration& c, const std::string& dir) {
  std::filesystem::create_directories(dir);
  for (Law law : kLaws) {
    const SceneDef scene = scene_for(c, law, 1);
    World w(scene);
    LawRecord r;
    r.law = law;
    std::string comment = std::string("# Golden forces of the ") + law_name(law) +
                          " law on configuration.txt (README.md; scripts/regen-golden.sh).\n" +
                          "# Per snapshot: one line per particle, force (N) and torque (N m), "
                          "then the bodies' z contact force (N).\n";
    r.snapshots.push_back(snapshot_of(w));
    comment += "# contacts at step 0: " + describe_counts(count_contacts(w), scene) + "\n";
    w.run_steps(kStepsAfter);
    r.snapshots.push_back(snapshot_of(w));
    comment += "# contacts at step " + std::to_string(kStepsAfter) + ": " +
               describe_counts(count_contacts(w), scene) + "\n";
    const std::string path = dir + "/" + law_name(law) + ".txt";
    write_record(r, path, comment);
    std::printf("wrote %s\n%s", path.c_str(), comment.c_str() + comment.find("# contacts"));
  }
}

int compare_dirs(const std::string& old_dir, const std::string& new_dir) {
  // The bodies' names, for the messages.
  const std::string config = new_dir + "/configuration.txt";
  const Configuration c =
      read_configuration(std::filesystem::exists(config) ? config : old_dir + "/configuration.txt");
  int status = 0;
  for (Law law : kLaws) {
    const std::string name = law_name(law);
    const LawRecord before = read_record(old_dir + "/" + name + ".txt", law);
    const LawRecord after = read_record(new_dir + "/" + name + ".txt", law);
    const Comparison cmp = compare(before, after, c.scene);
    if (cmp.differing() == 0 && cmp.structure_error.empty()) {
      std::printf("%s: unchanged, bit for bit (%zu values)\n", name.c_str(), cmp.values());
      continue;
    }
    const bool within = cmp.within(kRelativeTolerance);
    if (!within)
      status = 1;
    std::printf(
        "%s: %s (largest difference %.3g of the quantity's largest value; tolerance "
        "%.0e)\n%s",
        name.c_str(), within ? "within tolerance" : "MOVED beyond tolerance", cmp.max_relative(),
        kRelativeTolerance, cmp.describe().c_str());
  }
  return status;
}

// Every coordinate of every position one unit in the last place up: how far each law's values
// move, relative to their scale, at t = 0 and after kStepsAfter steps.
int sensitivity(const std::string& config_path) {
  const Configuration c = read_configuration(config_path);
  Configuration nudged = c;
  for (ParticleDef& p : nudged.scene.particles) {
    p.position_m.x = std::nextafter(p.position_m.x, HUGE_VAL);
    p.position_m.y = std::nextafter(p.position_m.y, HUGE_VAL);
    p.position_m.z = std::nextafter(p.position_m.z, HUGE_VAL);
  }
  std::printf("positions moved one unit in the last place:\n");
  for (Law law : kLaws) {
    const Comparison cmp = compare(evaluate(c, law), evaluate(nudged, law), c.scene);
    std::printf("%s", cmp.describe().c_str());
  }
  // Each law's coefficients moved (perturbations()): what the tolerance must still catch.
  std::printf("coefficients moved:\n");
  for (const Perturbation& p : perturbations()) {
    Configuration changed = c;
    p.apply(changed, p.relative);
    const Comparison cmp = compare(evaluate(c, p.law), evaluate(changed, p.law), c.scene);
    std::printf("-- %s by %g (%s law): largest difference %.3g\n%s", p.coefficient, p.relative,
                law_name(p.law), cmp.max_relative(), cmp.describe().c_str());
  }
  return 0;
}

int usage() {
  std::fprintf(stderr,
               "usage: wetbase_golden_gen configuration OUT | forces CONFIG OUTDIR | "
               "compare OLDDIR NEWDIR | sensitivity CONFIG | counts CONFIG\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::vector<std::string> args(argv + 1, argv + argc);
    if (args.size() == 2 && args[0] == "configuration") {
      const Configuration c = make_configuration();
      write_configuration(c, args[1],
                          "# Golden configuration (tests/sim_core/golden/README.md), made by "
                          "wetbase_golden_gen configuration.\n");
      std::printf("wrote %s: %zu particles, step %s s\n", args[1].c_str(), c.scene.particles.size(),
                  number(c.scene.time_step_s).c_str());
      return 0;
    }
    if (args.size() == 3 && args[0] == "forces") {
      write_forces(read_configuration(args[1]), args[2]);
      return 0;
    }
    if (args.size() == 3 && args[0] == "compare")
      return compare_dirs(args[1], args[2]);
    if (args.size() == 2 && args[0] == "sensitivity")
      return sensitivity(args[1]);
    if (args.size() == 2 && args[0] == "counts") {
      const Configuration c = read_configuration(args[1]);
      for (Law law : kLaws) {
        World w(scene_for(c, law, 1));
        std::printf("%s step 0: %s\n", law_name(law),
                    describe_counts(count_contacts(w), w.model().scene).c_str());
      }
      return 0;
    }
    return usage();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wetbase_golden_gen: %s\n", e.what());
    return 1;
  }
}
