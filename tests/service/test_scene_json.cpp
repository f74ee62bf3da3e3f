// Scene JSON: bad input gets an error naming the field and the allowed range, never a crash or
// a silent default.
#include <catch2/catch.hpp>

#include "calib/soil_water.hpp"
#include "service/scene_json.hpp"
#include "sim_core/world.hpp"

using namespace wetbase::service;

namespace {

const char* kTwoSpheres = R"({
  "container": {"cylinder": false},
  "particles": [
    {"position_m": [0, 0, 0.005], "radius_m": 0.005},
    {"position_m": [0.02, 0, 0.005], "radius_m": 0.005, "velocity_m_per_s": [-1, 0, 0]}
  ],
  "duration_s": 0.001
})";

std::string field_of(const std::string& text) {
  try {
    parse_run_spec_text(text);
  } catch (const InputError& e) {
    return e.field() + " | " + e.what();
  }
  return "(accepted)";
}

std::string with(const std::string& key_value) {
  std::string s = kTwoSpheres;
  s.insert(s.find('{') + 1, key_value + ",");
  return s;
}

}  // namespace

TEST_CASE("a valid scene parses and runs", "[service][json]") {
  RunSpec spec = parse_run_spec_text(kTwoSpheres);
  CHECK(spec.scene.particles.size() == 2);
  CHECK(spec.duration_s == 0.001);
  wetbase::sim::World w(spec.scene);
  w.run_until(spec.duration_s);
  CHECK(w.time_s() >= 0.001);
}

TEST_CASE("malformed and ill-typed input is rejected with the field named", "[service][json]") {
  CHECK_THAT(field_of("{\"particles\": ["),
             Catch::StartsWith("(document)") && Catch::Contains("malformed"));
  CHECK_THAT(field_of(with("\"gravty_m_per_s2\": [0, 0, -9.81]")),
             Catch::StartsWith("gravty_m_per_s2 |") && Catch::Contains("unknown field"));
  CHECK_THAT(field_of(with("\"damping_alpha\": \"0.07\"")), Catch::StartsWith("damping_alpha |"));
  CHECK_THAT(field_of(with("\"damping_alpha\": 3")),
             Catch::StartsWith("damping_alpha |") && Catch::Contains("[0, 2]"));
  CHECK_THAT(field_of(with("\"threads\": 1.5")), Catch::StartsWith("threads |"));
  CHECK_THAT(field_of(with("\"moisture\": {\"law\": \"suction\", \"suction_kPa\": 1e7}")),
             Catch::StartsWith("moisture.suction_kPa |") && Catch::Contains("100000"));
  CHECK_THAT(field_of(with("\"moisture\": {\"law\": \"glue\"}")),
             Catch::StartsWith("moisture.law |"));
  CHECK_THAT(field_of(with("\"tangential_history\": \"memo\"")),
             Catch::StartsWith("tangential_history |") && Catch::Contains("\"summed\""));
  CHECK(parse_run_spec_text(with("\"tangential_history\": \"summed\"")).scene.tangential_history ==
        wetbase::sim::TangentialHistory::kSummed);
  // JSON has no NaN; a huge literal overflows to infinity and is refused as non-finite.
  CHECK_THAT(field_of(with("\"time_step_s\": 1e400")),
             Catch::StartsWith("(document)") || Catch::StartsWith("time_step_s"));
}

TEST_CASE("particle and body errors name the element", "[service][json]") {
  std::string s = kTwoSpheres;
  s.replace(s.find("\"radius_m\": 0.005"), 17, "\"radius_m\": -0.005");
  CHECK_THAT(field_of(s),
             Catch::StartsWith("particles[0].radius_m |") && Catch::Contains("(0, 1] m"));
  CHECK_THAT(
      field_of(
          with(R"("bodies": [{"shape": "disc", "outer_radius_m": 0.05, "inner_radius_m": 0.06}])")),
      Catch::StartsWith("bodies[0].inner_radius_m |"));
  CHECK_THAT(field_of(with(R"("bodies": [{"shape": "cone", "mass_kg": 13}])")),
             Catch::StartsWith("bodies[0].shape |"));
  CHECK_THAT(field_of(with(R"("bodies": [{"shape": "disc", "mass_kg": -1}])")),
             Catch::StartsWith("bodies[0].mass_kg |"));
  CHECK_THAT(
      field_of(with(
          R"("bodies": [{"load": [{"time_s": 0.02, "downward_force_N": 1}, {"time_s": 0.01, "downward_force_N": 0}]}])")),
      Catch::StartsWith("bodies[0].load[1].time_s |"));
}

TEST_CASE("generated particles from a named mixture", "[service][json]") {
  RunSpec spec = parse_run_spec_text(R"({
    "container": {"cylinder_radius_m": 0.075},
    "generate": {"mixture": "mono10", "count": 200, "solid_fraction": 0.3},
    "seed": 5
  })");
  REQUIRE(spec.scene.particles.size() == 200);
  for (const auto& p : spec.scene.particles) {
    CHECK(p.radius_m >= 0.0045 - 1e-12);
    CHECK(p.radius_m <= 0.0055 + 1e-12);
  }
  CHECK_THAT(field_of(R"({"generate": {"mixture": "class6", "count": 10}})"),
             Catch::StartsWith("generate.mixture |"));
  CHECK_THAT(field_of(R"({"generate": {"mixture": "mono10", "count": 0}})"),
             Catch::StartsWith("generate.count |"));
}

namespace {

std::string procedure_field_of(const std::string& text) {
  try {
    parse_procedure_spec_text(text, wetbase::sim::TestKind::kLwd, "quick");
  } catch (const InputError& e) {
    return e.field();
  }
  return "(accepted)";
}

}  // namespace

TEST_CASE("Procedure scenes round-trip and refuse bad input by field", "[service][scene_json]") {
  using wetbase::sim::TestKind;
  // Written, parsed, written again: the same document (procedure.json of --out is what
  // --resume reads back).
  for (TestKind kind : {TestKind::kLwd, TestKind::kDcp}) {
    for (const char* preset : {"quick", "report"}) {
      wetbase::sim::ProcedureDef def = wetbase::sim::procedure_preset(kind, preset);
      def.specimen.fines_passing_fraction[0] = 0.6;
      def.specimen.fines_passing_fraction[1] = 0.3;
      def.specimen.fines_passing_fraction[2] = 0.1;
      def.laws.moisture = wetbase::sim::SuctionMoisture{114e3};
      def.moisture_model = wetbase::sim::MoistureModel::kSuction;
      const nlohmann::json once = procedure_to_json(def);
      const nlohmann::json twice = procedure_to_json(parse_procedure_spec(once, kind, "quick"));
      CHECK(once == twice);
    }
  }
  CHECK(procedure_field_of(R"({"procedure": {"lwd": {"plate_diameter_m": 0.2}}})") ==
        "procedure.lwd.plate_diameter_m");
  CHECK(procedure_field_of(R"({"procedure": {"lwd": {"seating_cycles": 50}}})") ==
        "procedure.lwd.seating_cycles");
  CHECK(procedure_field_of(R"({"procedure": {"test": "dcp"}})") == "procedure.test");
  CHECK(procedure_field_of(R"({"procedure": {"preset": "slow"}})") == "procedure.preset");
  CHECK(procedure_field_of(R"({"particles": []})") == "particles");
  CHECK(procedure_field_of(R"({"generate": {"count": 100, "fill_height_m": 0.1}})") ==
        "generate.fill_height_m");
  CHECK(procedure_field_of(R"({"procedure": {"fines_passing_fraction": [0.3, 0.6, 0.1]}})") ==
        "procedure.fines_passing_fraction[1]");
  CHECK(procedure_field_of(R"({"moisture": {"law": "suction", "suction_kPa": -5}})") ==
        "moisture.suction_kPa");
  CHECK(procedure_field_of(R"({"particle_friction": 0.2, "procedure": {"drop_cap_s": 0.5}})") ==
        "(accepted)");
  // Fields another test's procedure would use are refused, not ignored: the DCP's compaction
  // load is its surcharge, and each test has only its own instrument section.
  const auto dcp_field_of = [](const std::string& text) -> std::string {
    try {
      parse_procedure_spec_text(text, TestKind::kDcp, "quick");
    } catch (const InputError& e) {
      return e.field();
    }
    return "(accepted)";
  };
  CHECK(dcp_field_of(R"({"procedure": {"compaction": {"mass_kg": 20}}})") ==
        "procedure.compaction.mass_kg");
  CHECK(dcp_field_of(R"({"procedure": {"lwd": {"plate_mass_kg": 20}}})") == "procedure.lwd");
  CHECK(procedure_field_of(R"({"procedure": {"dcp": {"blows": 3}}})") == "procedure.dcp");
  CHECK(dcp_field_of(R"({"procedure": {"compaction": {"max_impacts": 3}}})") == "(accepted)");
  // No moisture block is the dry model, named as the presets and {"law": "none"} name it.
  for (const char* text : {"{}", R"({"moisture": {"law": "none"}})"}) {
    CAPTURE(text);
    CHECK(parse_procedure_spec_text(text, TestKind::kDcp, "report").moisture_model ==
          wetbase::sim::MoistureModel::kNone);
  }
  CHECK(wetbase::sim::procedure_preset(TestKind::kDcp, "report").moisture_model ==
        wetbase::sim::MoistureModel::kNone);
  // A fill target gives the count at the report's settled solid fraction of 0.6.
  const auto def =
      parse_procedure_spec_text(R"({"generate": {"fill_height_m": 0.1}})", TestKind::kLwd, "quick");
  CHECK(def.specimen.particle_count ==
        wetbase::sim::particle_count_for_fill(def.specimen.mixture, 0.065, 0.1, 0.6));
}

TEST_CASE(
    "examples/report-lwd|dcp-fast.json are the report presets with only the step and "
    "impacts changed",
    "[service][scene_json]") {
  // The candidate faster numerics of bench/journal/accuracy-report-runs.md: twice the automatic
  // step and, for the LWD, compaction impacts that end when settled (at least 0.25 s, as the DCP's
  // already do). Everything else must be the preset's, or their comparison with the preset's runs
  // would measure more than those knobs.
  using wetbase::sim::TestKind;
  for (const auto& [kind, file] : {std::pair{TestKind::kLwd, "report-lwd-fast.json"},
                                   std::pair{TestKind::kDcp, "report-dcp-fast.json"}}) {
    INFO(file);
    std::string text;
    REQUIRE_NOTHROW(text = read_input_file(std::string(WETBASE_SOURCE_DIR) + "/examples/" + file));
    const wetbase::sim::ProcedureDef fast = parse_procedure_spec_text(text, kind, "quick");
    const wetbase::sim::ProcedureDef preset = wetbase::sim::procedure_preset(kind, "report");
    CHECK(preset.laws.time_step_s == 1e-6);
    CHECK(preset.compaction.impact_ends_when_settled == (kind == TestKind::kDcp));
    CHECK(fast.laws.time_step_s == 0.0);  // automatic
    CHECK(fast.laws.time_step_safety == 2.0);
    CHECK(fast.compaction.impact_ends_when_settled);
    CHECK(fast.compaction.impact_min_s == 0.25);
    wetbase::sim::ProcedureDef back = fast;
    back.laws.time_step_s = preset.laws.time_step_s;
    back.laws.time_step_safety = preset.laws.time_step_safety;
    back.compaction.impact_ends_when_settled = preset.compaction.impact_ends_when_settled;
    back.compaction.impact_min_s = preset.compaction.impact_min_s;
    CHECK(procedure_to_json(back) == procedure_to_json(preset));
  }
}

TEST_CASE("Moisture models from physical inputs: derived parameters, round trip, refusals",
          "[service][scene_json][moisture]") {
  using nlohmann::json;
  using wetbase::sim::TestKind;
  // Model I: the inputs are kept; gamma from the factor, from a value, or by eq 13.
  const auto bridge = parse_moisture_input(
      json{{"law", "liquid-bridge"}, {"moisture_pct", 8}, {"surface_tension_factor", 0.1}},
      TestKind::kLwd);
  REQUIRE(bridge.bridge);
  CHECK(bridge.bridge->moisture_fraction == Approx(0.08));
  CHECK(bridge.bridge->surface_tension_N_per_m == Approx(0.756));
  const auto by_size = parse_moisture_input(
      json{{"law", "liquid-bridge"}, {"moisture_pct", 8}, {"prototype_diameter_mm", 0.5}},
      TestKind::kLwd);
  CHECK(by_size.bridge->surface_tension_N_per_m == Approx(0.0756 * 400));  // (10 / 0.5)^2
  // Model II: Table 4's (15 %, 20 % silt) row at the default 1.6 g/cm^3, x5 by eq 18. The
  // scene's suction is the library's inversion of the same table and composition, to the bit
  // (Table 4's 22.8 kPa against the library is tests/calib/test_soil_water.cpp's).
  const auto comp = parse_moisture_input(
      json{{"law", "composition"}, {"moisture_vol_pct", 15}, {"silt_pct", 20}}, TestKind::kDcp);
  wetbase::calib::SoilComposition table4_row;
  table4_row.sand_pct = 80.0;
  table4_row.silt_pct = 20.0;
  table4_row.bulk_density_g_per_cm3 = 1.6;
  const double library_kPa =
      wetbase::calib::suction_from_moisture(
          wetbase::calib::load_gupta_larson(comp.derived["gupta_larson_table"].get<std::string>()),
          table4_row, 0.15)
          .suction_kPa;
  CHECK(comp.derived["prototype_suction_kPa"].get<double>() == library_kPa);
  CHECK(std::get<wetbase::sim::SuctionMoisture>(comp.law).suction_Pa ==
        Approx(5e3 * comp.derived["prototype_suction_kPa"].get<double>()));
  // Model III from physical inputs through the printed first-order maps, which invert the
  // report's Tables 6-9: GN 3.85 is mu 0.2 for the DCP (eq 34), 6.02 % is 250 kPa (eq 29).
  const auto dcp = parse_moisture_input(
      json{{"law", "hybrid"}, {"suction_kPa", 114}, {"grading_number", 3.85}}, TestKind::kDcp);
  CHECK(*dcp.friction == Approx(0.2).epsilon(0.02));
  const auto lwd = parse_moisture_input(
      json{{"law", "hybrid"}, {"moisture_pct", 6.02}, {"grading_number", 4.38}}, TestKind::kLwd);
  CHECK(std::get<wetbase::sim::SuctionMoisture>(lwd.law).suction_Pa == Approx(250e3).epsilon(0.01));
  CHECK(*lwd.friction == Approx(0.2).epsilon(0.02));
  CHECK_THAT(lwd.derived["map"].get<std::string>(), Catch::Contains("eqs 27 and 29"));
  // A procedure keeps the inputs as given and writes them back unchanged.
  for (const char* moisture :
       {R"({"law": "liquid-bridge", "moisture_pct": 10, "surface_tension_factor": 1})",
        R"({"law": "composition", "moisture_vol_pct": 20, "silt_pct": 30})",
        R"({"law": "hybrid", "moisture_pct": 8, "grading_number": 4.5})"}) {
    const std::string doc = std::string(R"({"moisture": )") + moisture + "}";
    const auto def = parse_procedure_spec_text(doc, TestKind::kLwd, "quick");
    const json once = procedure_to_json(def);
    CHECK(once["moisture"] == json::parse(moisture));
    CHECK(procedure_to_json(parse_procedure_spec(once, TestKind::kLwd, "quick")) == once);
  }
  // Refusals name the field and the range.
  CHECK(procedure_field_of(R"({"moisture": {"law": "liquid-bridge", "moisture_pct": 300}})") ==
        "moisture.moisture_pct");
  CHECK(procedure_field_of(R"({"moisture": {"law": "liquid-bridge"}})") == "moisture.moisture_pct");
  CHECK(procedure_field_of(R"({"moisture": {"law": "liquid-bridge", "moisture_pct": 8,
      "surface_tension_factor": 1, "surface_tension_N_per_m": 3}})") ==
        "moisture.surface_tension_factor");
  CHECK(procedure_field_of(R"({"moisture": {"law": "composition", "moisture_vol_pct": 45,
      "silt_pct": 20}})") == "moisture.moisture_vol_pct");
  CHECK(procedure_field_of(R"({"moisture": {"law": "composition", "moisture_vol_pct": 15,
      "silt_pct": 80, "clay_pct": 30}})") == "moisture.clay_pct");
  CHECK(procedure_field_of(R"({"moisture": {"law": "hybrid", "suction_kPa": 100,
      "grading_number": 2.0}})") == "moisture.grading_number");
  CHECK(procedure_field_of(R"({"particle_friction": 0.3, "moisture": {"law": "hybrid",
      "suction_kPa": 100, "grading_number": 4.5}})") == "particle_friction");
  CHECK(procedure_field_of(R"({"moisture": {"law": "liquid-bridge", "moisture_pct": "8"}})") ==
        "moisture.moisture_pct");
}

TEST_CASE("Grading numbers of the named mixtures reproduce report Table 16",
          "[service][scene_json]") {
  using wetbase::sim::mixture_gradation;
  using wetbase::sim::named_mixture;
  const double unknown[3] = {NAN, NAN, NAN};
  // Table 16, 0 % and 35 % below 4.75 mm. Two decimals printed: tolerance 0.005.
  const struct {
    const char* name;
    double cgn0, cgn35;
  } rows[] = {
      {"mono10", 2.00, 2.70}, {"bi1", 2.70, 3.15}, {"bi2", 2.93, 3.30}, {"tri1", 2.24, 2.85}};
  for (const auto& row : rows) {
    INFO(row.name);
    // Half a unit of the last printed digit (plus round-off: 2.925 prints as 2.93).
    CHECK(
        mixture_grading_numbers(mixture_gradation(named_mixture(row.name), 0.0, unknown)).coarse ==
        Approx(row.cgn0).margin(0.005 + 1e-12));
    // The report rounds 2.856 (tri1) down to 2.85; 0.01 covers its rounding.
    CHECK(
        mixture_grading_numbers(mixture_gradation(named_mixture(row.name), 0.35, unknown)).coarse ==
        Approx(row.cgn35).margin(0.01));
  }
  const auto dry =
      mixture_grading_numbers(mixture_gradation(named_mixture("class5"), 0.0, unknown));
  CHECK(dry.fine == 0.0);  // no fines at all: known, not unknown
  CHECK(dry.grading_number == dry.coarse);
  const auto implicit =
      mixture_grading_numbers(mixture_gradation(named_mixture("class5"), 0.35, unknown));
  CHECK(std::isnan(implicit.fine));
  CHECK(std::isnan(implicit.grading_number));
  CHECK(implicit.coarse ==
        Approx(1.0 + 0.85 * 0.65 + 0.35 + 0.39 * 0.65 + 0.35 + 0.35).epsilon(1e-12));
  const double fines[3] = {0.6, 0.3, 0.1};
  const auto g = mixture_grading_numbers(mixture_gradation(named_mixture("class5"), 0.35, fines));
  CHECK(g.fine == Approx(0.35 * (0.6 + 0.3 + 0.1)).epsilon(1e-12));
  CHECK(g.grading_number == Approx(g.coarse + 0.35).epsilon(1e-12));
}

TEST_CASE("calib's grading numbers take fines not analysed as NaN, not as an error",
          "[service][scene_json]") {
  wetbase::calib::SieveAnalysis s{{100, 85, 39, 35, NAN, NAN, NAN}};
  const auto g = wetbase::calib::grading_numbers(s);
  CHECK(g.coarse == Approx(2.59).epsilon(1e-12));
  CHECK(std::isnan(g.fine));
  CHECK(std::isnan(g.grading_number));
  // Only all three together: one missing fine sieve is an error.
  s.passing_pct[4] = 20;
  CHECK_THROWS_WITH(wetbase::calib::grading_numbers(s), Catch::Contains("passing_0.425_mm_pct"));
  // Nothing below 4.75 mm: a fine number of 0.
  const wetbase::calib::SieveAnalysis coarse{{100, 85, 39, 0, 0, 0, 0}};
  CHECK(wetbase::calib::grading_numbers(coarse).fine == 0.0);
  CHECK(wetbase::calib::grading_numbers(coarse).grading_number == Approx(2.24).epsilon(1e-12));
}
