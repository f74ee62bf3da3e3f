#pragma once

// The report's presets of the virtual tests and what one run of each is worth.

#include <cmath>
#include <optional>
#include <string>

#include "sim_core/virtual_tests/procedure_def.hpp"

namespace wetbase::sim {

// The presets: "report" (Tables 11 / 12), "quick" (a small scene; docs/validation.md says how
// it differs) and "standard" (quick at the report's cylinder and plate). Throws
// std::invalid_argument for other names.
ProcedureDef procedure_preset(TestKind kind, Preset preset);
// The same by name: throws std::invalid_argument("preset: unknown ...") for other names.
ProcedureDef procedure_preset(TestKind kind, const std::string& preset);
// Specimen size x s: the cylinder's radius times s and the particle count times s^3 (the same
// depth in cylinder diameters); the LWD plate scales with the cylinder (their ratio stays, as
// in the set-ups of report appendix B), its mass, peak force and the lid's mass with the area
// (the same stresses), the drop cap with the fall's height. The DCP's cone keeps its size and
// the surcharge its depth.
void scale_specimen(ProcedureDef& def, double s);
// What one run of a preset is worth, as measured with `wetbase study accuracy` and the report
// runs on this machine (docs/accuracy.md, "The presets"; the files named in `source`), read
// from those committed files under bench/results (preset_figures.cpp). Results
// of an unmodified preset carry them, so that one run is not read more precisely than it is.
// NaN: not measured yet. Measured dry at the default friction.
struct PresetFigures {
  std::string quantity;  // the headline result they describe: deflection_um or dpi_mm_per_blow
  double mean = std::nan("");             // of the headline over `seeds` seeds
  double seed_sd_percent = std::nan("");  // sd of one run over those seeds, % of the mean
  int seeds = 0;
  // The automatic step against a quarter of it, and the report's settle tolerance against half
  // of it (means of 3 seeds per setting, %), each with its size in standard errors of the
  // difference: below about 2 it is not resolved from the seed spread.
  double step_error_percent = std::nan(""), step_error_standard_errors = std::nan("");
  double settle_error_percent = std::nan(""), settle_error_standard_errors = std::nan("");
  double wall_s_min = std::nan(""), wall_s_max = std::nan("");  // one run, 1 thread
  std::string source;
};
// std::nullopt for Preset::kCustom; throws std::runtime_error when the files are missing.
std::optional<PresetFigures> preset_figures(TestKind kind, Preset preset);

}  // namespace wetbase::sim
