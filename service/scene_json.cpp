#include "service/scene_json.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <type_traits>

#include "sim_core/virtual_tests/generate.hpp"
#include "sim_core/world.hpp"

namespace wetbase::service {

namespace {

using nlohmann::json;

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// A JSON object being read: typed getters that name the field on error, and a final check that
// no field was left unread (so a misspelt key never silently falls back to a default).
class ObjectReader {
 public:
  ObjectReader(const json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j_.is_object())
      throw InputError(path_.empty() ? "(document)" : path_, "must be an object");
  }
  std::string field(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  bool has(const std::string& key) const { return j_.contains(key); }
  const json& raw(const std::string& key) {
    used_.insert(key);
    return j_.at(key);
  }

  double number(const std::string& key, double fallback, double lo, double hi,
                const char* range_text) {
    if (!has(key))
      return fallback;
    const json& v = raw(key);
    if (!v.is_number())
      throw InputError(field(key), std::string("must be a number ") + range_text);
    const double x = v.get<double>();
    if (!std::isfinite(x) || x < lo || x > hi) {
      throw InputError(field(key), std::string("must be ") + range_text + " (got " + fmt(x) + ")");
    }
    return x;
  }
  // Strictly positive variant: (lo, hi].
  double positive(const std::string& key, double fallback, double hi, const char* range_text) {
    const double x = number(key, fallback, 0.0, hi, range_text);
    if (has(key) && !(x > 0)) {
      throw InputError(field(key), std::string("must be ") + range_text + " (got " + fmt(x) + ")");
    }
    return x;
  }
  long long integer(const std::string& key, long long fallback, long long lo, long long hi) {
    if (!has(key))
      return fallback;
    const json& v = raw(key);
    const std::string range =
        "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    if (!v.is_number_integer() &&
        !(v.is_number_float() && std::floor(v.get<double>()) == v.get<double>())) {
      throw InputError(field(key), "must be " + range);
    }
    const double x = v.get<double>();
    if (x < static_cast<double>(lo) || x > static_cast<double>(hi)) {
      throw InputError(field(key), "must be " + range + " (got " + fmt(x) + ")");
    }
    return static_cast<long long>(x);
  }
  bool boolean(const std::string& key, bool fallback) {
    if (!has(key))
      return fallback;
    const json& v = raw(key);
    if (!v.is_boolean())
      throw InputError(field(key), "must be true or false");
    return v.get<bool>();
  }
  std::string text(const std::string& key, const std::string& fallback) {
    if (!has(key))
      return fallback;
    const json& v = raw(key);
    if (!v.is_string())
      throw InputError(field(key), "must be a string");
    return v.get<std::string>();
  }
  sim::Vec3 vec3(const std::string& key, sim::Vec3 fallback, double limit) {
    if (!has(key))
      return fallback;
    const json& v = raw(key);
    if (!v.is_array() || v.size() != 3) {
      throw InputError(field(key), "must be an array of 3 numbers");
    }
    double c[3];
    for (int k = 0; k < 3; ++k) {
      if (!v[k].is_number())
        throw InputError(field(key), "must be an array of 3 numbers");
      c[k] = v[k].get<double>();
      if (!std::isfinite(c[k]) || std::abs(c[k]) > limit) {
        throw InputError(field(key), "components must be finite with magnitude <= " + fmt(limit) +
                                         " (got " + fmt(c[k]) + ")");
      }
    }
    return {c[0], c[1], c[2]};
  }
  // Throws for the first key that no getter read.
  void finish() const {
    for (const auto& [key, value] : j_.items()) {
      if (!used_.count(key))
        throw InputError(field(key), "unknown field");
    }
  }

 private:
  const json& j_;
  std::string path_;
  std::set<std::string> used_;
};

const json& array_field(ObjectReader& r, const std::string& key) {
  const json& v = r.raw(key);
  if (!v.is_array())
    throw InputError(r.field(key), "must be an array");
  return v;
}

sim::Material parse_material(const json& j, const std::string& path) {
  ObjectReader r(j, path);
  sim::Material m;
  m.youngs_modulus_Pa =
      r.positive("youngs_modulus_Pa", m.youngs_modulus_Pa, 1e13, "in (0, 1e13] Pa");
  m.poisson_ratio = r.number("poisson_ratio", m.poisson_ratio, 0.0, 0.4999, "in [0, 0.5)");
  m.density_kg_per_m3 =
      r.positive("density_kg_per_m3", m.density_kg_per_m3, 1e5, "in (0, 1e5] kg/m^3");
  r.text("name", "");
  r.finish();
  return m;
}

std::vector<sim::SizeClass> parse_mixture(ObjectReader& r, std::size_t materials) {
  if (r.has("mixture") == r.has("classes")) {
    throw InputError(r.field("mixture"), "give exactly one of \"mixture\" (a name) or \"classes\"");
  }
  if (r.has("mixture")) {
    const std::string name = r.text("mixture", "");
    try {
      return sim::named_mixture(name);
    } catch (const std::invalid_argument& e) {
      throw InputError(r.field("mixture"), e.what() + std::string("mixture: ").size());
    }
  }
  const json& arr = array_field(r, "classes");
  if (arr.empty() || arr.size() > 5)
    throw InputError(r.field("classes"), "must list 1 to 5 classes");
  std::vector<sim::SizeClass> out;
  for (std::size_t k = 0; k < arr.size(); ++k) {
    ObjectReader c(arr[k], r.field("classes") + "[" + std::to_string(k) + "]");
    sim::SizeClass s;
    s.volume_fraction = c.positive("volume_fraction", 1.0, 1.0, "in (0, 1]");
    s.mean_radius_m = c.positive("mean_radius_m", s.mean_radius_m, 1.0, "in (0, 1] m");
    s.relative_spread = c.number("relative_spread", s.relative_spread, 0.0, 0.5, "in [0, 0.5]");
    s.material = static_cast<std::uint32_t>(
        c.integer("material", 0, 0, static_cast<long long>(materials) - 1));
    c.finish();
    out.push_back(s);
  }
  return out;
}

sim::BodyDef parse_body(const json& j, const std::string& path, std::size_t materials) {
  ObjectReader r(j, path);
  sim::BodyDef b;
  b.material = static_cast<std::uint32_t>(std::min<std::size_t>(1, materials - 1));
  b.name = r.text("name", path);
  const std::string shape = r.text("shape", "disc");
  if (shape == "disc") {
    b.shape = sim::BodyShape::kDisc;
  } else if (shape == "cone_rod") {
    b.shape = sim::BodyShape::kConeRod;
    b.mass_kg = 13.0;
  } else {
    throw InputError(r.field("shape"), "must be \"disc\" or \"cone_rod\" (got \"" + shape + "\")");
  }
  b.mass_kg = r.positive("mass_kg", b.mass_kg, 1e6, "in (0, 1e6] kg");
  b.material = static_cast<std::uint32_t>(
      r.integer("material", b.material, 0, static_cast<long long>(materials) - 1));
  b.center_x_m = r.number("center_x_m", 0.0, -1e3, 1e3, "in [-1000, 1000] m");
  b.center_y_m = r.number("center_y_m", 0.0, -1e3, 1e3, "in [-1000, 1000] m");
  b.reference_z_m = r.number("reference_z_m", 0.0, -1e3, 1e3, "in [-1000, 1000] m");
  b.velocity_z_m_per_s = r.number("velocity_z_m_per_s", 0.0, -1e3, 1e3, "in [-1000, 1000] m/s");
  b.held = r.boolean("held", false);
  b.outer_radius_m = r.positive("outer_radius_m", b.outer_radius_m, 100.0, "in (0, 100] m");
  b.inner_radius_m =
      r.number("inner_radius_m", b.inner_radius_m, 0.0, 100.0, "in [0, outer_radius_m)");
  b.thickness_m = r.positive("thickness_m", b.thickness_m, 100.0, "in (0, 100] m");
  b.rod_radius_m = r.positive("rod_radius_m", b.rod_radius_m, 10.0, "in (0, 10] m");
  b.rod_length_m = r.positive("rod_length_m", b.rod_length_m, 100.0, "in (0, 100] m");
  b.cone_apex_angle_deg =
      r.number("cone_apex_angle_deg", b.cone_apex_angle_deg, 1.0, 179.0, "in [1, 179] degrees");
  b.tip_radius_m = r.positive("tip_radius_m", b.tip_radius_m, 10.0, "in (0, rod_radius_m)");
  if (r.has("load")) {
    const json& arr = array_field(r, "load");
    for (std::size_t k = 0; k < arr.size(); ++k) {
      ObjectReader p(arr[k], r.field("load") + "[" + std::to_string(k) + "]");
      sim::LoadPoint lp;
      lp.time_s = p.number("time_s", 0.0, 0.0, 1e6, "in [0, 1e6] s");
      lp.downward_force_N = p.number("downward_force_N", 0.0, -1e9, 1e9, "in [-1e9, 1e9] N");
      p.finish();
      b.load.push_back(lp);
    }
  }
  r.finish();
  return b;
}

}  // namespace

namespace {

// The "moisture" object's fields of each model into MoistureInputs, with their ranges.
void read_exponential(ObjectReader& r, MoistureInputs& in) {
  in.max_force_N = r.number("max_force_N", 0.0, 0.0, 1e6, "in [0, 1e6] N");
  // Absent or 0: the volume-averaged radius of the scene's particles (report Fig 106).
  in.bulk_radius_m =
      r.number("bulk_radius_m", 0.0, 0.0, 1.0, "in [0, 1] m (0: the volume-averaged radius)");
  in.critical_half_separation_m =
      r.number("critical_half_separation_m", 0.0, 0.0, 1.0, "in [0, 1] m");
}

// Model III ("hybrid") is the suction law with the sweep point's friction; it also takes the
// physical inputs, mapped by the report's first-order translation.
void read_suction(ObjectReader& r, MoistureInputs& in) {
  const char* const kSuctionRange = "in [0, 100000] kPa";  // Tables 4-5 go to 250 kPa
  if (r.has("suction_kPa"))
    in.suction_kPa = r.number("suction_kPa", 0.0, 0.0, 1e5, kSuctionRange);
  if (in.model != sim::MoistureModel::kHybrid)
    return;
  if (r.has("moisture_pct"))
    in.moisture_pct = r.number("moisture_pct", 0.0, 0.0, 30.0, "in [0, 30] % of dry mass");
  if (r.has("grading_number"))
    in.grading_number = r.number("grading_number", 0.0, 1.0, 10.0, "in [1, 10]");
}

void read_composition(ObjectReader& r, MoistureInputs& in) {
  if (!r.has("moisture_vol_pct"))
    throw InputError("moisture.moisture_vol_pct", "is required: in (0, 100) %");
  in.moisture_vol_pct = r.positive("moisture_vol_pct", 0.0, 100.0, "in (0, 100) %");
  in.silt_pct = r.number("silt_pct", 0.0, 0.0, 100.0, "in [0, 100] %");
  in.clay_pct = r.number("clay_pct", 0.0, 0.0, 100.0, "in [0, 100] %");
  in.organic_matter_pct = r.number("organic_matter_pct", 0.0, 0.0, 100.0, "in [0, 100] %");
  in.bulk_density_g_per_cm3 =
      r.number("bulk_density_g_per_cm3", 1.6, 0.5, 2.65, "in [0.5, 2.65] g/cm^3");
  in.dem_to_prototype_size_ratio = r.positive(
      "dem_to_prototype_size_ratio", calib::kReportDemToPrototypeSizeRatio, 1e4, "in (0, 1e4]");
  in.include_suspect_rows = r.boolean("include_suspect_rows", false);
}

void read_liquid_bridge(ObjectReader& r, MoistureInputs& in) {
  if (!r.has("moisture_pct"))
    throw InputError("moisture.moisture_pct", "is required: in (0, 30] % of the dry mass");
  in.moisture_pct = r.positive("moisture_pct", 0.0, 30.0, "in (0, 30] % of the dry mass");
  if (r.has("surface_tension_N_per_m"))
    in.surface_tension_N_per_m =
        r.number("surface_tension_N_per_m", 0.0, 0.0, 1e4, "in [0, 1e4] N/m (gamma* = 7.56)");
  if (r.has("prototype_diameter_mm")) {
    // Eq 13 from the prototype size and liquid (water by default).
    in.prototype_diameter_mm = r.positive("prototype_diameter_mm", 1.0, 1e3, "in (0, 1000] mm");
    in.dem_diameter_mm = r.positive("dem_diameter_mm", 10.0, 1e3, "in (0, 1000] mm");
    in.liquid_surface_tension_N_per_m = r.positive(
        "liquid_surface_tension_N_per_m", sim::kWaterSurfaceTensionNPerM, 1.0, "in (0, 1] N/m");
  }
  if (r.has("surface_tension_factor"))
    in.surface_tension_factor =
        r.number("surface_tension_factor", 1.0, 0.0, 1e3, "in [0, 1000] (multiples of gamma*)");
  in.contact_angle_deg = r.number("contact_angle_deg", 0.0, 0.0, 50.0, "in [0, 50] degrees");
}

sim::MoistureModel read_model(ObjectReader& r) {
  const std::string law = r.text("law", "none");
  const std::optional<sim::MoistureModel> model = sim::parse_moisture_model(law);
#ifndef WETBASE_DRY_ONLY
  if (model)
    return *model;
  throw InputError("moisture.law",
                   "must be one of none, exponential, suction, hybrid, composition, "
                   "liquid-bridge (got \"" +
                       law + "\")");
#else
  if (model == sim::MoistureModel::kNone)
    return *model;
  throw InputError("moisture.law", "must be none in this dry-only build (got \"" + law + "\")");
#endif
}

json derived_json(const MoistureDerived& d) {
  json out = json::object();
  if (d.map)
    out["map"] = *d.map;
  if (d.friction)
    out["friction"] = *d.friction;
  if (d.suction_kPa)
    out["suction_kPa"] = *d.suction_kPa;
  if (d.prototype_suction_kPa)
    out["prototype_suction_kPa"] = *d.prototype_suction_kPa;
  if (d.sand_pct)
    out["sand_pct"] = *d.sand_pct;
  if (d.gupta_larson_rows_bar)
    out["gupta_larson_rows_bar"] = {(*d.gupta_larson_rows_bar)[0], (*d.gupta_larson_rows_bar)[1]};
  if (d.skipped_suspect_row)
    out["skipped_suspect_row"] = *d.skipped_suspect_row;
  if (d.gupta_larson_table)
    out["gupta_larson_table"] = *d.gupta_larson_table;
  if (d.surface_tension_N_per_m)
    out["surface_tension_N_per_m"] = *d.surface_tension_N_per_m;
  return out;
}

}  // namespace

MoistureInputs read_moisture_inputs(const json& j) {
  ObjectReader r(j, "moisture");
  MoistureInputs in;
  in.model = read_model(r);
  switch (in.model) {
    case sim::MoistureModel::kNone:
      break;
    case sim::MoistureModel::kExponential:
      read_exponential(r, in);
      break;
    case sim::MoistureModel::kSuction:
    case sim::MoistureModel::kHybrid:
      read_suction(r, in);
      break;
    case sim::MoistureModel::kComposition:
      read_composition(r, in);
      break;
    case sim::MoistureModel::kLiquidBridge:
      read_liquid_bridge(r, in);
      break;
  }
  r.finish();
  return in;
}

MoistureInput parse_moisture_input(const json& j, std::optional<sim::TestKind> kind) {
  const MoistureInputs in = read_moisture_inputs(j);
  ResolvedMoisture resolved;
  try {
    resolved = resolve_moisture(in, kind);
  } catch (const MoistureError& e) {
    throw InputError("moisture." + e.field(), e.what());
  }
  MoistureInput out;
  out.model = resolved.model;
  out.law = resolved.law;
  out.bridge = resolved.bridge;
  out.friction = resolved.friction;
  out.inputs = j;
  out.derived = derived_json(resolved.derived);
  return out;
}

namespace {

// The fields a procedure scene shares with a run scene: force laws, damping, step, threads.
MoistureInput read_laws_and_numerics(ObjectReader& r, sim::SceneDef& s,
                                     std::optional<sim::TestKind> kind) {
  // No moisture block parses as an explicit {"law": "none"}: the same model name, inputs and
  // derived fields (result.json's moisture_model, the "moisture on (none)" phase).
  const bool has_moisture = r.has("moisture");
  const json no_moisture = {{"law", "none"}};
  MoistureInput moisture =
      parse_moisture_input(has_moisture ? r.raw("moisture") : no_moisture, kind);
  if (has_moisture)
    s.moisture = moisture.law;

  s.gravity_m_per_s2 = r.vec3("gravity_m_per_s2", s.gravity_m_per_s2, 1e4);
  s.particle_friction = r.number("particle_friction", s.particle_friction, 0.0, 10.0, "in [0, 10]");
  s.wall_friction = r.number("wall_friction", s.wall_friction, 0.0, 10.0, "in [0, 10]");
  s.damping_alpha = r.number("damping_alpha", s.damping_alpha, 0.0, 2.0, "in [0, 2]");
  {
    const bool summed = s.tangential_history == sim::TangentialHistory::kSummed;
    const std::string history = r.text("tangential_history", summed ? "summed" : "rotated");
    if (history != "rotated" && history != "summed") {
      throw InputError(
          r.field("tangential_history"),
          "must be \"rotated\" (PFC memo, eq 2) or \"summed\" (DEMP-3D), got \"" + history + "\"");
    }
    s.tangential_history =
        history == "summed" ? sim::TangentialHistory::kSummed : sim::TangentialHistory::kRotated;
  }
  s.time_step_s =
      r.number("time_step_s", s.time_step_s, 0.0, 1e-2, "in [0, 0.01] s (0 = automatic)");
  s.time_step_safety = r.positive("time_step_safety", s.time_step_safety, 4.0, "in (0, 4]");
  s.design_impact_speed_m_per_s = r.positive(
      "design_impact_speed_m_per_s", s.design_impact_speed_m_per_s, 1000.0, "in (0, 1000] m/s");
  s.skin_fraction_of_min_radius =
      r.positive("skin_fraction_of_min_radius", s.skin_fraction_of_min_radius, 2.0, "in (0, 2]");
  s.threads = static_cast<int>(r.integer("threads", s.threads, 1, 256));
  if (moisture.friction) {
    if (r.has("particle_friction") && s.particle_friction != *moisture.friction)
      throw InputError("particle_friction",
                       "conflicts with moisture.grading_number (which sets the friction)");
    s.particle_friction = *moisture.friction;
  }
  return moisture;
}

}  // namespace

namespace {

void read_run_materials(ObjectReader& r, sim::SceneDef& s) {
  if (!r.has("materials"))
    return;
  const json& arr = array_field(r, "materials");
  if (arr.empty())
    throw InputError("materials", "must list at least one material");
  s.materials.clear();
  for (std::size_t k = 0; k < arr.size(); ++k)
    s.materials.push_back(parse_material(arr[k], "materials[" + std::to_string(k) + "]"));
}

void read_run_container(ObjectReader& r, sim::SceneDef& s) {
  const long long last_material = static_cast<long long>(s.materials.size()) - 1;
  if (!r.has("container")) {
    if (s.materials.size() < 2)
      s.container.material = 0;
    return;
  }
  ObjectReader c(r.raw("container"), "container");
  s.container.has_floor = c.boolean("floor", true);
  s.container.floor_z_m = c.number("floor_z_m", 0.0, -1e3, 1e3, "in [-1000, 1000] m");
  s.container.has_cylinder = c.boolean("cylinder", true);
  s.container.cylinder_radius_m =
      c.positive("cylinder_radius_m", s.container.cylinder_radius_m, 100.0, "in (0, 100] m");
  s.container.center_x_m = c.number("center_x_m", 0.0, -1e3, 1e3, "in [-1000, 1000] m");
  s.container.center_y_m = c.number("center_y_m", 0.0, -1e3, 1e3, "in [-1000, 1000] m");
  s.container.material = static_cast<std::uint32_t>(
      c.integer("material", std::min<long long>(1, last_material), 0, last_material));
  c.finish();
}

sim::ParticleDef read_particle(const json& j, const std::string& path, long long last_material) {
  ObjectReader p(j, path);
  sim::ParticleDef d;
  if (!p.has("position_m"))
    throw InputError(p.field("position_m"), "is required");
  if (!p.has("radius_m"))
    throw InputError(p.field("radius_m"), "is required");
  d.position_m = p.vec3("position_m", {}, 1e3);
  d.radius_m = p.positive("radius_m", 0.0, 1.0, "in (0, 1] m");
  d.velocity_m_per_s = p.vec3("velocity_m_per_s", {}, 1e3);
  d.angular_velocity_rad_per_s = p.vec3("angular_velocity_rad_per_s", {}, 1e6);
  d.material = static_cast<std::uint32_t>(p.integer("material", 0, 0, last_material));
  p.finish();
  return d;
}

void read_run_particle_list(ObjectReader& r, sim::SceneDef& s) {
  const long long last_material = static_cast<long long>(s.materials.size()) - 1;
  const json& arr = array_field(r, "particles");
  if (arr.empty())
    throw InputError("particles", "must hold at least one particle");
  if (arr.size() > 10'000'000)
    throw InputError("particles", "at most 10,000,000 particles");
  for (std::size_t k = 0; k < arr.size(); ++k)
    s.particles.push_back(
        read_particle(arr[k], "particles[" + std::to_string(k) + "]", last_material));
}

void read_run_generate(ObjectReader& r, sim::SceneDef& s) {
  ObjectReader g(r.raw("generate"), "generate");
  sim::GenerateDef gen;
  gen.classes = parse_mixture(g, s.materials.size());
  gen.count = static_cast<std::uint32_t>(g.integer("count", 1000, 1, 2'000'000));
  gen.solid_fraction = g.positive("solid_fraction", gen.solid_fraction, 0.5, "in (0, 0.5]");
  gen.z_bottom_m = g.number("z_bottom_m", s.container.floor_z_m, -1e3, 1e3, "in [-1000, 1000] m");
  g.finish();
  if (!s.container.has_cylinder) {
    throw InputError("generate", "needs a container with a cylinder to fill");
  }
  gen.cylinder_radius_m = s.container.cylinder_radius_m;
  gen.center_x_m = s.container.center_x_m;
  gen.center_y_m = s.container.center_y_m;
  std::mt19937_64 rng(s.seed);
  try {
    s.particles = sim::generate_in_cylinder(gen, rng).particles;
  } catch (const std::invalid_argument& e) {
    throw InputError("generate", e.what());
  }
}

void read_run_bodies(ObjectReader& r, sim::SceneDef& s) {
  if (!r.has("bodies"))
    return;
  const json& arr = array_field(r, "bodies");
  for (std::size_t k = 0; k < arr.size(); ++k)
    s.bodies.push_back(parse_body(arr[k], "bodies[" + std::to_string(k) + "]", s.materials.size()));
}

// Model I in a plain run: the bridges are sized for the particles as given.
void size_run_bridges([[maybe_unused]] const MoistureInput& moisture,
                      [[maybe_unused]] sim::SceneDef& s) {
#ifndef WETBASE_DRY_ONLY
  if (!moisture.bridge || s.particles.empty() || s.materials.empty())
    return;
  std::vector<sim::Vec3> x;
  std::vector<double> radii, masses;
  for (const sim::ParticleDef& p : s.particles) {
    if (p.material >= s.materials.size())
      break;  // reported by validate_scene below
    x.push_back(p.position_m);
    radii.push_back(p.radius_m);
    masses.push_back(s.materials[p.material].density_kg_per_m3 * 4.0 / 3.0 * std::numbers::pi *
                     p.radius_m * p.radius_m * p.radius_m);
  }
  sim::BridgeDistribution d;
  try {
    s.moisture = sim::liquid_bridge_law(*moisture.bridge, x, radii, masses, d);
  } catch (const std::exception& e) {
    throw InputError("moisture.moisture_pct", e.what());
  }
#endif
}

void read_run_health(ObjectReader& r, sim::SceneDef& s) {
  if (!r.has("health"))
    return;
  ObjectReader h(r.raw("health"), "health");
  s.health.check_interval_steps =
      static_cast<std::uint32_t>(h.integer("check_interval_steps", 100, 1, 1'000'000));
  s.health.max_overlap_fraction =
      h.positive("max_overlap_fraction", s.health.max_overlap_fraction, 1.0, "in (0, 1]");
  s.health.max_speed_m_per_s =
      h.positive("max_speed_m_per_s", s.health.max_speed_m_per_s, 1e4, "in (0, 10000] m/s");
  h.finish();
}

}  // namespace

RunSpec parse_run_spec(const json& doc) {
  ObjectReader r(doc, "");
  RunSpec spec;
  sim::SceneDef& s = spec.scene;
  read_run_materials(r, s);
  read_run_container(r, s);
  s.seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0, 9007199254740991LL));
  if (r.has("particles") == r.has("generate")) {
    throw InputError("particles",
                     "give exactly one of \"particles\" (explicit list) or \"generate\"");
  }
  if (r.has("particles"))
    read_run_particle_list(r, s);
  else
    read_run_generate(r, s);
  read_run_bodies(r, s);
  size_run_bridges(read_laws_and_numerics(r, s, std::nullopt), s);
  read_run_health(r, s);
  spec.duration_s = r.number("duration_s", 0.0, 0.0, 1e4, "in [0, 10000] s");
  if (r.has("output")) {
    ObjectReader o(r.raw("output"), "output");
    spec.output_particles = o.boolean("particles", false);
    o.finish();
  }
  r.finish();

  // Engine-level checks (cross-field ranges) reported in the same form.
  try {
    sim::validate_scene(s);
  } catch (const sim::SceneError& e) {
    throw InputError(e.field(), e.what() + e.field().size() + 2);
  }
  return spec;
}

std::string read_input_file(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw InputError("(file)", "cannot read " + path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

RunSpec parse_run_spec_text(const std::string& text) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {  // parse errors and number overflow (1e400)
    throw InputError("(document)", std::string("malformed JSON: ") + e.what());
  }
  return parse_run_spec(doc);
}

// ---------------------------------------------------------------------------------------------
// Procedure scenes (`wetbase lwd|dcp --scene FILE`).

namespace {

// One list of the procedure's tunable settings, read and written through the same bindings so
// that the saved procedure.json always parses back to the same definition.
struct NumberBinding {
  const char* key;
  double* value;
  double lo, hi;
  const char* range;
  bool lwd_only = false;  // the lid's: the DCP's compaction load is its surcharge
};
struct IntBinding {
  const char* key;
  int* value;
  int lo, hi;
};
struct FlagBinding {
  const char* key;
  bool* value;
};
struct Section {
  const char* name;  // "" = the procedure object itself
  std::vector<NumberBinding> numbers;
  std::vector<IntBinding> ints;
  std::vector<FlagBinding> flags;
  std::optional<sim::TestKind> only_for = std::nullopt;  // an instrument's section
};

std::vector<Section> procedure_sections(sim::ProcedureDef& d) {
  sim::SpecimenDef& s = d.specimen;
  sim::CompactionDef& c = d.compaction;
  sim::LwdDef& l = d.lwd;
  sim::DcpDef& p = d.dcp;
  std::vector<Section> sections = {
      {"",
       {{"fines_fraction", &s.fines_fraction, 0.0, 0.99, "in [0, 0.99]"},
        {"drop_cap_s", &s.drop_cap_s, 1e-3, 100.0, "in [0.001, 100] s"},
        {"drop_min_s", &s.drop_min_s, 0.0, 100.0, "in [0, 100] s"},
        {"history_interval_s", &d.history_interval_s, 1e-6, 1.0, "in [1e-6, 1] s"},
        {"hold_until_s", &d.hold_until_s, 0.0, 100.0, "in [0, 100] s"}},
       {},
       {}},
      {"settle",
       {{"window_s", &d.settle.window_s, 1e-4, 1.0, "in [1e-4, 1] s"},
        {"height_rate_tol_m_per_s", &d.settle.height_rate_tol_m_per_s, 1e-6, 1.0,
         "in [1e-6, 1] m/s"},
        {"speed_rate_tol_m_per_s2", &d.settle.speed_rate_tol_m_per_s2, 1e-6, 10.0,
         "in [1e-6, 10] m/s^2"}},
       {},
       {}},
      {"compaction",
       {{"mass_kg", &c.mass_kg, 1e-3, 1e4, "in [0.001, 10000] kg", true},
        {"thickness_m", &c.thickness_m, 1e-3, 10.0, "in [0.001, 10] m", true},
        {"lift_height_m", &c.lift_height_m, 0.0, 1.0, "in [0, 1] m"},
        {"impact_cap_s", &c.impact_cap_s, 1e-3, 100.0, "in [0.001, 100] s"},
        {"impact_min_s", &c.impact_min_s, 0.0, 100.0, "in [0, 100] s"},
        {"solid_fraction_tolerance", &c.solid_fraction_tolerance, 0.0, 1.0, "in [0, 1]"},
        {"settle_after_removal_cap_s", &c.settle_after_removal_cap_s, 1e-3, 100.0,
         "in [0.001, 100] s"}},
       {{"max_impacts", &c.max_impacts, 1, 100}, {"min_impacts", &c.min_impacts, 1, 100}},
       {{"impact_ends_when_settled", &c.impact_ends_when_settled}}},
      {"lwd",
       {{"plate_radius_m", &l.plate_radius_m, 1e-3, 1.0, "in [0.001, 1] m"},
        {"plate_mass_kg", &l.plate_mass_kg, 1e-3, 1e4, "in [0.001, 10000] kg"},
        {"plate_thickness_m", &l.plate_thickness_m, 1e-3, 10.0, "in [0.001, 10] m"},
        {"placement_gap_m", &l.placement_gap_m, 0.0, 0.1, "in [0, 0.1] m"},
        {"placement_cap_s", &l.placement_cap_s, 1e-3, 100.0, "in [0.001, 100] s"},
        {"peak_force_N", &l.pulse.peak_force_N, 1e-3, 1e7, "in [0.001, 1e7] N"},
        {"rise_s", &l.pulse.rise_s, 1e-7, 10.0, "in [1e-7, 10] s"},
        {"fall_s", &l.pulse.fall_s, 1e-7, 10.0, "in [1e-7, 10] s"},
        {"cycle_cap_s", &l.cycle_cap_s, 1e-3, 100.0, "in [0.001, 100] s"},
        {"peak_change_tolerance", &l.peak_change_tolerance, 0.0, 1.0, "in [0, 1]"},
        {"soil_poisson_ratio", &l.soil_poisson_ratio, 0.0, 0.5, "in [0, 0.5]"},
        {"plate_rigidity_factor", &l.plate_rigidity_factor, 0.1, 10.0, "in [0.1, 10]"}},
       {{"seating_cycles", &l.seating_cycles, 0, 20},
        {"min_measured_cycles", &l.min_measured_cycles, 1, 100},
        {"max_measured_cycles", &l.max_measured_cycles, 1, 100}},
       {{"cycle_ends_when_settled", &l.cycle_ends_when_settled}},
       sim::TestKind::kLwd},
      {"dcp",
       {{"surcharge_depth_m", &p.surcharge_depth_m, 0.0, 10.0, "in [0, 10] m"},
        {"surcharge_solid_fraction", &p.surcharge_solid_fraction, 0.01, 1.0, "in [0.01, 1]"},
        {"surcharge_density_kg_per_m3", &p.surcharge_density_kg_per_m3, 1.0, 1e5,
         "in [1, 100000] kg/m^3"},
        {"cone_mass_kg", &p.cone_mass_kg, 1e-3, 1e4, "in [0.001, 10000] kg"},
        {"placement_cap_s", &p.placement_cap_s, 1e-3, 100.0, "in [0.001, 100] s"},
        {"peak_force_N", &p.pulse.peak_force_N, 1e-3, 1e8, "in [0.001, 1e8] N"},
        {"rise_s", &p.pulse.rise_s, 1e-7, 10.0, "in [1e-7, 10] s"},
        {"fall_s", &p.pulse.fall_s, 1e-7, 10.0, "in [1e-7, 10] s"},
        {"blow_cap_s", &p.blow_cap_s, 1e-3, 100.0, "in [0.001, 100] s"},
        {"blow_min_s", &p.blow_min_s, 0.0, 100.0, "in [0, 100] s"},
        {"boundary_diameters", &p.boundary_diameters, 0.0, 100.0, "in [0, 100]"}},
       {{"blows", &p.blows, 1, 100}},
       {},
       sim::TestKind::kDcp},
  };
  // Each test reads only its own instrument, and the DCP's compaction load is its surcharge
  // (dcp.surcharge_*), so the lid's mass and thickness are not DCP fields: given, they are
  // refused as unknown instead of being silently ignored.
  std::erase_if(sections,
                [&](const Section& sec) { return sec.only_for && *sec.only_for != d.kind; });
  if (d.kind != sim::TestKind::kLwd) {
    for (Section& sec : sections)
      std::erase_if(sec.numbers, [](const NumberBinding& b) { return b.lwd_only; });
  }
  return sections;
}

void read_section(ObjectReader& r, Section& sec) {
  for (NumberBinding& b : sec.numbers)
    *b.value = r.number(b.key, *b.value, b.lo, b.hi, b.range);
  for (IntBinding& b : sec.ints)
    *b.value = static_cast<int>(r.integer(b.key, *b.value, b.lo, b.hi));
  for (FlagBinding& b : sec.flags)
    *b.value = r.boolean(b.key, *b.value);
}

json write_section(const Section& sec) {
  json out = json::object();
  for (const NumberBinding& b : sec.numbers)
    out[b.key] = *b.value;
  for (const IntBinding& b : sec.ints)
    out[b.key] = *b.value;
  for (const FlagBinding& b : sec.flags)
    out[b.key] = *b.value;
  return out;
}

}  // namespace

namespace {

// The preset the procedure scene starts from: procedure.preset, else the default.
std::string procedure_preset_name(ObjectReader& r, const std::string& default_preset,
                                  const json*& procedure) {
  std::string preset = default_preset;
  procedure = nullptr;
  if (!r.has("procedure"))
    return preset;
  procedure = &r.raw("procedure");
  if (!procedure->is_object())
    throw InputError("procedure", "must be an object");
  if (procedure->contains("preset")) {
    const json& p = procedure->at("preset");
    if (!p.is_string())
      throw InputError("procedure.preset", "must be \"quick\" or \"report\"");
    preset = p.get<std::string>();
  }
  return preset;
}

void read_procedure_materials(ObjectReader& r, sim::SceneDef& s) {
  if (r.has("materials")) {
    const json& arr = array_field(r, "materials");
    if (arr.size() < 2)
      throw InputError("materials", "must list at least 2 (0: particles, 1: steel parts)");
    s.materials.clear();
    for (std::size_t k = 0; k < arr.size(); ++k)
      s.materials.push_back(parse_material(arr[k], "materials[" + std::to_string(k) + "]"));
  }
}

void read_procedure_generate(ObjectReader& r, sim::ProcedureDef& def) {
  if (!r.has("generate"))
    return;
  ObjectReader g(r.raw("generate"), "generate");
  if (g.has("mixture") || g.has("classes")) {
    def.specimen.mixture = parse_mixture(g, def.laws.materials.size());
    def.specimen.mixture_name = g.has("mixture") ? g.text("mixture", "") : "custom";
  }
  if (g.has("count") && g.has("fill_height_m"))
    throw InputError("generate.fill_height_m", "give either count or fill_height_m, not both");
  def.specimen.particle_count =
      static_cast<std::uint32_t>(g.integer("count", def.specimen.particle_count, 10, 2'000'000));
  if (g.has("fill_height_m")) {
    // A fill target: as many particles as fill the cylinder to that height at the report's
    // typical settled solid fraction, 0.6 (section 4.2.2: 0.61-0.66 after compaction).
    const double fill = g.positive("fill_height_m", 0.1, 10.0, "in (0, 10] m");
    def.specimen.particle_count = sim::particle_count_for_fill(
        def.specimen.mixture, def.specimen.cylinder_radius_m, fill, 0.6);
    if (def.specimen.particle_count < 10 || def.specimen.particle_count > 2'000'000) {
      throw InputError("generate.fill_height_m", "gives " +
                                                     std::to_string(def.specimen.particle_count) +
                                                     " particles; allowed 10 to 2,000,000");
    }
  }
  def.specimen.start_solid_fraction =
      g.positive("solid_fraction", def.specimen.start_solid_fraction, 0.5, "in (0, 0.5]");
  g.finish();
}

// Share of the fines (material below 4.75 mm) passing 2.0, 0.425 and 0.075 mm, for the fine
// grading number of eq 1.
void read_fines_passing(ObjectReader& p, sim::SpecimenDef& specimen) {
  if (!p.has("fines_passing_fraction"))
    return;
  const json& f = p.raw("fines_passing_fraction");
  const char* what = "must be 3 numbers in [0, 1], not increasing (2.0, 0.425, 0.075 mm)";
  if (!f.is_array() || f.size() != 3)
    throw InputError("procedure.fines_passing_fraction", what);
  double previous = 1.0;
  for (std::size_t k = 0; k < 3; ++k) {
    if (!f[k].is_number() || !(f[k].get<double>() >= 0.0) || f[k].get<double>() > previous)
      throw InputError("procedure.fines_passing_fraction[" + std::to_string(k) + "]", what);
    previous = specimen.fines_passing_fraction[k] = f[k].get<double>();
  }
}

// The "procedure" object: the preset's settings that the scene changes.
void read_procedure_object(const json& procedure, const std::string& preset, sim::TestKind kind,
                           sim::ProcedureDef& def) {
  ObjectReader p(procedure, "procedure");
  p.text("preset", preset);
  def.specimen.mixture_name = p.text("mixture_name", def.specimen.mixture_name);
  read_fines_passing(p, def.specimen);
  const std::string test = p.text("test", sim::test_name(kind));
  if (test != sim::test_name(kind)) {
    throw InputError("procedure.test",
                     "is \"" + test + "\" but this command runs " + sim::test_name(kind));
  }
  for (Section& sec : procedure_sections(def)) {
    if (sec.name[0] == '\0') {
      read_section(p, sec);
    } else if (p.has(sec.name)) {
      ObjectReader sub(p.raw(sec.name), std::string("procedure.") + sec.name);
      read_section(sub, sec);
      sub.finish();
    }
  }
  p.finish();
}

}  // namespace

sim::ProcedureDef parse_procedure_spec(const json& doc, sim::TestKind kind,
                                       const std::string& default_preset) {
  ObjectReader r(doc, "");
  for (const char* key : {"particles", "bodies", "duration_s", "output"}) {
    if (r.has(key)) {
      throw InputError(key,
                       "not allowed in a procedure scene (the procedure generates the "
                       "particles, places its own bodies and ends by its phases)");
    }
  }
  const json* procedure = nullptr;
  const std::string preset = procedure_preset_name(r, default_preset, procedure);
  sim::ProcedureDef def;
  try {
    def = sim::procedure_preset(kind, preset);
  } catch (const std::invalid_argument& e) {
    throw InputError("procedure.preset", e.what() + std::string("preset: ").size());
  }
  sim::SceneDef& s = def.laws;
  read_procedure_materials(r, s);
  if (r.has("container")) {
    ObjectReader c(r.raw("container"), "container");
    def.specimen.cylinder_radius_m =
        c.positive("cylinder_radius_m", def.specimen.cylinder_radius_m, 1.0, "in (0, 1] m");
    c.finish();
  }
  def.specimen.seed = static_cast<std::uint64_t>(
      r.integer("seed", static_cast<long long>(def.specimen.seed), 0, 9007199254740991LL));
  read_procedure_generate(r, def);
  const MoistureInput moisture = read_laws_and_numerics(r, s, kind);
  def.moisture_model = moisture.model;
  def.friction_from_moisture = moisture.friction.has_value();
  def.liquid_bridge = moisture.bridge;
  def.moisture_inputs = moisture.inputs.dump();
  if (procedure)
    read_procedure_object(*procedure, preset, kind, def);
  r.finish();
  try {
    sim::validate_procedure(def);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    throw InputError(what.substr(0, what.find(' ')), what);
  }
  return def;
}

sim::ProcedureDef parse_procedure_spec_text(const std::string& text, sim::TestKind kind,
                                            const std::string& default_preset) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError("(document)", std::string("malformed JSON: ") + e.what());
  }
  return parse_procedure_spec(doc, kind, default_preset);
}

calib::GradingNumbers mixture_grading_numbers(const sim::Gradation& g) {
  calib::SieveAnalysis s;
  std::copy(std::begin(g.percent_passing), std::end(g.percent_passing), s.passing_pct);
  return calib::grading_numbers(s);
}

bool is_unmodified_preset(const sim::ProcedureDef& def) {
  if (def.preset == sim::Preset::kCustom)
    return false;
  sim::ProcedureDef preset = sim::procedure_preset(def.kind, def.preset);
  preset.specimen.seed = def.specimen.seed;
  preset.laws.moisture = def.laws.moisture;
  preset.laws.particle_friction = def.laws.particle_friction;
  preset.laws.threads = def.laws.threads;
  preset.moisture_model = def.moisture_model;
  preset.liquid_bridge = def.liquid_bridge;
  preset.moisture_inputs = def.moisture_inputs;
  preset.friction_from_moisture = def.friction_from_moisture;
  preset.hold_until_s = def.hold_until_s;
  return procedure_to_json(preset) == procedure_to_json(def);
}

json procedure_to_json(const sim::ProcedureDef& def_in) {
  sim::ProcedureDef def = def_in;  // the bindings point into a definition
  const sim::SceneDef& s = def.laws;
  json doc;
  doc["materials"] = json::array();
  for (const sim::Material& m : s.materials) {
    doc["materials"].push_back({{"youngs_modulus_Pa", m.youngs_modulus_Pa},
                                {"poisson_ratio", m.poisson_ratio},
                                {"density_kg_per_m3", m.density_kg_per_m3}});
  }
  doc["container"] = {{"cylinder_radius_m", def.specimen.cylinder_radius_m}};
  doc["seed"] = def.specimen.seed;
  json classes = json::array();
  for (const sim::SizeClass& k : def.specimen.mixture) {
    classes.push_back({{"volume_fraction", k.volume_fraction},
                       {"mean_radius_m", k.mean_radius_m},
                       {"relative_spread", k.relative_spread},
                       {"material", k.material}});
  }
  doc["generate"] = {{"classes", classes},
                     {"count", def.specimen.particle_count},
                     {"solid_fraction", def.specimen.start_solid_fraction}};
  // The moisture object as given (physical inputs), which parses back to the same laws; a
  // definition built in code has only the engine law to write.
  if (!def.moisture_inputs.empty()) {
    doc["moisture"] = json::parse(def.moisture_inputs);
  } else {
    doc["moisture"] = std::visit(
        [](const auto& law) -> json {
          using Law = std::decay_t<decltype(law)>;
          if constexpr (std::is_same_v<Law, sim::NoMoisture>) {
            return {{"law", "none"}};
#ifndef WETBASE_DRY_ONLY
          } else if constexpr (std::is_same_v<Law, sim::ExponentialMoisture>) {
            return {{"law", "exponential"},
                    {"max_force_N", law.max_force_N},
                    {"bulk_radius_m", law.bulk_radius_m},
                    {"critical_half_separation_m", law.critical_half_separation_m}};
          } else if constexpr (std::is_same_v<Law, sim::SuctionMoisture>) {
            return {{"law", "suction"}, {"suction_kPa", law.suction_Pa / 1e3}};
          } else {
            throw std::logic_error("a liquid-bridge law has no JSON form; use its inputs");
#endif
          }
        },
        s.moisture);
  }
  doc["gravity_m_per_s2"] = {s.gravity_m_per_s2.x, s.gravity_m_per_s2.y, s.gravity_m_per_s2.z};
  doc["particle_friction"] = s.particle_friction;
  doc["wall_friction"] = s.wall_friction;
  doc["damping_alpha"] = s.damping_alpha;
  doc["tangential_history"] =
      s.tangential_history == sim::TangentialHistory::kSummed ? "summed" : "rotated";
  doc["time_step_s"] = s.time_step_s;
  doc["time_step_safety"] = s.time_step_safety;
  doc["design_impact_speed_m_per_s"] = s.design_impact_speed_m_per_s;
  doc["skin_fraction_of_min_radius"] = s.skin_fraction_of_min_radius;
  doc["threads"] = s.threads;
  json procedure = {{"test", sim::test_name(def.kind)},
                    {"preset", sim::preset_name(def.preset)},
                    {"mixture_name", def.specimen.mixture_name}};
  for (const Section& sec : procedure_sections(def)) {
    if (sec.name[0] == '\0')
      procedure.update(write_section(sec));
    else
      procedure[sec.name] = write_section(sec);
  }
  if (!std::isnan(def.specimen.fines_passing_fraction[0])) {
    procedure["fines_passing_fraction"] = {def.specimen.fines_passing_fraction[0],
                                           def.specimen.fines_passing_fraction[1],
                                           def.specimen.fines_passing_fraction[2]};
  }
  doc["procedure"] = procedure;
  return doc;
}

}  // namespace wetbase::service
