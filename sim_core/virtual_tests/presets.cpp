#include "sim_core/virtual_tests/presets.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace wetbase::sim {

namespace {

constexpr double kSteelDensity = 7850.0;  // kg/m^3: the lid and the plate

}  // namespace

ProcedureDef procedure_preset(TestKind kind, Preset preset) {
  ProcedureDef def;
  def.kind = kind;
  def.preset = preset;
  if (kind == TestKind::kDcp) {
    // Report 4.3: surcharge of 600 mm of granite, 6 impacts of at least 0.25 s; it stays on.
    def.compaction.mass_kg = 0.0;  // set from the cylinder below
    def.compaction.max_impacts = 6;
    def.compaction.min_impacts = 6;
    def.compaction.impact_cap_s = 0.5;
    def.compaction.impact_min_s = 0.25;
    def.compaction.impact_ends_when_settled = true;
  }
  if (preset == Preset::kReport) {
    // Tables 11 and 12: class5, LWD 14,662 particles in 260 mm, DCP 17,476 in 150 mm; 1 us.
    def.specimen.mixture_name = "class5";
    def.specimen.mixture = class5_mixture();
    def.specimen.particle_count = kind == TestKind::kLwd ? 14662 : 17476;
    def.specimen.cylinder_radius_m = kind == TestKind::kLwd ? 0.13 : 0.075;
    def.laws.time_step_s = 1e-6;
    def.specimen.start_solid_fraction = 0.1;
    def.specimen.fines_fraction = 0.35;  // Table 2: 35 % below 4.75 mm, implicit
  } else if (preset == Preset::kQuick || preset == Preset::kStandard) {
    // A small scene that runs in under two minutes on two cores (docs/validation.md):
    // 20 mm spheres (Table 15's coarsest class, rounded) in Table 17's smallest set-up
    // (130 mm cylinder, 100 mm plate), the LWD stress and plate mass per area of the report,
    // compact loose start, and phases that end when settled.
    def.specimen.mixture_name = "mono20";
    def.specimen.mixture = {{1.0, 0.010, 0.1, kGraniteMaterial}};
    def.specimen.start_solid_fraction = 0.3;
    if (kind == TestKind::kLwd) {
      def.specimen.cylinder_radius_m = 0.065;
      def.specimen.particle_count = 170;  // fill ~100 mm: depth / plate about the report's 0.9
      def.specimen.drop_cap_s = 0.6;
    } else {
      // A deep, narrow bed (100 mm, ~250 mm deep): in a 140 mm deep bed the cone reached the
      // ordered layers at the floor within a blow or two and single collapses dominated DPI.
      def.specimen.cylinder_radius_m = 0.05;
      def.specimen.particle_count = 250;
      def.specimen.drop_cap_s = 0.8;
    }
    def.compaction.impact_ends_when_settled = true;
    def.compaction.impact_cap_s = kind == TestKind::kLwd ? 0.3 : 0.5;
    if (kind == TestKind::kDcp) {
      // 4 surcharge impacts instead of 6: in the quick bed the 5th and 6th each add less
      // than 0.002 to the solid fraction, dry and at 114 kPa (docs/validation.md).
      def.compaction.max_impacts = 4;
      def.compaction.min_impacts = 4;
    }
    def.compaction.impact_min_s = 0.05;
    def.compaction.settle_after_removal_cap_s = 0.2;
    def.lwd.plate_radius_m = 0.05;
    const double area_ratio = 0.25;  // (100 mm / 200 mm)^2
    def.lwd.plate_mass_kg = 15.0 * area_ratio;
    def.lwd.pulse.peak_force_N = 6280.0 * area_ratio;  // 0.2 MPa, as the report
    def.lwd.placement_cap_s = 0.3;
    def.lwd.cycle_cap_s = 0.3;
    def.lwd.max_measured_cycles = 5;
    def.dcp.placement_cap_s = 0.5;
    def.dcp.blow_cap_s = 0.5;
  } else {
    throw SceneError("preset", "must be quick, standard or report (got custom)");
  }
  if (preset == Preset::kStandard) {
    // The quick scene at the report's geometry: LWD x2 (1,360 spheres of 20 mm in the 260 mm
    // cylinder, the 200 mm, 15 kg plate, 6.28 kN), DCP x1.5 (844 spheres in the 150 mm
    // cylinder, the 16.9 kg surcharge), as the size ladder scales (docs/accuracy.md). The LWD
    // lid is the report's 15 kg, not the x4 that scaling quick's would give; caps as the report.
    scale_specimen(def, kind == TestKind::kLwd ? 2.0 : 1.5);
    if (kind == TestKind::kLwd) {
      def.compaction.mass_kg = 15.0;
      def.compaction.impact_cap_s = 0.5;
      def.lwd.placement_cap_s = 0.5;
      def.lwd.cycle_cap_s = 0.5;
    }
  }
  if (kind == TestKind::kLwd) {
    def.compaction.thickness_m =
        def.compaction.mass_kg /
        (kSteelDensity * std::numbers::pi * std::pow(def.specimen.cylinder_radius_m, 2));
    def.lwd.plate_thickness_m = def.lwd.plate_mass_kg / (kSteelDensity * std::numbers::pi *
                                                         std::pow(def.lwd.plate_radius_m, 2));
  } else {
    def.compaction.mass_kg = surcharge_mass_kg(def.dcp, def.specimen.cylinder_radius_m);
    def.compaction.thickness_m = def.dcp.surcharge_depth_m;
  }
  return def;
}

ProcedureDef procedure_preset(TestKind kind, const std::string& preset) {
  const std::optional<Preset> p = parse_preset(preset);
  if (!p) {
    throw SceneError("preset", "must be quick, standard or report (got '" + preset + "')");
  }
  return procedure_preset(kind, *p);
}

void scale_specimen(ProcedureDef& d, double s) {
  d.specimen.particle_count =
      static_cast<std::uint32_t>(std::lround(d.specimen.particle_count * s * s * s));
  d.specimen.cylinder_radius_m *= s;
  d.specimen.drop_cap_s *= s;  // a fall s times as high
  if (d.kind == TestKind::kLwd) {
    d.lwd.plate_radius_m *= s;
    d.lwd.plate_mass_kg *= s * s;
    d.lwd.pulse.peak_force_N *= s * s;
    d.compaction.mass_kg *= s * s;
  } else {
    d.compaction.mass_kg = surcharge_mass_kg(d.dcp, d.specimen.cylinder_radius_m);
  }
}

}  // namespace wetbase::sim
