#pragma once

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "sim_core/scene.hpp"

namespace wetbase::service {

// Invalid scene JSON; field() is a JSON path such as "bodies[0].mass_kg".
class InputError : public std::invalid_argument {
 public:
  InputError(std::string field, const std::string& message)
      : std::invalid_argument(field + ": " + message), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

// What `wetbase run` needs besides the engine scene.
struct RunSpec {
  sim::SceneDef scene;
  double duration_s = 0.0;        // simulated time to run (unit: s)
  bool output_particles = false;  // include per-particle positions and velocities
};

// Parses and validates a scene document. Unknown fields, wrong types, non-finite numbers and
// out-of-range values are rejected with an InputError naming the field and the allowed range;
// range checks of the engine (sim::validate_scene) are reported the same way.
RunSpec parse_run_spec(const nlohmann::json& doc);
RunSpec parse_run_spec_text(const std::string& text);

}  // namespace wetbase::service
