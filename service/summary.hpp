#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim_core/world.hpp"

namespace wetbase::service {

std::string hex64(std::uint64_t v);
// A finite number, or JSON null for NaN and infinities (JSON has no NaN).
nlohmann::json number_or_null(double v);
// The same for each element: a JSON array with null where v has NaN or an infinity.
nlohmann::json numbers_or_null(const std::vector<double>& v);

// Final-state summary of a world (time, step, energies, contacts, bodies, hash), optionally with
// every particle's position and velocity.
nlohmann::json world_summary(const sim::World& w, bool with_particles);

}  // namespace wetbase::service
