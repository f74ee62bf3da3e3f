#pragma once

#include <cstdint>
#include <optional>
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
// The report's named mixtures: "class5" (Table 2, the same classes as "tri1"), "mono10", and
// Table 15's "bi1", "bi2", "tri1" (22 / 13 / 7 mm diameters, +/- 10 %). Throws
// std::invalid_argument naming the allowed names.
std::vector<SizeClass> named_mixture(const std::string& name);
const std::vector<std::string>& mixture_names();

// Sieve analysis of a DEM mixture (the percent passing of report eq 1 and B.1; calib's
// grading_numbers turns it into grading numbers). The DEM resolves only the coarse particles;
// fines_mass_fraction of the real material (all passing 4.75 mm) is implicit. As in the
// report's Table 16, a size class passes a sieve when its mean diameter does.
struct Gradation {
  static constexpr double kSieves_mm[7] = {25.0, 19.0, 9.5, 4.75, 2.0, 0.425, 0.075};
  // By mass, largest sieve first. The three fine sieves are NaN when the fines' own gradation
  // is unknown, 0 when there are no fines.
  double percent_passing[7] = {};
};
// fines_passing_fraction: share of the fines passing 2.0, 0.425 and 0.075 mm (NaN: unknown).
Gradation mixture_gradation(const std::vector<SizeClass>& mixture, double fines_mass_fraction,
                            const double (&fines_passing_fraction)[3]);

// Particle count that fills a cylinder to fill_height_m at the given solid fraction.
std::uint32_t particle_count_for_fill(const std::vector<SizeClass>& mixture,
                                      double cylinder_radius_m, double fill_height_m,
                                      double solid_fraction);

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
// The particles come out in spatial order, split where the settled bed's section is smaller:
// by vertical slabs, one boundary on the axis, when the bed will be wider than high (2 R H <
// pi R^2), else along one Morton curve, which halves a tall column about horizontally; see
// sort_spatially.
GeneratedParticles generate_in_cylinder(const GenerateDef& def, std::mt19937_64& rng);

// Reorders particles along a Morton curve of cells of edge cell_m (stable within a cell); with
// vertical_split_x_m, first by vertical slabs along x two cells wide, one slab boundary on
// x = *vertical_split_x_m, each slab along the Morton curve.
void sort_spatially(std::vector<ParticleDef>& particles, double cell_m,
                    std::optional<double> vertical_split_x_m);

}  // namespace wetbase::sim
