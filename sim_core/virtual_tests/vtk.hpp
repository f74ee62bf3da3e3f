#pragma once

#include <string>
#include <vector>

#include "sim_core/world.hpp"

namespace wetbase::sim {

struct VtkFrame;

// ParaView output: one VTU (unstructured grid of points) per frame with radius, velocity and
// speed, and a PVD collection indexing the frames by simulated time. Both are written to a
// temporary name and renamed, so a reader never sees a torn file.
void write_vtu(const World& w, const std::string& path);
void write_pvd(const std::string& path, const std::vector<VtkFrame>& frames);

}  // namespace wetbase::sim
