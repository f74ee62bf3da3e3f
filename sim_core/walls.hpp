#pragma once

#include <cmath>

#include "sim_core/material.hpp"
#include "sim_core/scene.hpp"
#include "sim_core/vec3.hpp"

namespace wetbase::sim {

// Where a sphere meets a rigid surface: the normal points from the sphere centre to the
// surface, overlap > 0 means touching. surface_radius_m is the surface's radius of curvature
// in the Hertz formulas (kInfinite for flat faces, walls and body sides, memo eq 17).
struct SurfaceContact {
  Vec3 normal;
  double overlap_m = -kInfinite;
  double surface_radius_m = kInfinite;
};

// Floor plane z = floor_z: contact from below the sphere.
inline SurfaceContact floor_contact(const ContainerDef& c, const Vec3& center, double radius_m) {
  return {{0.0, 0.0, -1.0}, radius_m - (center.z - c.floor_z_m), kInfinite};
}

// Inner surface of the vertical cylinder.
inline SurfaceContact cylinder_contact(const ContainerDef& c, const Vec3& center, double radius_m) {
  const double dx = center.x - c.center_x_m;
  const double dy = center.y - c.center_y_m;
  const double rho = std::sqrt(dx * dx + dy * dy);
  SurfaceContact s;
  s.normal = rho > 0.0 ? Vec3{dx / rho, dy / rho, 0.0} : Vec3{1.0, 0.0, 0.0};
  s.overlap_m = radius_m - (c.cylinder_radius_m - rho);
  return s;
}

// The contact's lever (from the sphere centre to the contact point, along the normal), the
// relative velocity there (surface's minus sphere's) and the spin about the normal, for a
// sphere of radius_m moving at v and spinning at w against a surface moving at
// surface_velocity (without rotation). One formula for the force pass's scalar lanes (bodies)
// and its wall batches, so that both give the same bits.
struct SurfaceMotion {
  double lever_length_m;
  Vec3 velocity_m_per_s;
  double normal_spin_rad_per_s;
};
inline SurfaceMotion surface_motion(const SurfaceContact& sc, double radius_m, const Vec3& v,
                                    const Vec3& w, const Vec3& surface_velocity) {
  const double lever_length = radius_m - 0.5 * sc.overlap_m;
  const Vec3 lever = lever_length * sc.normal;
  return {lever_length, surface_velocity - (v + cross(w, lever)), 0.5 * dot(w, sc.normal)};
}

}  // namespace wetbase::sim
