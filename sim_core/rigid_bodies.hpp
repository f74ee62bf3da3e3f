#pragma once

#include "sim_core/scene.hpp"
#include "sim_core/walls.hpp"

namespace wetbase::sim {

// Contact of a sphere with a vertically moving body whose reference height is body_z_m.
// Returns overlap_m = -kInfinite when the sphere is farther than range_m from the body, so
// distant particles cost one bounding test.
SurfaceContact body_contact(const BodyDef& body, double body_z_m, const Vec3& center,
                            double radius_m, double range_m);

// Downward load at time t from the piecewise-linear history (zero outside it).
double body_load_N(const BodyDef& body, double time_s);

}  // namespace wetbase::sim
