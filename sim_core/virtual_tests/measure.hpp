#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "sim_core/world.hpp"

namespace wetbase::sim {

// Volume of the part of a sphere (centre height z, radius r) below the plane at height h:
// whole, none, or the spherical cap of height t = h - (z - r): pi t^2 (3 r - t) / 3.
inline double sphere_volume_below(double z, double r, double h) {
  if (z + r <= h)
    return 4.0 / 3.0 * std::numbers::pi * r * r * r;
  if (z - r >= h)
    return 0.0;
  const double t = h - (z - r);
  return std::numbers::pi * t * t * (3.0 * r - t) / 3.0;
}

// Solid fraction of the container between the floor and height h above it: particle volume
// below h (cut spheres by their cap volume) over the cylinder volume below h.
inline double solid_fraction_below(const World& w, double h_above_floor_m) {
  const ContainerDef& c = w.model().scene.container;
  const double h = c.floor_z_m + h_above_floor_m;
  double volume = 0.0;
  for (std::size_t i = 0; i < w.particle_count(); ++i) {
    volume += sphere_volume_below(w.state().position_m[i].z, w.model().radius_m[i], h);
  }
  return volume / (std::numbers::pi * c.cylinder_radius_m * c.cylinder_radius_m * h_above_floor_m);
}

// Highest particle top, over the particles within reach_m of the axis (all when reach_m <= 0).
inline double highest_top_m(const World& w, double reach_m) {
  double top = w.model().scene.container.floor_z_m;
  const auto& x = w.state().position_m;
  for (std::size_t i = 0; i < w.particle_count(); ++i) {
    const double r = w.model().radius_m[i];
    if (reach_m > 0 && std::hypot(x[i].x, x[i].y) > reach_m + r)
      continue;
    top = std::max(top, x[i].z + r);
  }
  return top;
}

// Fill height: mean top (z + r) of the highest 5 % of particles, above the floor.
inline double fill_height_m(const World& w) {
  std::vector<double> tops(w.particle_count());
  for (std::size_t i = 0; i < tops.size(); ++i) {
    tops[i] = w.state().position_m[i].z + w.model().radius_m[i];
  }
  const std::size_t k = std::max<std::size_t>(1, tops.size() / 20);
  std::partial_sort(tops.begin(), tops.begin() + static_cast<std::ptrdiff_t>(k), tops.end(),
                    std::greater<>());
  double sum = 0.0;
  for (std::size_t i = 0; i < k; ++i)
    sum += tops[i];
  return sum / static_cast<double>(k) - w.model().scene.container.floor_z_m;
}

// Mean height of the particle centres and mean particle speed: the bed quantities of the
// report's settling criterion and of the histories.
struct BedMeans {
  double height_m = 0.0;
  double speed_m_per_s = 0.0;
};
inline BedMeans bed_means(const World& w) {
  BedMeans m;
  const auto& s = w.state();
  const std::size_t n = w.particle_count();
  for (std::size_t i = 0; i < n; ++i) {
    m.height_m += s.position_m[i].z;
    m.speed_m_per_s += norm(s.velocity_m_per_s[i]);
  }
  m.height_m /= static_cast<double>(n);
  m.speed_m_per_s /= static_cast<double>(n);
  return m;
}

// Mean number of particle-particle contacts per particle (coordination number, 2 C / N).
inline double coordination_number(const World& w) {
  return 2.0 * static_cast<double>(w.contact_count()) / static_cast<double>(w.particle_count());
}

}  // namespace wetbase::sim
