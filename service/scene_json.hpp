#pragma once

#include <optional>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "calib/grading.hpp"
#include "calib/translation.hpp"
#include "service/moisture.hpp"
#include "sim_core/scene.hpp"
#include "sim_core/virtual_tests/procedures.hpp"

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
// The whole text of an input file; InputError("(file)", "cannot read PATH") when unreadable.
std::string read_input_file(const std::string& path);

// A procedure scene (`wetbase lwd|dcp --scene FILE`): the run format's materials, container
// radius, seed, generate {mixture | classes, count, solid_fraction}, moisture, friction,
// damping, step and threads, plus a "procedure" object with the procedure's settings (see
// docs/virtual-tests.md). Starts from the preset named in procedure.preset, else
// default_preset. Particles and bodies are refused: the procedure makes its own.
sim::ProcedureDef parse_procedure_spec(const nlohmann::json& doc, sim::TestKind kind,
                                       const std::string& default_preset);
sim::ProcedureDef parse_procedure_spec_text(const std::string& text, sim::TestKind kind,
                                            const std::string& default_preset);
// A "moisture" object: {"law": none | exponential | suction | hybrid | composition |
// liquid-bridge, ...} with the law's engine parameters or physical inputs (docs/moisture.md).
struct MoistureInput {
  sim::MoistureModel model = sim::MoistureModel::kNone;
  sim::MoistureLaw law;  // the engine law (liquid bridges: sized later from the particles)
  std::optional<sim::LiquidBridgeSpec> bridge;
  std::optional<double> friction;                     // hybrid with grading_number: mu from the map
  nlohmann::json inputs;                              // the object as given
  nlohmann::json derived = nlohmann::json::object();  // model parameters derived from it
};
// kind selects the LWD or DCP maps of a hybrid model given moisture_pct or grading_number.
// read_moisture_inputs (the object's fields and ranges) then resolve_moisture (moisture.hpp);
// errors as InputError("moisture.FIELD", ...).
MoistureInput parse_moisture_input(const nlohmann::json& moisture,
                                   std::optional<sim::TestKind> kind);
MoistureInputs read_moisture_inputs(const nlohmann::json& moisture);

// Grading numbers (report eq 1, B.1) of a DEM mixture's sieve analysis, as results carry them:
// the fine and total numbers NaN when the fines' own gradation is not given.
calib::GradingNumbers mixture_grading_numbers(const sim::Gradation& g);

// The definition in that format; parses back to the same definition.
nlohmann::json procedure_to_json(const sim::ProcedureDef& def);
// Whether the definition is its named preset's, up to what a sweep point or a run sets (seed,
// moisture law, friction, threads, hold): then the preset's measured figures describe it.
bool is_unmodified_preset(const sim::ProcedureDef& def);

}  // namespace wetbase::service
