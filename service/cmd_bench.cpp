#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>

#include "service/commands.hpp"
#include "service/scene_json.hpp"
#include "service/summary.hpp"
#include "sim_core/contact_batch.hpp"
#include "sim_core/virtual_tests/measure.hpp"
#include "sim_core/virtual_tests/named_scenes.hpp"

namespace wetbase::service {

namespace {
double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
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

}  // namespace

int bench_command(const std::vector<std::string>& raw) {
  Args args(raw);
  std::string scene_name = "dense-bed", steps_text = "2000", threads_text = "1";
  std::string cache_dir = sim::default_cache_dir(), particles_text, settle_cap_text, moisture_text;
  std::string export_path;
  double settle_cap_s = sim::kDenseBedFallCapS;
  bool json_out = false;
  std::uint64_t steps = 0;
  int threads = 1;
  std::uint32_t particles = sim::kDenseBedParticles;
  try {
    json_out = args.flag("--json");
    args.value("--scene", scene_name);
    args.value("--steps", steps_text);
    args.value("--threads", threads_text);
    args.value("--cache-dir", cache_dir);
    args.value("--particles", particles_text);
    args.value("--settle-cap", settle_cap_text);
    args.value("--moisture", moisture_text);
    args.value("--export-bed", export_path);
    if (!settle_cap_text.empty())
      settle_cap_s = parse_number("--settle-cap", settle_cap_text, 1e-4, 10);
    if (!args.positional().empty())
      throw std::invalid_argument("unexpected argument");
    if (scene_name != "dense-bed" && scene_name != "dilute-fall" && scene_name != "lwd-cycle" &&
        scene_name != "dcp-blow") {
      throw std::invalid_argument(
          "--scene must be one of: dense-bed, dilute-fall, lwd-cycle, dcp-blow (got '" +
          scene_name + "')");
    }
    steps = static_cast<std::uint64_t>(parse_count("--steps", steps_text, 1, 1000000000));
    threads = static_cast<int>(parse_count("--threads", threads_text, 1, 256));
    if (!particles_text.empty()) {
      particles =
          static_cast<std::uint32_t>(parse_count("--particles", particles_text, 10, 2000000));
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr,
                 "wetbase bench: %s\nusage: wetbase bench [--scene "
                 "dense-bed|dilute-fall|lwd-cycle|dcp-blow] "
                 "[--steps N] "
                 "[--threads T] [--json] [--cache-dir DIR] [--particles N] [--settle-cap S]\n"
                 "       [--moisture JSON]  (a scene-format moisture object, applied to the "
                 "settled bed)\n"
                 "       [--export-bed FILE]  (the settled bed as CSV, for another code)\n",
                 e.what());
    return 2;
  }

  try {
    sim::World world(sim::dense_bed_scene(particles, threads));
    sim::SettledBed bed;
    const bool on_settled_bed = scene_name != "dilute-fall";
    if (on_settled_bed) {
      std::filesystem::create_directories(cache_dir);
      std::fprintf(stderr, "bench: dense bed of %u particles (cache %s)\n", particles,
                   cache_dir.c_str());
      bed = sim::settle_dense_bed(world, cache_dir, progress_line, settle_cap_s);
      if (!bed.from_cache) {
        std::fprintf(stderr, "bench: settled in %.1f s wall (%.3f s simulated), cached at %s\n",
                     bed.settle_wall_s, bed.settle_simulated_s, bed.checkpoint_path.c_str());
      }
    } else {
      // The same particles at the start of their fall: the loose column (solid fraction 0.3)
      // from rest, where contacts are few and the pair pass matters less than the rest.
      std::fprintf(stderr, "bench: dilute fall of %u particles\n", particles);
    }
    if (scene_name == "lwd-cycle" || scene_name == "dcp-blow") {
      // The instrument on the settled bed, its load starting as the warm-up ends.
      world = sim::World(scene_name == "lwd-cycle" ? sim::lwd_cycle_scene(world)
                                                   : sim::dcp_blow_scene(world));
      std::fprintf(stderr, "bench: %s on the settled bed, load from t = %g s\n", scene_name.c_str(),
                   sim::kInstrumentLoadStartS);
    }
    if (!export_path.empty())
      export_bed_csv(world, export_path);
    nlohmann::json moisture_echo = {{"law", "none"}};
    if (!moisture_text.empty()) {
      // The moisture laws act on the settled (dry) bed, as in the procedures.
      MoistureInput in;
      try {
        in = parse_moisture_input(nlohmann::json::parse(moisture_text), std::nullopt);
      } catch (const nlohmann::json::exception& e) {
        std::fprintf(stderr, "wetbase bench: --moisture: malformed JSON: %s\n", e.what());
        return 2;
      } catch (const InputError& e) {
        std::fprintf(stderr, "wetbase bench: --moisture: %s\n", e.what());
        return 2;
      }
      moisture_echo = in.inputs;
#ifndef WETBASE_DRY_ONLY
      if (in.bridge) {
        sim::BridgeDistribution d;
        world.set_moisture(sim::liquid_bridge_law(*in.bridge, world.state().position_m,
                                                  world.model().radius_m, world.model().mass_kg,
                                                  d));
        moisture_echo["bridge_volume_mm3"] = 1e9 * d.bridge_volume_m3;
        moisture_echo["critical_half_separation_mm"] = 1e3 * d.critical_half_separation_m;
        moisture_echo["bridges"] = d.bridges;
      } else
#endif
      {
        world.set_moisture(in.law);
      }
      world.refresh_forces();
    }
    // Warm-up: caches, page faults and the first rebuilds do not count.
    world.run_steps(std::min<std::uint64_t>(200, steps / 10 + 1));
    const std::uint64_t builds_before = world.state().neighbors.build_count;
    const std::uint64_t filters_before = world.active_pair_filter_count();
    const double body_start_z_m = world.state().bodies.empty() ? 0.0 : world.state().bodies[0].z_m;
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start_s = process_cpu_s();
    world.run_steps(steps);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double cpu = process_cpu_s() - cpu_start_s;
    const std::uint64_t rebuilds = world.state().neighbors.build_count - builds_before;
    const std::uint64_t refilters = world.active_pair_filter_count() - filters_before;

    const double n = static_cast<double>(world.particle_count());
    const double contacts = static_cast<double>(world.contact_count());
    nlohmann::json out;
    out["scene"] = scene_name;
    out["particles"] = world.particle_count();
    out["steps"] = steps;
    out["threads"] = threads;
    out["time_step_s"] = world.time_step_s();
    out["wall_s"] = wall;
    out["particle_steps_per_s"] = n * static_cast<double>(steps) / wall;
    // CPU time of all the process's threads over the timed steps: on a shared machine it
    // excludes the time the process was not running (descheduled, stopped).
    out["cpu_s"] = cpu;
    out["particle_steps_per_cpu_s"] = cpu > 0 ? n * static_cast<double>(steps) / cpu : 0.0;
    out["contacts_per_particle"] = 2.0 * contacts / n;
    out["neighbor_candidates_per_particle"] =
        2.0 * static_cast<double>(world.state().neighbors.size()) / n;
    out["evaluated_pairs_per_particle"] = 2.0 * static_cast<double>(world.active_pair_count()) / n;
    out["ns_per_contact"] =
        contacts > 0 ? 1e9 * wall / (static_cast<double>(steps) * contacts) : 0.0;
    out["rebuilds_per_1000_steps"] =
        1000.0 * static_cast<double>(rebuilds) / static_cast<double>(steps);
    // The active pairs' refilterings (those after rebuilds included).
    out["refilters_per_1000_steps"] =
        1000.0 * static_cast<double>(refilters) / static_cast<double>(steps);
    out["thread_rebalances"] = world.thread_rebalance_count();
    // The work the split into blocks adds: the cross pairs are evaluated twice.
    out["cross_pairs_per_particle"] =
        2.0 * static_cast<double>(world.active_cross_pair_count()) / n;
    out["ghosts"] = world.ghost_count();
    out["huge_pages"] = malloc_huge_pages();
    out["pair_gather"] = sim::pair_gather_path();
    out["fill_height_m"] = sim::fill_height_m(world);
    out["state_hash"] = hex64(world.state_hash());
    out["bed_from_cache"] = on_settled_bed ? nlohmann::json(bed.from_cache) : nullptr;
    if (!world.state().bodies.empty()) {
      // How far the plate or cone went down in the timed steps, and its load at the end.
      const sim::BodyState& body = world.state().bodies[0];
      out["body_displacement_mm"] = 1e3 * (body_start_z_m - body.z_m);
      out["body_load_kN"] = 1e-3 * body.load_N;
    }
    out["moisture"] = moisture_echo;
    if (json_out) {
      std::printf("%s\n", out.dump().c_str());
    } else {
      std::printf("%s: %zu particles, %llu steps, %d thread(s), dt %.3g s\n", scene_name.c_str(),
                  world.particle_count(), static_cast<unsigned long long>(steps), threads,
                  world.time_step_s());
      std::printf(
          "  %.4g particle-steps/s (%.3f s wall), %.2f contacts, %.2f neighbour candidates "
          "(%.2f evaluated) per particle, %.1f ns per contact, %.2f rebuilds and %.2f refilters "
          "per 1000 steps, %llu thread rebalances\n",
          out["particle_steps_per_s"].get<double>(), wall,
          out["contacts_per_particle"].get<double>(),
          out["neighbor_candidates_per_particle"].get<double>(),
          out["evaluated_pairs_per_particle"].get<double>(), out["ns_per_contact"].get<double>(),
          out["rebuilds_per_1000_steps"].get<double>(),
          out["refilters_per_1000_steps"].get<double>(),
          static_cast<unsigned long long>(world.thread_rebalance_count()));
      if (out.contains("body_displacement_mm")) {
        std::printf("  %s moved down %.4g mm in the timed steps (load at the end %.4g kN)\n",
                    world.model().scene.bodies[0].name.c_str(),
                    out["body_displacement_mm"].get<double>(), out["body_load_kN"].get<double>());
      }
      std::printf("  state hash %s\n", out["state_hash"].get<std::string>().c_str());
    }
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
