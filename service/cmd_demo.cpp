#include <chrono>
#include <cstdio>

#include "service/commands.hpp"
#include "service/summary.hpp"
#include "sim_core/virtual_tests/measure.hpp"
#include "sim_core/virtual_tests/named_scenes.hpp"
#include "sim_core/virtual_tests/settle.hpp"

namespace wetbase::service {

namespace {

constexpr const char* kDemoUsage =
    "usage: wetbase demo [--particles 2000] [--threads 2] [--json]\n";
constexpr double kDemoSettleCapS = 1.5;

// Steps until the report's settle criterion holds or the cap, with a progress line every
// 0.05 s simulated; returns the wall time.
double drop_and_settle(sim::World& world, sim::SettleMonitor& monitor) {
  const auto start = std::chrono::steady_clock::now();
  double next_report = 0.05;
  while (world.time_s() < kDemoSettleCapS && !monitor.sample(world)) {
    world.step();
    if (world.time_s() >= next_report) {
      std::fprintf(stderr, "  t = %.2f s: mean speed %.4f m/s, fill height %.1f mm\n",
                   world.time_s(), monitor.mean_speed_m_per_s(), 1e3 * sim::fill_height_m(world));
      next_report += 0.05;
    }
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

nlohmann::json demo_json(const sim::World& world, const sim::SettleMonitor& monitor, double wall,
                         int threads) {
  const double fill = sim::fill_height_m(world);
  nlohmann::json out = world_summary(world, false);
  out["settled"] = monitor.settled();
  out["settle_cap_s"] = kDemoSettleCapS;
  out["wall_time_s"] = wall;
  out["particle_steps_per_s"] =
      static_cast<double>(world.particle_count()) * static_cast<double>(world.state().step) / wall;
  out["fill_height_m"] = fill;
  out["solid_fraction_lower_80pct"] = sim::solid_fraction_below(world, 0.8 * fill);
  out["coordination_number"] = sim::coordination_number(world);
  out["threads"] = threads;
  return out;
}

void print_demo(const sim::World& world, const nlohmann::json& out) {
  std::printf(
      "%s after %.3f s simulated (%llu steps of %.3g s) in %.1f s wall, %.3g "
      "particle-steps/s\n",
      out["settled"].get<bool>() ? "settled (mean height < 1 mm/s, mean speed < 1 mm/s^2)"
                                 : "NOT settled by the cap",
      world.time_s(), static_cast<unsigned long long>(world.state().step), world.time_step_s(),
      out["wall_time_s"].get<double>(), out["particle_steps_per_s"].get<double>());
  std::printf(
      "fill height %.1f mm, solid fraction of the lower 80 %% %.3f, coordination "
      "number %.2f, kinetic energy %.3g J\n",
      1e3 * out["fill_height_m"].get<double>(), out["solid_fraction_lower_80pct"].get<double>(),
      out["coordination_number"].get<double>(), world.kinetic_energy_J());
  std::printf("state hash %s\n", out["state_hash"].get<std::string>().c_str());
}

}  // namespace

// The main job until the service lands: drop granite spheres (10 mm +/- 10 %) into the report's
// 150 mm DCP cylinder, let them settle by the report's criterion, and print what was measured.
int demo_command(const std::vector<std::string>& raw) {
  Args args(raw);
  std::string particles_text = "2000", threads_text = "2";
  const bool json_out = args.flag("--json");
  std::uint32_t particles = 0;
  int threads = 0;
  try {
    args.value("--particles", particles_text);
    args.value("--threads", threads_text);
    if (!args.positional().empty())
      throw std::invalid_argument("unexpected argument");
    particles = static_cast<std::uint32_t>(parse_count("--particles", particles_text, 10, 1000000));
    threads = static_cast<int>(parse_count("--threads", threads_text, 1, 256));
  } catch (const std::invalid_argument& e) {
    return input_error("demo", e, json_out, kDemoUsage);
  }
  try {
    sim::SceneDef scene =
        sim::loose_cylinder_scene(sim::mono10_mixture(), particles, 0.075, 7, 0.35);
    scene.threads = threads;
    sim::World world(scene);
    std::fprintf(stderr,
                 "demo: %u granite spheres (10 mm +/- 10 %%) dropped into a 150 mm steel "
                 "cylinder, dt %.3g s (automatic, limited by %s)\n",
                 particles, world.time_step_s(),
                 world.model().stable_step.limiting_contact.c_str());
    sim::SettleMonitor monitor;
    const double wall = drop_and_settle(world, monitor);
    const nlohmann::json out = demo_json(world, monitor, wall, threads);
    if (json_out)
      std::printf("%s\n", out.dump().c_str());
    else
      print_demo(world, out);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wetbase demo: %s\n", e.what());
    return 1;
  }
}

}  // namespace wetbase::service
