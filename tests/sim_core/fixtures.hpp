#pragma once

#include <cmath>

#include "sim_core/scene.hpp"
#include "sim_core/world.hpp"

namespace wetbase::test {

using namespace wetbase::sim;

// A scene with no container, no gravity and the given particles: for collision tests.
inline SceneDef free_space_scene() {
  SceneDef s;
  s.container.has_floor = false;
  s.container.has_cylinder = false;
  s.gravity_m_per_s2 = {0.0, 0.0, 0.0};
  return s;
}

inline ParticleDef sphere(Vec3 position, double radius, Vec3 velocity = {}) {
  ParticleDef p;
  p.position_m = position;
  p.radius_m = radius;
  p.velocity_m_per_s = velocity;
  return p;
}

inline bool near_rel(double got, double want, double rel) {
  return std::abs(got - want) <= rel * std::abs(want);
}

}  // namespace wetbase::test
