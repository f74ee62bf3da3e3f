#pragma once

// Physical moisture inputs -> a procedure's moisture law, without JSON: the function the CLI
// (through the scene format's "moisture" object, scene_json.cpp) and an HTTP handler call
// alike. It composes calib (Gupta-Larson suction from composition, the report's first-order
// maps GN(mu), w(tau)) with the virtual tests' law from DEM parameters (moisture_law.hpp).

#include <array>
#include <optional>
#include <stdexcept>
#include <string>

#include "calib/soil_water.hpp"
#include "calib/translation.hpp"
#include "sim_core/liquid_bridge.hpp"
#include "sim_core/virtual_tests/moisture_law.hpp"
#include "sim_core/virtual_tests/names.hpp"

namespace wetbase::service {

// The inputs of each model (docs/moisture.md), as the scene format's fields; units in names.
struct MoistureInputs {
  sim::MoistureModel model = sim::MoistureModel::kNone;
  // exponential: the law's own parameters (0 decay length: the volume-averaged radius)
  double max_force_N = 0.0, bulk_radius_m = 0.0, critical_half_separation_m = 0.0;
  // suction: suction_kPa; hybrid: suction_kPa or moisture_pct (w -> tau), and grading_number
  // (GN -> mu); liquid-bridge: moisture_pct
  std::optional<double> suction_kPa, moisture_pct, grading_number;
  // composition: Gupta-Larson of the fine mixture, scaled to the DEM by eq 18
  double moisture_vol_pct = 0.0, silt_pct = 0.0, clay_pct = 0.0, organic_matter_pct = 0.0;
  double bulk_density_g_per_cm3 = 1.6;
  double dem_to_prototype_size_ratio = calib::kReportDemToPrototypeSizeRatio;
  bool include_suspect_rows = false;
  // liquid-bridge: at most one of the three surface-tension inputs (none: gamma*)
  std::optional<double> surface_tension_factor, surface_tension_N_per_m, prototype_diameter_mm;
  double dem_diameter_mm = 10.0;  // with prototype_diameter_mm (eq 13)
  double liquid_surface_tension_N_per_m = sim::kWaterSurfaceTensionNPerM;
  double contact_angle_deg = 0.0;
};

// The model parameters derived from the inputs (echoed in results).
struct MoistureDerived {
  std::optional<std::string> map;  // hybrid from w or GN: which maps
  std::optional<double> friction;  // hybrid with grading_number
  std::optional<double> suction_kPa, prototype_suction_kPa, sand_pct;
  std::optional<std::array<double, 2>> gupta_larson_rows_bar;  // wetter, drier
  std::optional<bool> skipped_suspect_row;
  std::optional<std::string> gupta_larson_table;
  std::optional<double> surface_tension_N_per_m;
};

struct ResolvedMoisture {
  sim::MoistureModel model = sim::MoistureModel::kNone;
  sim::MoistureLaw law;  // the engine law (liquid bridges: sized later from the particles)
  std::optional<sim::LiquidBridgeSpec> bridge;
  std::optional<double> friction;  // hybrid with grading_number: mu from the map
  MoistureDerived derived;
};

// Inputs that do not make a law: field() names the input ("moisture_pct"; "law" for the model
// or the data behind it).
class MoistureError : public std::invalid_argument {
 public:
  MoistureError(std::string field, const std::string& message)
      : std::invalid_argument(message), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

// kind selects the LWD or DCP maps of a hybrid model given moisture_pct or grading_number.
// The inputs' own ranges are the caller's (scene_json.cpp checks them); this checks what
// depends on several of them or on the maps and tables. Throws MoistureError.
ResolvedMoisture resolve_moisture(const MoistureInputs& in, std::optional<sim::TestKind> kind);

// The report's printed first-order maps GN(mu), w(tau) (eqs 26-29 LWD, 33-35 DCP).
calib::Maps report_first_order_maps(sim::TestKind kind);

// The Gupta-Larson table the composition model reads ($WETBASE_GUPTA_LARSON_TABLE or the
// repository's data/moisture/gupta-larson-1979.csv).
std::string gupta_larson_path();

}  // namespace wetbase::service
