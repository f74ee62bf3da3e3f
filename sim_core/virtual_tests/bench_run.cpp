#include "sim_core/virtual_tests/bench_run.hpp"

#include <algorithm>
#include <chrono>
#include <cstdarg>
#include <cstdio>
#include <ctime>
#include <filesystem>

namespace wetbase::sim {
namespace {

struct SceneName {
  BenchScene scene;
  const char* name;
};
constexpr SceneName kSceneNames[] = {{BenchScene::kDenseBed, "dense-bed"},
                                     {BenchScene::kDiluteFall, "dilute-fall"},
                                     {BenchScene::kLwdCycle, "lwd-cycle"},
                                     {BenchScene::kDcpBlow, "dcp-blow"}};

double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

[[gnu::format(printf, 2, 3)]] void say(const BenchSpec& spec, const char* format, ...) {
  if (!spec.log)
    return;
  char line[512];
  va_list values;
  va_start(values, format);
  std::vsnprintf(line, sizeof line, format, values);
  va_end(values);
  spec.log(line);
}

}  // namespace

std::optional<BenchScene> parse_bench_scene(std::string_view name) {
  for (const SceneName& s : kSceneNames) {
    if (name == s.name)
      return s.scene;
  }
  return std::nullopt;
}

const char* bench_scene_name(BenchScene scene) {
  for (const SceneName& s : kSceneNames) {
    if (s.scene == scene)
      return s.name;
  }
  return "?";
}

bool on_settled_bed(BenchScene scene) {
  return scene != BenchScene::kDiluteFall;
}

SettledBed prepare_bench_world(World& world, const BenchSpec& spec) {
  SettledBed bed;
  if (on_settled_bed(spec.scene)) {
    std::filesystem::create_directories(spec.cache_dir);
    say(spec, "bench: dense bed of %zu particles (cache %s)", world.particle_count(),
        spec.cache_dir.c_str());
    bed = settle_dense_bed(world, spec.cache_dir, spec.progress, spec.settle_cap_s);
    if (!bed.from_cache) {
      say(spec, "bench: settled in %.1f s wall (%.3f s simulated), cached at %s", bed.settle_wall_s,
          bed.settle_simulated_s, bed.checkpoint_path.c_str());
    }
  } else {
    // The same particles at the start of their fall: the loose column (solid fraction 0.3)
    // from rest, where contacts are few and the pair pass matters less than the rest.
    say(spec, "bench: dilute fall of %zu particles", world.particle_count());
  }
  if (spec.scene == BenchScene::kLwdCycle || spec.scene == BenchScene::kDcpBlow) {
    // The instrument on the settled bed, its load starting as the warm-up ends.
    world =
        World(spec.scene == BenchScene::kLwdCycle ? lwd_cycle_scene(world) : dcp_blow_scene(world));
    say(spec, "bench: %s on the settled bed, load from t = %g s", bench_scene_name(spec.scene),
        kInstrumentLoadStartS);
  }
  return bed;
}

BenchTiming time_bench_steps(World& world, std::uint64_t steps) {
  world.run_steps(std::min<std::uint64_t>(200, steps / 10 + 1));
  BenchTiming t;
  t.steps = steps;
  const std::uint64_t builds_before = world.state().neighbors.build_count;
  const std::uint64_t filters_before = world.active_pair_filter_count();
  t.body_start_z_m = world.state().bodies.empty() ? 0.0 : world.state().bodies[0].z_m;
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start_s = process_cpu_s();
  world.run_steps(steps);
  t.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  t.cpu_s = process_cpu_s() - cpu_start_s;
  t.rebuilds = world.state().neighbors.build_count - builds_before;
  t.refilters = world.active_pair_filter_count() - filters_before;
  return t;
}

}  // namespace wetbase::sim
