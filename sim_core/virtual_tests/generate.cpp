#include "sim_core/virtual_tests/generate.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <tuple>
#include <unordered_map>

#include "sim_core/virtual_tests/names.hpp"

namespace wetbase::sim {

std::vector<SizeClass> class5_mixture() {
  return {{0.15, 0.011, 0.1, kGraniteMaterial},
          {0.46, 0.0065, 0.1, kGraniteMaterial},
          {0.39, 0.0035, 0.1, kGraniteMaterial}};
}

std::vector<SizeClass> mono10_mixture() {
  return {{1.0, 0.005, 0.1, kGraniteMaterial}};
}

std::vector<SizeClass> named_mixture(const std::string& name) {
  // Table 15 gives diameters; SizeClass holds radii.
  const auto three = [](double f22, double f13, double f7) {
    std::vector<SizeClass> m;
    if (f22 > 0)
      m.push_back({f22, 0.011, 0.1, kGraniteMaterial});
    if (f13 > 0)
      m.push_back({f13, 0.0065, 0.1, kGraniteMaterial});
    if (f7 > 0)
      m.push_back({f7, 0.0035, 0.1, kGraniteMaterial});
    return m;
  };
  if (name == "class5")
    return class5_mixture();
  if (name == "mono10")
    return mono10_mixture();
  if (name == "bi1")
    return three(0.15, 0.0, 0.85);
  if (name == "bi2")
    return three(0.0, 0.075, 0.925);
  if (name == "tri1")
    return three(0.15, 0.46, 0.39);
  std::string names;
  for (const std::string& n : mixture_names())
    names += (names.empty() ? "" : ", ") + n;
  throw std::invalid_argument("mixture: unknown name '" + name + "' (allowed: " + names + ")");
}

const std::vector<std::string>& mixture_names() {
  static const std::vector<std::string> names{"class5", "mono10", "bi1", "bi2", "tri1"};
  return names;
}

Gradation mixture_gradation(const std::vector<SizeClass>& mixture, double fines_mass_fraction,
                            const double (&fines_passing_fraction)[3]) {
  if (!(fines_mass_fraction >= 0 && fines_mass_fraction < 1)) {
    throw std::invalid_argument("fines_fraction: must be in [0, 1)");
  }
  double total = 0.0;
  for (const SizeClass& k : mixture)
    total += k.volume_fraction;
  if (!(total > 0))
    throw std::invalid_argument("mixture: needs at least one class with a volume fraction > 0");
  Gradation g;
  // All particles share one density here, so volume shares are mass shares.
  for (int s = 0; s < 4; ++s) {
    double coarse_passing = 0.0;
    for (const SizeClass& k : mixture) {
      if (2e3 * k.mean_radius_m <= Gradation::kSieves_mm[s])
        coarse_passing += k.volume_fraction / total;
    }
    // At most 100 %: the class shares, each normalised, can sum to an ulp above 1.
    g.percent_passing[s] = std::min(
        100.0, 100.0 * ((1.0 - fines_mass_fraction) * coarse_passing + fines_mass_fraction));
  }
  for (int s = 0; s < 3; ++s) {
    // Nothing below 4.75 mm: nothing passes the finer sieves, known even without the fines'
    // gradation.
    g.percent_passing[4 + s] =
        fines_mass_fraction == 0.0 ? 0.0 : 100.0 * fines_mass_fraction * fines_passing_fraction[s];
  }
  return g;
}

std::uint32_t particle_count_for_fill(const std::vector<SizeClass>& mixture,
                                      double cylinder_radius_m, double fill_height_m,
                                      double solid_fraction) {
  if (!(fill_height_m > 0))
    throw std::invalid_argument("fill_height_mm: must be > 0");
  double total = 0.0, mean_volume_inverse = 0.0;
  for (const SizeClass& k : mixture)
    total += k.volume_fraction;
  // Particles per unit solid volume: sum over classes of share / <volume>.
  for (const SizeClass& k : mixture) {
    const double r3 = std::pow(k.mean_radius_m, 3) * (1 + k.relative_spread * k.relative_spread);
    mean_volume_inverse += k.volume_fraction / total / (4.0 / 3.0 * std::numbers::pi * r3);
  }
  const double solid =
      std::numbers::pi * cylinder_radius_m * cylinder_radius_m * fill_height_m * solid_fraction;
  return static_cast<std::uint32_t>(std::max(1.0, std::round(solid * mean_volume_inverse)));
}

namespace {

// Uniform random number in [0, 1) from the engine, by hand so that the sequence does not depend
// on the standard library's distribution implementation.
double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Spreads the low 21 bits of v so that two zero bits follow each (Morton interleaving).
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

}  // namespace

// Orders particles along a Morton (Z-order) curve of cells of edge cell_m, ties by the current
// order, and with vertical_split_x_m first by vertical slabs two cells wide along x, one slab
// boundary on that plane. Neighbours then sit close together in memory, in the engine's
// particle arrays and its pair list, and a contiguous range of particles (the engine's threads
// each take one) is a compact region: bounded by about vertical planes with the slabs, and
// about horizontal planes without them in a column taller than wide, whose key's top bits are
// height bits. A drop compresses the column mostly vertically, so the settled bed keeps both
// (docs/decisions.md#particle-order).
void sort_spatially(std::vector<ParticleDef>& particles, double cell_m,
                    std::optional<double> vertical_split_x_m) {
  if (particles.empty())
    return;
  Vec3 lo = particles.front().position_m;
  for (const ParticleDef& p : particles) {
    lo = {std::min(lo.x, p.position_m.x), std::min(lo.y, p.position_m.y),
          std::min(lo.z, p.position_m.z)};
  }
  const auto cell = [&](double v, double origin) {
    return static_cast<std::uint64_t>(std::max(0.0, std::floor((v - origin) / cell_m)));
  };
  struct Key {
    std::int64_t slab;
    std::uint64_t morton;
    std::uint32_t index;
    bool operator<(const Key& o) const {
      return std::tie(slab, morton, index) < std::tie(o.slab, o.morton, o.index);
    }
  };
  std::vector<Key> keys(particles.size());
  for (std::uint32_t i = 0; i < particles.size(); ++i) {
    const Vec3& x = particles[i].position_m;
    const std::int64_t slab =
        vertical_split_x_m
            ? static_cast<std::int64_t>(std::floor((x.x - *vertical_split_x_m) / (2.0 * cell_m)))
            : 0;
    keys[i] = {slab,
               spread_bits(cell(x.x, lo.x)) | spread_bits(cell(x.y, lo.y)) << 1 |
                   spread_bits(cell(x.z, lo.z)) << 2,
               i};
  }
  std::sort(keys.begin(), keys.end());
  std::vector<ParticleDef> sorted;
  sorted.reserve(particles.size());
  for (const Key& key : keys)
    sorted.push_back(particles[key.index]);
  particles = std::move(sorted);
}

GeneratedParticles generate_in_cylinder(const GenerateDef& def, std::mt19937_64& rng) {
  if (def.classes.empty() || def.classes.size() > 5) {
    throw std::invalid_argument("classes: must list 1 to 5 size classes");
  }
  if (def.count == 0)
    throw std::invalid_argument("count: must be > 0");
  if (!(def.cylinder_radius_m > 0))
    throw std::invalid_argument("cylinder_radius_m: must be > 0");
  if (!(def.solid_fraction > 0 && def.solid_fraction <= 0.5)) {
    throw std::invalid_argument("solid_fraction: must be in (0, 0.5] for a loose start");
  }
  double total_fraction = 0.0;
  double max_radius = 0.0;
  for (std::size_t c = 0; c < def.classes.size(); ++c) {
    const SizeClass& k = def.classes[c];
    const std::string f = "classes[" + std::to_string(c) + "].";
    if (!(k.volume_fraction > 0))
      throw std::invalid_argument(f + "volume_fraction: must be > 0");
    if (!(k.mean_radius_m > 0))
      throw std::invalid_argument(f + "mean_radius_m: must be > 0");
    if (!(k.relative_spread >= 0 && k.relative_spread < 1)) {
      throw std::invalid_argument(f + "relative_spread: must be in [0, 1)");
    }
    total_fraction += k.volume_fraction;
    max_radius = std::max(max_radius, k.mean_radius_m * (1 + k.relative_spread));
  }
  if (2 * max_radius >= def.cylinder_radius_m * 2) {
    throw std::invalid_argument("cylinder_radius_m: must exceed the largest particle diameter");
  }

  // Number shares from volume shares: n_k ~ phi_k / <r^3>_k, with <r^3> = r^3 (1 + s^2) for a
  // radius uniform in r (1 +/- s). Counts by largest remainder so they add up exactly.
  std::vector<double> weight(def.classes.size());
  double weight_sum = 0.0;
  for (std::size_t c = 0; c < def.classes.size(); ++c) {
    const SizeClass& k = def.classes[c];
    const double r3 = std::pow(k.mean_radius_m, 3) * (1 + k.relative_spread * k.relative_spread);
    weight[c] = k.volume_fraction / total_fraction / r3;
    weight_sum += weight[c];
  }
  GeneratedParticles out;
  out.count_per_class.assign(def.classes.size(), 0);
  std::vector<std::pair<double, std::size_t>> remainder;
  std::uint32_t assigned = 0;
  for (std::size_t c = 0; c < def.classes.size(); ++c) {
    const double exact = def.count * weight[c] / weight_sum;
    out.count_per_class[c] = static_cast<std::uint32_t>(std::floor(exact));
    assigned += out.count_per_class[c];
    remainder.push_back({exact - std::floor(exact), c});
  }
  std::sort(remainder.begin(), remainder.end(), [](const auto& a, const auto& b) {
    return a.first > b.first || (a.first == b.first && a.second < b.second);
  });
  for (std::size_t k = 0; assigned < def.count; ++k, ++assigned) {
    ++out.count_per_class[remainder[k % remainder.size()].second];
  }

  std::vector<ParticleDef> particles;
  particles.reserve(def.count);
  double solid_volume = 0.0;
  for (std::size_t c = 0; c < def.classes.size(); ++c) {
    const SizeClass& k = def.classes[c];
    for (std::uint32_t p = 0; p < out.count_per_class[c]; ++p) {
      ParticleDef d;
      d.radius_m = k.mean_radius_m * (1 + k.relative_spread * (2 * uniform01(rng) - 1));
      d.material = k.material;
      solid_volume += 4.0 / 3.0 * std::numbers::pi * std::pow(d.radius_m, 3);
      particles.push_back(d);
    }
  }
  // Largest first: random sequential addition jams much later that way.
  std::stable_sort(
      particles.begin(), particles.end(),
      [](const ParticleDef& a, const ParticleDef& b) { return a.radius_m > b.radius_m; });

  const double area = std::numbers::pi * def.cylinder_radius_m * def.cylinder_radius_m;
  double height = std::max(solid_volume / (def.solid_fraction * area), 2.2 * max_radius);

  // Hash grid of placed particles, cell = largest diameter incl. clearance.
  const double cell = 2.0 * max_radius * (1.0 + def.clearance_fraction);
  const auto key = [](long long x, long long y, long long z) {
    return (x * 73856093LL) ^ (y * 19349663LL) ^ (z * 83492791LL);
  };
  std::unordered_map<long long, std::vector<std::uint32_t>> grid;
  const auto cell_of = [&](double v) { return static_cast<long long>(std::floor(v / cell)); };

  for (std::uint32_t idx = 0; idx < particles.size(); ++idx) {
    ParticleDef& p = particles[idx];
    const double r = p.radius_m;
    const double reach_xy = def.cylinder_radius_m - r * (1 + def.clearance_fraction);
    bool placed = false;
    for (int attempt = 0; !placed; ++attempt) {
      if (attempt > 0 && attempt % 200 == 0)
        height *= 1.02;  // crowded: let the column grow
      // Uniform point in the disc of radius reach_xy.
      const double rho = reach_xy * std::sqrt(uniform01(rng));
      const double phi = 2.0 * std::numbers::pi * uniform01(rng);
      const Vec3 c{def.center_x_m + rho * std::cos(phi), def.center_y_m + rho * std::sin(phi),
                   def.z_bottom_m + r * (1 + def.clearance_fraction) +
                       uniform01(rng) * std::max(0.0, height - 2 * r)};
      const long long cx = cell_of(c.x), cy = cell_of(c.y), cz = cell_of(c.z);
      bool free = true;
      for (long long z = cz - 1; z <= cz + 1 && free; ++z) {
        for (long long y = cy - 1; y <= cy + 1 && free; ++y) {
          for (long long x = cx - 1; x <= cx + 1 && free; ++x) {
            const auto it = grid.find(key(x, y, z));
            if (it == grid.end())
              continue;
            for (std::uint32_t other : it->second) {
              const ParticleDef& q = particles[other];
              const double gap =
                  (r + q.radius_m) + def.clearance_fraction * std::min(r, q.radius_m);
              if (norm_sq(q.position_m - c) < gap * gap) {
                free = false;
                break;
              }
            }
          }
        }
      }
      if (free) {
        p.position_m = c;
        grid[key(cx, cy, cz)].push_back(idx);
        out.column_top_m = std::max(out.column_top_m, c.z + r);
        placed = true;
      }
    }
  }
  // The threads' blocks are halves of this order, so it should cut the settled bed along its
  // smaller section: a vertical plane through the axis (2 R H) for a wide bed like the LWD's
  // (260 mm wide, 170 mm high), the plain Morton curve for a tall one like the DCP's (150 mm
  // wide, 610 mm high), whose top bits are height bits, so that it halves about horizontally
  // (pi R^2). The settled height is estimated at a solid fraction of 0.63, within the 0.60-0.654
  // of report Tables 13 and 14; only the side of the threshold matters.
  constexpr double kSettledSolidFraction = 0.63;
  const double settled_height_m = solid_volume / (kSettledSolidFraction * area);
  const bool wide = 2.0 * def.cylinder_radius_m * settled_height_m < area;
  sort_spatially(particles, cell, wide ? std::optional<double>(def.center_x_m) : std::nullopt);
  out.particles = std::move(particles);
  return out;
}

}  // namespace wetbase::sim
