#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "sim_core/virtual_tests/named_scenes.hpp"
#include "sim_core/world.hpp"

namespace wetbase::sim {

// `wetbase bench`: N timed steps of a named scene on the dense bed (named_scenes.hpp).

enum class BenchScene { kDenseBed, kDiluteFall, kLwdCycle, kDcpBlow };
// The scene called name ("dense-bed", "dilute-fall", "lwd-cycle", "dcp-blow"), else nullopt.
std::optional<BenchScene> parse_bench_scene(std::string_view name);
const char* bench_scene_name(BenchScene scene);

struct BenchSpec {
  BenchScene scene = BenchScene::kDenseBed;
  std::string cache_dir;                        // the settled bed's cache
  double settle_cap_s = kDenseBedFallCapS;      // the fall's cap (unit: s simulated)
  void (*progress)(const char*) = nullptr;      // the settling's progress lines
  std::function<void(const std::string&)> log;  // what is being built, and from where
};

// Brings world (a dense_bed_scene) to the scene's start: the dilute fall is the loose column
// as built; the other scenes settle the bed (from the cache when it is there; the cache
// directory is created), and lwd-cycle and dcp-blow then put their instrument on it. The
// returned bed is empty for the dilute fall.
SettledBed prepare_bench_world(World& world, const BenchSpec& spec);
// Whether the scene starts from the settled bed.
bool on_settled_bed(BenchScene scene);

// What the timed steps did.
struct BenchTiming {
  std::uint64_t steps = 0;
  double wall_s = 0.0;
  double cpu_s = 0.0;  // CPU time of all the process's threads over the timed steps
  std::uint64_t rebuilds = 0, refilters = 0;  // neighbour list builds, active-pair filterings
  double body_start_z_m = 0.0;                // the first body's height before the timed steps
};
// A warm-up (caches, page faults and the first rebuilds do not count: min(200, steps/10 + 1)
// steps), then steps timed.
BenchTiming time_bench_steps(World& world, std::uint64_t steps);

}  // namespace wetbase::sim
