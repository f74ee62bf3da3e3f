#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "service/commands.hpp"
#include "service/scene_json.hpp"
#include "service/summary.hpp"
#include "sim_core/contact_batch.hpp"
#include "sim_core/virtual_tests/bench_run.hpp"
#include "sim_core/virtual_tests/measure.hpp"

namespace wetbase::service {

namespace {
// Whether glibc was told to give the heap transparent huge pages (main.cpp starts the simulating
// commands so unless WETBASE_HUGE_PAGES=0 or GLIBC_TUNABLES was set beforehand).
bool malloc_huge_pages() {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  return tunables != nullptr && std::strstr(tunables, kHugePagesTunable) != nullptr;
}
void progress_line(const char* line) {
  std::fprintf(stderr, "  %s\n", line);
}
// The settled bed as CSV (SI units, full precision), so that another DEM code can start from the
// identical packing (bench/vs-liggghts.sh): the container, the materials, then one particle a
// row.
void export_bed_csv(const sim::World& world, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f)
    throw std::runtime_error("--export-bed: cannot write " + path);
  const sim::SceneDef& scene = world.model().scene;
  const sim::ContainerDef& box = scene.container;
  std::fprintf(f,
               "# container floor_z_m %.17g cylinder_radius_m %.17g center %.17g %.17g "
               "material %u\n",
               box.floor_z_m, box.cylinder_radius_m, box.center_x_m, box.center_y_m, box.material);
  for (std::size_t m = 0; m < scene.materials.size(); ++m) {
    const sim::Material& mat = scene.materials[m];
    std::fprintf(f,
                 "# material %zu youngs_modulus_Pa %.17g poisson_ratio %.17g "
                 "density_kg_per_m3 %.17g\n",
                 m, mat.youngs_modulus_Pa, mat.poisson_ratio, mat.density_kg_per_m3);
  }
  std::fprintf(f,
               "# time_step_s %.17g particle_friction %.17g wall_friction %.17g "
               "damping_alpha %.17g gravity_z %.17g\n",
               world.time_step_s(), scene.particle_friction, scene.wall_friction,
               scene.damping_alpha, scene.gravity_m_per_s2.z);
  std::fprintf(f,
               "x_m,y_m,z_m,radius_m,material,vx_m_per_s,vy_m_per_s,vz_m_per_s,"
               "wx_rad_per_s,wy_rad_per_s,wz_rad_per_s\n");
  const sim::State& s = world.state();
  for (std::size_t i = 0; i < world.particle_count(); ++i) {
    const sim::Vec3 &x = s.position_m[i], &v = s.velocity_m_per_s[i],
                    &w = s.angular_velocity_rad_per_s[i];
    std::fprintf(f, "%.17g,%.17g,%.17g,%.17g,%u,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", x.x, x.y,
                 x.z, world.model().radius_m[i], world.model().material[i], v.x, v.y, v.z, w.x, w.y,
                 w.z);
  }
  if (std::fclose(f) != 0)
    throw std::runtime_error("--export-bed: error writing " + path);
}

constexpr const char* kBenchUsage =
    "usage: wetbase bench [--scene dense-bed|dilute-fall|lwd-cycle|dcp-blow] [--steps N] "
    "[--threads T] [--json] [--cache-dir DIR] [--particles N] [--settle-cap S]\n"
    "       [--moisture JSON]  (a scene-format moisture object, applied to the settled bed)\n"
    "       [--export-bed FILE]  (the settled bed as CSV, for another code)\n";

struct BenchOptions {
  sim::BenchSpec spec;
  std::uint64_t steps = 0;
  int threads = 1;
  std::uint32_t particles = sim::kDenseBedParticles;
  std::string moisture_text, export_path;
  bool json_out = false;
};

BenchOptions parse_bench_options(Args& args) {
  std::string scene_name = "dense-bed", steps_text = "2000", threads_text = "1", particles_text,
              settle_cap_text;
  BenchOptions o;
  o.spec.cache_dir = sim::default_cache_dir();
  args.value("--scene", scene_name);
  args.value("--steps", steps_text);
  args.value("--threads", threads_text);
  args.value("--cache-dir", o.spec.cache_dir);
  args.value("--particles", particles_text);
  args.value("--settle-cap", settle_cap_text);
  args.value("--moisture", o.moisture_text);
  args.value("--export-bed", o.export_path);
  if (!settle_cap_text.empty())
    o.spec.settle_cap_s = parse_number("--settle-cap", settle_cap_text, 1e-4, 10);
  if (!args.positional().empty())
    throw std::invalid_argument("unexpected argument");
  const std::optional<sim::BenchScene> scene = sim::parse_bench_scene(scene_name);
  if (!scene) {
    throw InputError("--scene", "must be dense-bed, dilute-fall, lwd-cycle or dcp-blow (got '" +
                                    scene_name + "')");
  }
  o.spec.scene = *scene;
  o.steps = static_cast<std::uint64_t>(parse_count("--steps", steps_text, 1, 1000000000));
  o.threads = static_cast<int>(parse_count("--threads", threads_text, 1, 256));
  if (!particles_text.empty())
    o.particles =
        static_cast<std::uint32_t>(parse_count("--particles", particles_text, 10, 2000000));
  return o;
}

// The moisture law of a scene-format moisture object on the settled (dry) bed, as in the
// procedures; returns the echo of the inputs (with the bridges' sizing).
nlohmann::json apply_moisture(sim::World& world, const MoistureInput& in) {
  nlohmann::json echo = in.inputs;
#ifndef WETBASE_DRY_ONLY
  if (in.bridge) {
    sim::BridgeDistribution d;
    world.set_moisture(sim::liquid_bridge_law(*in.bridge, world.state().position_m,
                                              world.model().radius_m, world.model().mass_kg, d));
    echo["bridge_volume_mm3"] = 1e9 * d.bridge_volume_m3;
    echo["critical_half_separation_mm"] = 1e3 * d.critical_half_separation_m;
    echo["bridges"] = d.bridges;
  } else
#endif
  {
    world.set_moisture(in.law);
  }
  world.refresh_forces();
  return echo;
}

nlohmann::json bench_json(const BenchOptions& o, const sim::World& world,
                          const sim::SettledBed& bed, const sim::BenchTiming& t) {
  const double n = static_cast<double>(world.particle_count());
  const double steps = static_cast<double>(t.steps);
  const double contacts = static_cast<double>(world.contact_count());
  nlohmann::json out;
  out["scene"] = sim::bench_scene_name(o.spec.scene);
  out["particles"] = world.particle_count();
  out["steps"] = t.steps;
  out["threads"] = o.threads;
  out["time_step_s"] = world.time_step_s();
  out["wall_s"] = t.wall_s;
  out["particle_steps_per_s"] = n * steps / t.wall_s;
  // CPU time of all the process's threads over the timed steps: on a shared machine it
  // excludes the time the process was not running (descheduled, stopped).
  out["cpu_s"] = t.cpu_s;
  out["particle_steps_per_cpu_s"] = t.cpu_s > 0 ? n * steps / t.cpu_s : 0.0;
  out["contacts_per_particle"] = 2.0 * contacts / n;
  out["neighbor_candidates_per_particle"] =
      2.0 * static_cast<double>(world.state().neighbors.size()) / n;
  out["evaluated_pairs_per_particle"] = 2.0 * static_cast<double>(world.active_pair_count()) / n;
  out["ns_per_contact"] = contacts > 0 ? 1e9 * t.wall_s / (steps * contacts) : 0.0;
  out["rebuilds_per_1000_steps"] = 1000.0 * static_cast<double>(t.rebuilds) / steps;
  // The active pairs' refilterings (those after rebuilds included).
  out["refilters_per_1000_steps"] = 1000.0 * static_cast<double>(t.refilters) / steps;
  out["thread_rebalances"] = world.thread_rebalance_count();
  // The work the split into blocks adds: the cross pairs are evaluated twice.
  out["cross_pairs_per_particle"] = 2.0 * static_cast<double>(world.active_cross_pair_count()) / n;
  out["ghosts"] = world.ghost_count();
  out["huge_pages"] = malloc_huge_pages();
  out["pair_gather"] = sim::pair_gather_path();
  out["fill_height_m"] = sim::fill_height_m(world);
  out["state_hash"] = hex64(world.state_hash());
  out["bed_from_cache"] =
      sim::on_settled_bed(o.spec.scene) ? nlohmann::json(bed.from_cache) : nullptr;
  if (!world.state().bodies.empty()) {
    // How far the plate or cone went down in the timed steps, and its load at the end.
    const sim::BodyState& body = world.state().bodies[0];
    out["body_displacement_mm"] = 1e3 * (t.body_start_z_m - body.z_m);
    out["body_load_kN"] = 1e-3 * body.load_N;
  }
  return out;
}

void print_bench(const nlohmann::json& out, const sim::World& world) {
  std::printf("%s: %zu particles, %llu steps, %d thread(s), dt %.3g s\n",
              out["scene"].get<std::string>().c_str(), world.particle_count(),
              static_cast<unsigned long long>(out["steps"].get<std::uint64_t>()),
              out["threads"].get<int>(), world.time_step_s());
  std::printf(
      "  %.4g particle-steps/s (%.3f s wall), %.2f contacts, %.2f neighbour candidates "
      "(%.2f evaluated) per particle, %.1f ns per contact, %.2f rebuilds and %.2f refilters "
      "per 1000 steps, %llu thread rebalances\n",
      out["particle_steps_per_s"].get<double>(), out["wall_s"].get<double>(),
      out["contacts_per_particle"].get<double>(),
      out["neighbor_candidates_per_particle"].get<double>(),
      out["evaluated_pairs_per_particle"].get<double>(), out["ns_per_contact"].get<double>(),
      out["rebuilds_per_1000_steps"].get<double>(), out["refilters_per_1000_steps"].get<double>(),
      static_cast<unsigned long long>(world.thread_rebalance_count()));
  if (out.contains("body_displacement_mm")) {
    std::printf("  %s moved down %.4g mm in the timed steps (load at the end %.4g kN)\n",
                world.model().scene.bodies[0].name.c_str(),
                out["body_displacement_mm"].get<double>(), out["body_load_kN"].get<double>());
  }
  std::printf("  state hash %s\n", out["state_hash"].get<std::string>().c_str());
}

}  // namespace

int bench_command(const std::vector<std::string>& raw) {
  Args args(raw);
  const bool json_out = args.flag("--json");
  BenchOptions o;
  MoistureInput moisture;
  try {
    o = parse_bench_options(args);
  } catch (const std::invalid_argument& e) {
    return input_error("bench", e, json_out, kBenchUsage);
  }
  o.json_out = json_out;
  try {
    if (!o.moisture_text.empty())
      moisture = parse_moisture_input(nlohmann::json::parse(o.moisture_text), std::nullopt);
  } catch (const nlohmann::json::exception& e) {
    return input_error(
        "bench", InputError("--moisture", std::string("malformed JSON: ") + e.what()), json_out);
  } catch (const InputError& e) {
    return input_error("bench", InputError("--moisture", e.what()), json_out);
  }
  try {
    o.spec.progress = progress_line;
    o.spec.log = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
    sim::World world(sim::dense_bed_scene(o.particles, o.threads));
    const sim::SettledBed bed = sim::prepare_bench_world(world, o.spec);
    if (!o.export_path.empty())
      export_bed_csv(world, o.export_path);
    const nlohmann::json moisture_echo =
        o.moisture_text.empty() ? nlohmann::json{{"law", "none"}} : apply_moisture(world, moisture);
    const sim::BenchTiming timing = sim::time_bench_steps(world, o.steps);
    nlohmann::json out = bench_json(o, world, bed, timing);
    out["moisture"] = moisture_echo;
    if (o.json_out)
      std::printf("%s\n", out.dump().c_str());
    else
      print_bench(out, world);
    return 0;
  } catch (const sim::SimulationError& e) {
    std::fprintf(stderr, "wetbase bench: simulation stopped: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wetbase bench: %s\n", e.what());
    return 1;
  }
}

}  // namespace wetbase::service
