// The generator's particle order (sort_spatially): the engine's threads take contiguous ranges
// of it, so it must put the particles left of the cylinder's axis first, in vertical slabs, and
// keep neighbours close in memory (docs/performance.md, "Blocks split by vertical planes").
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "sim_core/generate.hpp"

using namespace wetbase::sim;

namespace {

GeneratedParticles column(double center_x_m, std::uint64_t seed) {
  GenerateDef gen;
  gen.cylinder_radius_m = 0.05;
  gen.center_x_m = center_x_m;
  gen.center_y_m = -0.02;
  gen.classes = {{1.0, 0.004, 0.2, 0}};
  gen.count = 3000;
  gen.solid_fraction = 0.3;
  std::mt19937_64 rng(seed);
  return generate_in_cylinder(gen, rng);
}

}  // namespace

TEST_CASE("Generated particles come left of the axis first then in slabs along x", "[generate]") {
  const double center_x_m = GENERATE(0.0, 0.013);
  const GeneratedParticles g = column(center_x_m, 7);
  const std::vector<ParticleDef>& p = g.particles;
  REQUIRE(p.size() == 3000);
  // Every particle left of the axis precedes every one right of it (a slab boundary lies on it).
  const auto first_right = std::find_if(
      p.begin(), p.end(), [&](const ParticleDef& q) { return q.position_m.x >= center_x_m; });
  CHECK(std::all_of(p.begin(), first_right,
                    [&](const ParticleDef& q) { return q.position_m.x < center_x_m; }));
  CHECK(std::all_of(first_right, p.end(),
                    [&](const ParticleDef& q) { return q.position_m.x >= center_x_m; }));
  // Each side holds about half (a column symmetric about its axis): 1,500 +/- 5 sigma.
  const auto left = first_right - p.begin();
  CHECK(std::abs(static_cast<double>(left) - 1500.0) < 5.0 * std::sqrt(750.0));
  // Along the order, x never steps back by more than one slab: the slab is two generation
  // cells, a cell being the largest diameter with clearance (4 mm * 1.2 * 2 * 1.02 here).
  const double slab_m = 2.0 * 2.0 * 0.004 * 1.2 * 1.02;
  double max_x_m = p.front().position_m.x;
  bool monotone = true;
  for (const ParticleDef& q : p) {
    monotone = monotone && q.position_m.x > max_x_m - slab_m;
    max_x_m = std::max(max_x_m, q.position_m.x);
  }
  CHECK(monotone);
}

TEST_CASE("Generated neighbours sit close together in the particle order", "[generate]") {
  const GeneratedParticles g = column(0.0, 11);
  const std::vector<ParticleDef>& p = g.particles;
  // Index distance over the pairs closer than 3 radii. In a random order |i - j| of a pair has
  // P(> d) = (1 - d / n)^2: median 0.29 n, 90th percentile 0.68 n. A neighbour in the same
  // Morton cells is a few indices away; one in the next slab up to about a slab's particles
  // (n / 5 here), so the 90th percentile stays below half the random one and the median far
  // below.
  std::vector<std::size_t> distance;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double dx = p[i].position_m.x - p[j].position_m.x;
      const double dy = p[i].position_m.y - p[j].position_m.y;
      const double dz = p[i].position_m.z - p[j].position_m.z;
      const double reach = 1.5 * (p[i].radius_m + p[j].radius_m);
      if (dx * dx + dy * dy + dz * dz < reach * reach)
        distance.push_back(j - i);
    }
  }
  REQUIRE(distance.size() > p.size());
  std::sort(distance.begin(), distance.end());
  const double n = static_cast<double>(p.size());
  CHECK(static_cast<double>(distance[distance.size() / 2]) < 0.29 * n / 5.0);
  CHECK(static_cast<double>(distance[distance.size() * 9 / 10]) < 0.68 * n / 2.0);
}
