// The generator's particle order (sort_spatially): the engine's threads take contiguous ranges
// of it, so it must split the bed where its section is smaller (left of the axis first, in
// vertical slabs, for a wide bed; one Morton curve, halving about horizontally, for a tall one)
// and keep neighbours close in memory (docs/decisions.md#particle-order).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <optional>
#include <random>
#include <utility>
#include <vector>

#include "sim_core/virtual_tests/generate.hpp"

using namespace wetbase::sim;

namespace {

constexpr double kRadius_m = 0.004;
// The generator's cell: the largest diameter with 2 % clearance, radii 4 mm +/- 20 %.
constexpr double kCell_m = 2.0 * kRadius_m * 1.2 * 1.02;

// 3,000 particles of 4 mm: settled at 0.63 they stand 42 mm high in a 100 mm radius (wide:
// 2 R H = 0.0085 m^2 < pi R^2 = 0.031 m^2) and 470 mm in a 30 mm one (tall).
GeneratedParticles column(double cylinder_radius_m, double center_x_m, std::uint64_t seed) {
  GenerateDef gen;
  gen.cylinder_radius_m = cylinder_radius_m;
  gen.center_x_m = center_x_m;
  gen.center_y_m = -0.02;
  gen.classes = {{1.0, kRadius_m, 0.2, 0}};
  gen.count = 3000;
  gen.solid_fraction = 0.3;
  std::mt19937_64 rng(seed);
  return generate_in_cylinder(gen, rng);
}

// Index pairs (i < j) of the particles closer than 3 radii.
std::vector<std::pair<std::size_t, std::size_t>> close_pairs(const std::vector<ParticleDef>& p) {
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double reach = 1.5 * (p[i].radius_m + p[j].radius_m);
      if (norm_sq(p[i].position_m - p[j].position_m) < reach * reach)
        pairs.push_back({i, j});
    }
  }
  return pairs;
}

// Close pairs whose particles lie in different halves of the order: what two threads' blocks
// would share.
std::size_t pairs_across_half(const std::vector<ParticleDef>& p) {
  const std::size_t half = p.size() / 2;
  const auto pairs = close_pairs(p);
  return static_cast<std::size_t>(std::count_if(pairs.begin(), pairs.end(), [&](const auto& q) {
    return q.first < half && q.second >= half;
  }));
}

}  // namespace

TEST_CASE("A wide bed comes left of the axis first then in slabs along x",
          "[virtual-tests][generate]") {
  const double center_x_m = GENERATE(0.0, 0.013);
  const GeneratedParticles g = column(0.1, center_x_m, 7);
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
  // Along the order, x never steps back by more than one slab, two generation cells.
  const double slab_m = 2.0 * kCell_m;
  double max_x_m = p.front().position_m.x;
  bool monotone = true;
  for (const ParticleDef& q : p) {
    monotone = monotone && q.position_m.x > max_x_m - slab_m;
    max_x_m = std::max(max_x_m, q.position_m.x);
  }
  CHECK(monotone);
}

TEST_CASE("Generated neighbours sit close together in the particle order",
          "[virtual-tests][generate]") {
  const GeneratedParticles g = column(0.1, 0.0, 11);
  const std::vector<ParticleDef>& p = g.particles;
  // Index distance over the pairs closer than 3 radii. In a random order |i - j| of a pair has
  // P(> d) = (1 - d / n)^2: median 0.29 n, 90th percentile 0.68 n. A neighbour in the same
  // Morton cells is a few indices away; one in the next slab up to about a slab's particles
  // (n / 10 here: 200 mm in slabs of 20 mm), so the 90th percentile stays below half the random
  // one and the median far below.
  std::vector<std::size_t> distance;
  for (const auto& [i, j] : close_pairs(p))
    distance.push_back(j - i);
  REQUIRE(distance.size() > p.size());
  std::sort(distance.begin(), distance.end());
  const double n = static_cast<double>(p.size());
  CHECK(static_cast<double>(distance[distance.size() / 2]) < 0.29 * n / 5.0);
  CHECK(static_cast<double>(distance[distance.size() * 9 / 10]) < 0.68 * n / 2.0);
}

TEST_CASE("Each bed's order halves it across its smaller section", "[virtual-tests][generate]") {
  // The same particles in the other order, from sort_spatially itself: the generator must
  // have picked the order with fewer pairs across the halves. The sections differ by 1.8x
  // (wide: pi R^2 against 2 R H of the loose 89 mm column) and 20x (tall: 2 R H of the loose
  // 985 mm column against pi R^2); 0.8 leaves room for a Morton halving that is ragged, not
  // flat, and is far beyond the count's noise of a few per cent.
  const bool wide = GENERATE(true, false);
  const double radius_m = wide ? 0.1 : 0.03;
  const GeneratedParticles g = column(radius_m, 0.0, 5);
  std::vector<ParticleDef> other = g.particles;
  sort_spatially(other, kCell_m, wide ? std::nullopt : std::optional<double>(0.0));
  const std::size_t chosen = pairs_across_half(g.particles);
  const std::size_t rejected = pairs_across_half(other);
  INFO("wide " << wide << ": " << chosen << " pairs across the chosen order's halves, " << rejected
               << " across the other's");
  CHECK(chosen > 0);
  CHECK(static_cast<double>(chosen) < 0.8 * static_cast<double>(rejected));
}
