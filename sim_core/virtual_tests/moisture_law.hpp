#pragma once

// A procedure's moisture law from DEM parameters. The physical inputs (a suction from soil
// composition, the report's maps from moisture content and grading number, eq 13's scaled
// surface tension) are turned into these parameters by the service (service/moisture.hpp),
// which may use calib; this layer may not.

#include <optional>

#include "sim_core/moisture.hpp"
#include "sim_core/virtual_tests/names.hpp"

namespace wetbase::sim {

struct DemMoistureParameters {
  double suction_Pa = 0.0;          // suction, hybrid, composition: tau_DEM of eq 19
  ExponentialMoisture exponential;  // exponential (Model IV, report Fig 106)
  LiquidBridgeSpec bridge;          // liquid-bridge (Model I): sized from the settled specimen
};

struct DemMoisture {
  MoistureLaw law;  // the engine law (liquid bridges: NoMoisture until sized)
  std::optional<LiquidBridgeSpec> bridge;
};

// Throws std::invalid_argument for a model this build does not compile (WETBASE_DRY_ONLY).
DemMoisture dem_moisture(MoistureModel model, const DemMoistureParameters& p);

}  // namespace wetbase::sim
