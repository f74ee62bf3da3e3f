#pragma once

#include "sim_core/scene.hpp"
#include "sim_core/walls.hpp"

namespace wetbase::sim {

// Contact of a sphere with a vertically moving body whose reference height is body_z_m.
// Returns overlap_m = -kInfinite when the sphere is farther than range_m from the body, so
// distant particles cost one bounding test.
SurfaceContact body_contact(const BodyDef& body, double body_z_m, const Vec3& center,
                            double radius_m, double range_m);

// The first bounding test of body_contact, inline for the force pass's loop over the
// particles: the lowest point of either shape is body_z_m (a disc's bottom face, the cone-rod's
// tip), so a sphere whose centre lies more than radius + range below it cannot touch the body.
inline bool below_body(double body_z_m, const Vec3& center, double radius_m, double range_m) {
  return center.z < body_z_m - (radius_m + range_m);
}

// Downward load at time t from the piecewise-linear history (zero outside it).
double body_load_N(const BodyDef& body, double time_s);

}  // namespace wetbase::sim
