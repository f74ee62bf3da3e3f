#include "service/moisture.hpp"

#include <cstdlib>
#include <numbers>

namespace wetbase::service {

namespace {

// Model III ("hybrid") with physical inputs: tau from w and mu from GN by the report's maps.
void resolve_hybrid_maps(const MoistureInputs& in, sim::TestKind kind, double& suction_Pa,
                         ResolvedMoisture& out) {
  const calib::Maps maps = report_first_order_maps(kind);
  out.derived.map = kind == sim::TestKind::kLwd
                        ? "report first-order translation, eqs 27 and 29 (LWD)"
                        : "report first-order translation, eqs 34 and 35 (DCP)";
  if (in.moisture_pct) {
    try {
      suction_Pa = 1e3 * maps.tau_kPa(*in.moisture_pct);
    } catch (const std::domain_error& e) {
      throw MoistureError("moisture_pct", e.what());
    }
  }
  if (in.grading_number) {
    try {
      out.friction = maps.mu(*in.grading_number);
    } catch (const std::domain_error& e) {
      throw MoistureError("grading_number", e.what());
    }
    if (!(*out.friction > 0.0 && *out.friction <= 2.0))
      throw MoistureError("grading_number",
                          "maps to a friction outside (0, 2]: " + std::to_string(*out.friction));
    out.derived.friction = *out.friction;
  }
}

// Suction and hybrid: tau as given, or from the maps.
double resolve_suction_Pa(const MoistureInputs& in, std::optional<sim::TestKind> kind,
                          ResolvedMoisture& out) {
  double suction_Pa = 1e3 * in.suction_kPa.value_or(0.0);
  if (in.model == sim::MoistureModel::kHybrid && (in.moisture_pct || in.grading_number)) {
    if (!kind)
      throw MoistureError("law",
                          "hybrid with moisture_pct or grading_number needs an "
                          "lwd or dcp procedure (the maps differ per test)");
    if (in.moisture_pct && in.suction_kPa)
      throw MoistureError("moisture_pct", "give either moisture_pct or suction_kPa");
    resolve_hybrid_maps(in, *kind, suction_Pa, out);
  }
  out.derived.suction_kPa = suction_Pa / 1e3;
  return suction_Pa;
}

// Model II: Gupta-Larson suction of the fine mixture, scaled to the DEM by eq 18.
double resolve_composition_Pa(const MoistureInputs& in, ResolvedMoisture& out) {
  calib::SoilComposition c;
  c.silt_pct = in.silt_pct;
  c.clay_pct = in.clay_pct;
  c.organic_matter_pct = in.organic_matter_pct;
  if (c.silt_pct + c.clay_pct > 100.0)
    throw MoistureError("clay_pct", "silt_pct + clay_pct must be at most 100 %");
  c.sand_pct = 100.0 - c.silt_pct - c.clay_pct;
  c.bulk_density_g_per_cm3 = in.bulk_density_g_per_cm3;
  calib::SuctionEstimate est;
  try {
    est = calib::suction_from_moisture(calib::load_gupta_larson(gupta_larson_path()), c,
                                       in.moisture_vol_pct / 100.0, in.include_suspect_rows);
  } catch (const std::invalid_argument& e) {
    throw MoistureError("moisture_vol_pct", e.what());
  } catch (const std::runtime_error& e) {
    throw MoistureError("law", e.what());
  }
  const double suction_Pa =
      1e3 * calib::dem_suction_kPa(est.suction_kPa, in.dem_to_prototype_size_ratio);
  out.derived.prototype_suction_kPa = est.suction_kPa;
  out.derived.suction_kPa = suction_Pa / 1e3;
  out.derived.sand_pct = c.sand_pct;
  out.derived.gupta_larson_rows_bar = {est.wetter_row_bar, est.drier_row_bar};
  out.derived.skipped_suspect_row = est.skipped_suspect_row;
  out.derived.gupta_larson_table = gupta_larson_path();
  return suction_Pa;
}

// Model I: the bridges' water and surface tension (gamma*, a multiple of it, or eq 13).
sim::LiquidBridgeSpec resolve_bridge(const MoistureInputs& in, ResolvedMoisture& out) {
  sim::LiquidBridgeSpec b;
  b.moisture_fraction = in.moisture_pct.value_or(0.0) / 100.0;
  if (int(in.surface_tension_factor.has_value()) + int(in.surface_tension_N_per_m.has_value()) +
          int(in.prototype_diameter_mm.has_value()) >
      1)
    throw MoistureError("surface_tension_factor",
                        "give one of surface_tension_factor, surface_tension_N_per_m, "
                        "prototype_diameter_mm");
  if (in.surface_tension_N_per_m)
    b.surface_tension_N_per_m = *in.surface_tension_N_per_m;
  else if (in.prototype_diameter_mm)
    b.surface_tension_N_per_m = sim::scaled_surface_tension_N_per_m(
        in.liquid_surface_tension_N_per_m, in.dem_diameter_mm, *in.prototype_diameter_mm);
  else
    b.surface_tension_N_per_m =
        sim::kReferenceSurfaceTensionNPerM * in.surface_tension_factor.value_or(1.0);
  b.contact_angle_rad = in.contact_angle_deg * std::numbers::pi / 180.0;
  out.derived.surface_tension_N_per_m = b.surface_tension_N_per_m;
  return b;
}

}  // namespace

ResolvedMoisture resolve_moisture(const MoistureInputs& in, std::optional<sim::TestKind> kind) {
  ResolvedMoisture out;
  out.model = in.model;
  sim::DemMoistureParameters dem;
  switch (in.model) {
    case sim::MoistureModel::kNone:
      break;
    case sim::MoistureModel::kExponential:
      dem.exponential.max_force_N = in.max_force_N;
      dem.exponential.bulk_radius_m = in.bulk_radius_m;
      dem.exponential.critical_half_separation_m = in.critical_half_separation_m;
      break;
    case sim::MoistureModel::kSuction:
    case sim::MoistureModel::kHybrid:
      dem.suction_Pa = resolve_suction_Pa(in, kind, out);
      break;
    case sim::MoistureModel::kComposition:
      dem.suction_Pa = resolve_composition_Pa(in, out);
      break;
    case sim::MoistureModel::kLiquidBridge:
      dem.bridge = resolve_bridge(in, out);
      break;
  }
  try {
    sim::DemMoisture law = sim::dem_moisture(in.model, dem);
    out.law = law.law;
    out.bridge = law.bridge;
  } catch (const std::invalid_argument& e) {
    throw MoistureError("law", e.what());
  }
  return out;
}

calib::Maps report_first_order_maps(sim::TestKind kind) {
  // The report's printed maps: eqs 26 and 28 (LWD; inverses eqs 27 and 29), eqs 33 and 35 (DCP;
  // inverses eqs 34 and 35). tests/calib/test_translation.cpp derives them from eqs 23-25, 30-32.
  return kind == sim::TestKind::kLwd ? calib::Maps{2.67, 0.0683, 18.5, 0.0, 2.26}
                                     : calib::Maps{3.61, 0.00977, 9.20, 131.0, 0.673};
}

std::string gupta_larson_path() {
  if (const char* p = std::getenv("WETBASE_GUPTA_LARSON_TABLE"); p && *p)
    return p;
  return WETBASE_DEFAULT_MOISTURE_TABLE;
}

}  // namespace wetbase::service
