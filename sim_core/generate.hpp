#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "sim_core/scene.hpp"

namespace wetbase::sim {

// One size class of a mixture: a share of the solid volume with radii drawn uniformly within
// mean * (1 +/- relative_spread).
struct SizeClass {
  double volume_fraction = 1.0;  // (unit: dimensionless, shares are normalised)
  double mean_radius_m = 0.005;
  double relative_spread = 0.1;
  std::uint32_t material = 0;
};

// Report Table 2 / the PFC runs: Class 5 as 15/46/39 % by volume at radii 11/6.5/3.5 mm.
std::vector<SizeClass> class5_mixture();
// 10 mm +/- 10 % diameter.
std::vector<SizeClass> mono10_mixture();

// Loose, overlap-free particles inside a vertical cylinder, placed largest first by random
// sequential addition in a column that starts at z_bottom_m and is as tall as the target
// solid fraction asks (it grows when placement gets hard).
struct GenerateDef {
  std::vector<SizeClass> classes;
  std::uint32_t count = 1000;
  double cylinder_radius_m = 0.13;
  double center_x_m = 0.0;
  double center_y_m = 0.0;
  double z_bottom_m = 0.0;
  double solid_fraction = 0.3;       // of the generated column
  double clearance_fraction = 0.02;  // minimum gap, as a fraction of the smaller radius
};

struct GeneratedParticles {
  std::vector<ParticleDef> particles;
  double column_top_m = 0.0;
  std::vector<std::uint32_t> count_per_class;
};

// Deterministic for a given definition and rng state. Throws std::invalid_argument naming the
// offending field.
GeneratedParticles generate_in_cylinder(const GenerateDef& def, std::mt19937_64& rng);

}  // namespace wetbase::sim
