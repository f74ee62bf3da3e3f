#pragma once

#include <cstdint>
#include <string>

#include "sim_core/scene.hpp"
#include "sim_core/virtual_tests/generate.hpp"
#include "sim_core/world.hpp"

namespace wetbase::sim {

// Named scenes shared by the tests, the demo and `wetbase bench`.

// Loose class5 (or other) particles in the report's 260 mm LWD cylinder, ready to drop.
SceneDef loose_cylinder_scene(const std::vector<SizeClass>& mixture, std::uint32_t count,
                              double cylinder_radius_m, std::uint64_t seed,
                              double solid_fraction = 0.3);

// The dense-bed benchmark: the report's LWD packing, 14,662 class5 granite spheres settled in
// the 260 mm cylinder, Hertz-Mindlin with history, alpha 0.07, friction 0.4 / 0.3, dt 1 us.
inline constexpr std::uint32_t kDenseBedParticles = 14662;
SceneDef dense_bed_scene(std::uint32_t count = kDenseBedParticles, int threads = 1);

// Settles the dense bed once (accelerated protocol: 3 g, alpha 0.3 and dt 2 us while falling,
// then the real gravity, alpha and step until the report's criterion holds or the cap) and
// caches it as a checkpoint in cache_dir, keyed by everything that made it. Returns the world
// at the settled state.
struct SettledBed {
  std::string checkpoint_path;
  bool from_cache = false;
  double settle_wall_s = 0.0;
  double settle_simulated_s = 0.0;
};
// fall_cap_s caps the simulated time of the fall; the relaxation is capped at
// kDenseBedRelaxToFallCap times that.
inline constexpr double kDenseBedFallCapS = 0.25;
inline constexpr double kDenseBedRelaxToFallCap = 0.4;
SettledBed settle_dense_bed(World& world, const std::string& cache_dir,
                            void (*progress)(const char*) = nullptr,
                            double fall_cap_s = kDenseBedFallCapS);

// Scenes with an instrument on the settled dense bed (`wetbase bench --scene lwd-cycle|dcp-blow`):
// the bed's particles, velocities and spins are copied into a new scene (its tangential
// histories start from zero), the instrument rests on the bed and its load pulse starts at
// kInstrumentLoadStartS, so that the bench's warm-up (at most 200 steps of 1 us) ends as the
// load begins.
inline constexpr double kInstrumentLoadStartS = 2e-4;
// The report's LWD (section 4.2): the 200 mm, 15 kg steel plate resting on the highest particle
// under it, one cycle 0 -> 6.28 kN in 20 ms -> 0 in 20 ms.
SceneDef lwd_cycle_scene(const World& settled_bed);
// The report's DCP blow (section 4.3): the 13 kg cone-rod on the bed's axis with its tip on the
// highest particle under the cone, one blow 0 -> 105 kN in 0.05 ms -> 0 in 0.05 ms.
SceneDef dcp_blow_scene(const World& settled_bed);

// Cache directory: $WETBASE_CACHE_DIR, else $XDG_CACHE_HOME/wetbase, else ~/.cache/wetbase.
std::string default_cache_dir();

}  // namespace wetbase::sim
