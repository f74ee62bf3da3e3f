#pragma once

// What a virtual LWD or DCP test is: the specimen, the compaction, the instrument, the laws.
// Plain data (presets.hpp builds the report's; the service parses and writes them as JSON).

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sim_core/moisture.hpp"
#include "sim_core/scene.hpp"
#include "sim_core/virtual_tests/generate.hpp"
#include "sim_core/virtual_tests/names.hpp"
#include "sim_core/virtual_tests/settle.hpp"

namespace wetbase::sim {

// The report's virtual LWD and DCP tests (chapter 4; chapter 9 and appendix C for the numbers):
// a dry specimen is dropped and settled (cached), moisture and the sweep point's friction are
// switched on, a lid or surcharge compacts it, then the instrument is loaded. Every phase ends
// when settled (SettleMonitor) or at its cap and records which.

// How the loose particles start: suspended in a tall column (the report) or packed loosely
// just above the floor (faster; its effect on the packing: docs/decisions.md#quick-compact-start).
struct SpecimenDef {
  std::string mixture_name = "mono10";
  std::vector<SizeClass> mixture = mono10_mixture();
  std::uint32_t particle_count = 1000;
  double cylinder_radius_m = 0.13;
  double start_solid_fraction = 0.1;  // of the generated column: lower = taller suspension
  std::uint64_t seed = 1;
  double fines_fraction = 0.0;  // mass share of the material below 4.75 mm, not resolved
  double fines_passing_fraction[3] = {std::nan(""), std::nan(""), std::nan("")};
  double drop_cap_s = 1.5;
  double drop_min_s = 0.05;  // the bed cannot be settled before it has fallen
};

// A disc dropped repeatedly on the bed (LWD lid; DCP surcharge, which stays on).
struct CompactionDef {
  double mass_kg = 15.0;
  double thickness_m = 0.036;
  double lift_height_m = 0.02;
  int max_impacts = 4;
  int min_impacts = 2;
  double impact_cap_s = 0.5;
  bool impact_ends_when_settled = false;  // report: every impact lasts impact_cap_s
  double impact_min_s = 0.05;
  double solid_fraction_tolerance = 0.001;
  double settle_after_removal_cap_s = 0.5;  // LWD: the lid is removed, the bed settles
};

struct TriangularPulse {
  double peak_force_N = 6280.0;
  double rise_s = 0.02;
  double fall_s = 0.02;
};

struct LwdDef {
  double plate_radius_m = 0.1;
  double plate_mass_kg = 15.0;
  double plate_thickness_m = 0.061;  // 15 kg of steel over 200 mm
  double placement_gap_m = 0.001;    // released from rest this far above the highest particle
  double placement_cap_s = 0.5;
  TriangularPulse pulse;
  double cycle_cap_s = 0.5;
  bool cycle_ends_when_settled = true;
  int seating_cycles = 3;
  int min_measured_cycles = 3;
  int max_measured_cycles = 10;
  double peak_change_tolerance = 0.05;
  // Eq 3: E = 2 r_p sigma (1 - nu_s^2) 1e6 D / Delta, sigma = peak force / plate area.
  double soil_poisson_ratio = 0.35;
  double plate_rigidity_factor = 0.79;
};

struct DcpDef {
  double surcharge_depth_m = 0.6;  // the loose layer it stands for (mass from its weight)
  double surcharge_solid_fraction = 0.6;
  double surcharge_density_kg_per_m3 = 2650.0;
  double cone_mass_kg = 13.0;
  double placement_cap_s = 1.8;
  TriangularPulse pulse{105e3, 0.05e-3, 0.05e-3};
  int blows = 5;
  double blow_cap_s = 1.5;
  double blow_min_s = 0.02;
  double boundary_diameters = 2.0;  // flag when the tip comes this many max diameters to the floor
};

struct ProcedureDef {
  TestKind kind = TestKind::kLwd;
  Preset preset = Preset::kCustom;
  SpecimenDef specimen;
  CompactionDef compaction;
  LwdDef lwd;
  DcpDef dcp;
  // Laws and numerics (materials, moisture, friction, damping, step, threads, health); the
  // procedure supplies particles, container radius and bodies. The dry drop uses these with
  // no moisture and the default friction, so one specimen serves every sweep point; the
  // moisture law and the friction given here act from the compaction on.
  SceneDef laws;
  MoistureModel moisture_model = MoistureModel::kNone;
  // Model I: liquid bridges sized from the settled specimen when moisture is switched on
  // (laws.moisture is then replaced); empty for the other models.
  std::optional<LiquidBridgeSpec> liquid_bridge;
  // The moisture inputs as the user gave them (a JSON object, echoed in results and written
  // back to procedure.json); empty when the definition was built in code.
  std::string moisture_inputs;
  // Whether those inputs set the friction (hybrid with a grading number): a friction given
  // besides them conflicts.
  bool friction_from_moisture = false;
  SettleCriterion settle;
  double history_interval_s = 5e-4;
  // Long-run check (issue [accuracy]): after the last cycle or blow the specimen rests, the
  // instrument on it unloaded, until this total simulated time (0 = no hold), in segments of
  // kHoldSegmentS with a checkpoint after each. TestResult::hold summarises it.
  double hold_until_s = 0.0;
};

constexpr double kHoldSegmentS = 0.5;

// Surcharge mass of a DCP definition for its cylinder (16.9 kg for the report's).
double surcharge_mass_kg(const DcpDef& dcp, double cylinder_radius_m);
// Eq 3 / 6: E_LWD in MPa from the mean peak deflection in um.
double lwd_modulus_MPa(const LwdDef& lwd, double deflection_um);
// Downward load of a triangular pulse that starts at start_s, as load points.
std::vector<LoadPoint> pulse_load(const TriangularPulse& p, double start_s);

// Checks a definition; throws std::invalid_argument naming the field and its allowed range.
void validate_procedure(const ProcedureDef& def);

}  // namespace wetbase::sim
