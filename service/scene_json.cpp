#include "service/scene_json.hpp"

#include <cmath>
#include <cstdio>
#include <set>

#include "sim_core/generate.hpp"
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
    throw InputError(r.field("mixture"),
                     "give exactly one of \"mixture\" (class5, mono10) or \"classes\"");
  }
  if (r.has("mixture")) {
    const std::string name = r.text("mixture", "");
    if (name == "class5")
      return sim::class5_mixture();
    if (name == "mono10")
      return sim::mono10_mixture();
    throw InputError(r.field("mixture"), "must be one of class5, mono10 (got \"" + name + "\")");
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

sim::MoistureLaw parse_moisture(const json& j) {
  ObjectReader r(j, "moisture");
  const std::string law = r.text("law", "none");
  sim::MoistureLaw out;
  if (law == "none") {
    out = sim::NoMoisture{};
#ifndef WETBASE_DRY_ONLY
  } else if (law == "exponential") {
    sim::ExponentialMoisture e;
    e.max_force_N = r.number("max_force_N", 0.0, 0.0, 1e6, "in [0, 1e6] N");
    e.bulk_radius_m = r.positive("bulk_radius_m", 0.005, 1.0, "in (0, 1] m");
    e.critical_half_separation_m =
        r.number("critical_half_separation_m", 0.0, 0.0, 1.0, "in [0, 1] m");
    out = e;
  } else if (law == "suction") {
    sim::SuctionMoisture s;
    // Report Tables 4-5 go to 250 kPa; 1e5 kPa bounds typos, not physics.
    s.suction_Pa = 1e3 * r.number("suction_kPa", 0.0, 0.0, 1e5, "in [0, 100000] kPa");
    out = s;
#endif
  } else {
    throw InputError("moisture.law",
                     "must be one of none, exponential, suction (got \"" + law + "\")");
  }
  r.finish();
  return out;
}

}  // namespace

RunSpec parse_run_spec(const json& doc) {
  ObjectReader r(doc, "");
  RunSpec spec;
  sim::SceneDef& s = spec.scene;

  if (r.has("materials")) {
    const json& arr = array_field(r, "materials");
    if (arr.empty())
      throw InputError("materials", "must list at least one material");
    s.materials.clear();
    for (std::size_t k = 0; k < arr.size(); ++k) {
      s.materials.push_back(parse_material(arr[k], "materials[" + std::to_string(k) + "]"));
    }
  }
  const std::size_t materials = s.materials.size();
  const long long last_material = static_cast<long long>(materials) - 1;

  if (r.has("container")) {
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
  } else if (materials < 2) {
    s.container.material = 0;
  }

  s.seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0, 9007199254740991LL));
  if (r.has("particles") == r.has("generate")) {
    throw InputError("particles",
                     "give exactly one of \"particles\" (explicit list) or \"generate\"");
  }
  if (r.has("particles")) {
    const json& arr = array_field(r, "particles");
    if (arr.empty())
      throw InputError("particles", "must hold at least one particle");
    if (arr.size() > 10'000'000)
      throw InputError("particles", "at most 10,000,000 particles");
    for (std::size_t k = 0; k < arr.size(); ++k) {
      ObjectReader p(arr[k], "particles[" + std::to_string(k) + "]");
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
      s.particles.push_back(d);
    }
  } else {
    ObjectReader g(r.raw("generate"), "generate");
    sim::GenerateDef gen;
    gen.classes = parse_mixture(g, materials);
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

  if (r.has("bodies")) {
    const json& arr = array_field(r, "bodies");
    for (std::size_t k = 0; k < arr.size(); ++k) {
      s.bodies.push_back(parse_body(arr[k], "bodies[" + std::to_string(k) + "]", materials));
    }
  }
  if (r.has("moisture"))
    s.moisture = parse_moisture(r.raw("moisture"));

  s.gravity_m_per_s2 = r.vec3("gravity_m_per_s2", s.gravity_m_per_s2, 1e4);
  s.particle_friction = r.number("particle_friction", s.particle_friction, 0.0, 10.0, "in [0, 10]");
  s.wall_friction = r.number("wall_friction", s.wall_friction, 0.0, 10.0, "in [0, 10]");
  s.damping_alpha = r.number("damping_alpha", s.damping_alpha, 0.0, 2.0, "in [0, 2]");
  s.time_step_s = r.number("time_step_s", 0.0, 0.0, 1e-2, "in [0, 0.01] s (0 = automatic)");
  s.time_step_safety = r.positive("time_step_safety", s.time_step_safety, 4.0, "in (0, 4]");
  s.design_impact_speed_m_per_s = r.positive(
      "design_impact_speed_m_per_s", s.design_impact_speed_m_per_s, 1000.0, "in (0, 1000] m/s");
  s.skin_fraction_of_min_radius =
      r.positive("skin_fraction_of_min_radius", s.skin_fraction_of_min_radius, 2.0, "in (0, 2]");
  s.threads = static_cast<int>(r.integer("threads", 1, 1, 256));
  if (r.has("health")) {
    ObjectReader h(r.raw("health"), "health");
    s.health.check_interval_steps =
        static_cast<std::uint32_t>(h.integer("check_interval_steps", 100, 1, 1'000'000));
    s.health.max_overlap_fraction =
        h.positive("max_overlap_fraction", s.health.max_overlap_fraction, 1.0, "in (0, 1]");
    s.health.max_speed_m_per_s =
        h.positive("max_speed_m_per_s", s.health.max_speed_m_per_s, 1e4, "in (0, 10000] m/s");
    h.finish();
  }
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

RunSpec parse_run_spec_text(const std::string& text) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {  // parse errors and number overflow (1e400)
    throw InputError("(document)", std::string("malformed JSON: ") + e.what());
  }
  return parse_run_spec(doc);
}

}  // namespace wetbase::service
