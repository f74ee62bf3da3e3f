#include "sim_core/virtual_tests/moisture_law.hpp"

#include <stdexcept>

namespace wetbase::sim {

DemMoisture dem_moisture(MoistureModel model, [[maybe_unused]] const DemMoistureParameters& p) {
  DemMoisture out;
  out.law = NoMoisture{};
  switch (model) {
    case MoistureModel::kNone:
      return out;
#ifndef WETBASE_DRY_ONLY
    case MoistureModel::kExponential:
      out.law = p.exponential;
      return out;
    case MoistureModel::kSuction:
    case MoistureModel::kHybrid:
    case MoistureModel::kComposition: {
      SuctionMoisture su;
      su.suction_Pa = p.suction_Pa;
      out.law = su;
    }
      return out;
    case MoistureModel::kLiquidBridge:
      out.bridge = p.bridge;
      return out;
#else
    default:
      break;
#endif
  }
  throw std::invalid_argument(std::string("moisture model ") + moisture_model_name(model) +
                              " is not in this dry-only build");
}

}  // namespace wetbase::sim
