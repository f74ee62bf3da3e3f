#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "sim_core/world.hpp"

namespace wetbase::service {

std::string hex64(std::uint64_t v);

// Final-state summary of a world (time, step, energies, contacts, bodies, hash), optionally with
// every particle's position and velocity.
nlohmann::json world_summary(const sim::World& w, bool with_particles);

}  // namespace wetbase::service
