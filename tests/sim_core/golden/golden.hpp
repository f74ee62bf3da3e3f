#pragma once

// Golden data of the engine's force laws (tests/sim_core/golden/README.md): a committed
// configuration of spheres in a cylinder with a disc and a cone-rod, and for each moisture law
// the committed forces and torques of every particle and the bodies' contact forces, at t = 0
// and after kStepsAfter steps. Shared by the golden test (test_golden.cpp) and the program that
// regenerates the files (golden_gen.cpp). Engine headers only: the configuration is data, so
// neither depends on a specimen generator.

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "sim_core/liquid_bridge.hpp"
#include "sim_core/moisture.hpp"
#include "sim_core/rigid_bodies.hpp"
#include "sim_core/scene.hpp"
#include "sim_core/vec3.hpp"
#include "sim_core/walls.hpp"
#include "sim_core/world.hpp"

namespace wetbase::golden {

using namespace wetbase::sim;

// The second snapshot: enough steps for the tangential springs to build up a history of their
// own (rotated and incremented every step) and for the velocities to move every contact.
inline constexpr std::uint64_t kStepsAfter = 20;

// Accepted difference of a value from its committed one, relative to the largest magnitude of
// that quantity (force, torque or body force) in the same snapshot of the same law. Derived in
// README.md from `wetbase_golden_gen sensitivity`: moving every coordinate of every position by
// one unit in the last place (a far larger perturbation than a libm that rounds one exp, sin or
// cbrt the other way) moves the values by at most 1.6e-11 of that scale, 60 times below it; a
// change of 1e-6 in any law's force coefficient moves them by at least 1.7e-8 (the bridges'
// volume; 9e-8 and more for every other), 17 times above it.
inline constexpr double kRelativeTolerance = 1e-9;

enum class Law { kDry, kExponential, kSuction, kLiquidBridge };
inline constexpr std::array<Law, 4> kLaws{Law::kDry, Law::kExponential, Law::kSuction,
                                          Law::kLiquidBridge};

inline const char* law_name(Law law) {
  switch (law) {
    case Law::kDry:
      return "dry";
    case Law::kExponential:
      return "exponential";
    case Law::kSuction:
      return "suction";
    case Law::kLiquidBridge:
      return "liquid_bridge";
  }
  return "?";
}

// The moisture laws' coefficients (each law's file is evaluated with its own law and the same
// particles, walls and bodies).
struct LawCoefficients {
  ExponentialMoisture exponential;  // PFC form: F_max, R_m (0: volume-averaged), S_cr
  double suction_Pa = 0.0;          // Models II/III: tau
  // Model I: gamma, the bridges' volume and contact angle, the table's radius range.
  double bridge_surface_tension_N_per_m = 0.0;
  double bridge_volume_m3 = 0.0;
  double bridge_contact_angle_rad = 0.0;
  double bridge_min_radius_m = 0.0;
  double bridge_max_radius_m = 0.0;
};

struct Configuration {
  SceneDef scene;  // dry; moisture_law() sets each law
  LawCoefficients laws;
};

inline MoistureLaw moisture_law(const Configuration& c, Law law) {
  switch (law) {
    case Law::kDry:
      return NoMoisture{};
    case Law::kExponential:
      return c.laws.exponential;
    case Law::kSuction:
      return SuctionMoisture{c.laws.suction_Pa};
    case Law::kLiquidBridge:
      return liquid_bridge_law(c.laws.bridge_surface_tension_N_per_m, c.laws.bridge_volume_m3,
                               c.laws.bridge_contact_angle_rad, c.laws.bridge_min_radius_m,
                               c.laws.bridge_max_radius_m);
  }
  return NoMoisture{};
}

// ---------------------------------------------------------------------------------------------
// Numbers as text: the shortest decimal that reads back to the same double (std::to_chars), so
// that the files hold the values bit for bit.

inline std::string number(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  if (ec != std::errc())
    throw std::runtime_error("cannot format a number");
  return std::string(buf, end);
}

inline double parse_number(const std::string& token, const std::string& where) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (ec != std::errc() || end != token.data() + token.size())
    throw std::runtime_error(where + ": not a number: '" + token + "'");
  return v;
}

// Splits a file into lines of whitespace-separated tokens, without blank and '#' lines.
inline std::vector<std::vector<std::string>> read_token_lines(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error("cannot open " + path);
  std::vector<std::vector<std::string>> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#')
      continue;
    std::istringstream words(line);
    std::vector<std::string> tokens;
    for (std::string w; words >> w;)
      tokens.push_back(w);
    if (!tokens.empty())
      lines.push_back(std::move(tokens));
  }
  return lines;
}

// Reads a line's numbers after its keyword, exactly `count` of them.
inline std::vector<double> numbers_of(const std::vector<std::string>& tokens, std::size_t first,
                                      std::size_t count, const std::string& where) {
  if (tokens.size() != first + count) {
    throw std::runtime_error(where + ": '" + tokens[0] + "' wants " + std::to_string(count) +
                             " values, got " + std::to_string(tokens.size() - first));
  }
  std::vector<double> v;
  for (std::size_t k = first; k < tokens.size(); ++k)
    v.push_back(parse_number(tokens[k], where));
  return v;
}

inline std::uint32_t index_of(double v, const std::string& where) {
  if (!(v >= 0.0 && v < 1e6 && v == std::floor(v)))
    throw std::runtime_error(where + ": not an index: " + number(v));
  return static_cast<std::uint32_t>(v);
}

// ---------------------------------------------------------------------------------------------
// The configuration file (configuration.txt): one keyword per line, SI units.
//   time_step_s, gravity_m_per_s2, particle_friction, wall_friction, damping_alpha
//   material E_Pa nu rho_kg_per_m3                     (in index order)
//   container floor_z cylinder_radius center_x center_y material
//   disc name mass material center_x center_y bottom_z velocity_z outer_r inner_r thickness
//        load_N                                        (a constant downward load)
//   cone_rod name mass material center_x center_y tip_z velocity_z rod_r rod_length apex_deg
//            tip_r
//   exponential F_max_N R_m_m S_cr_m
//   suction tau_Pa
//   liquid_bridge gamma_N_per_m volume_m3 contact_angle_rad min_radius_m max_radius_m
//   particle x y z vx vy vz wx wy wz radius material  (one per particle, in index order)

inline constexpr const char* kConfigurationMagic = "wetbase-golden-configuration";
inline constexpr const char* kForcesMagic = "wetbase-golden-forces";

inline void write_configuration(const Configuration& c, const std::string& path,
                                const std::string& comment) {
  std::ofstream out(path);
  if (!out)
    throw std::runtime_error("cannot write " + path);
  const SceneDef& s = c.scene;
  const auto n = [](double v) { return number(v); };
  out << comment << kConfigurationMagic << " 1\n";
  out << "time_step_s " << n(s.time_step_s) << "\n";
  out << "gravity_m_per_s2 " << n(s.gravity_m_per_s2.x) << ' ' << n(s.gravity_m_per_s2.y) << ' '
      << n(s.gravity_m_per_s2.z) << "\n";
  out << "particle_friction " << n(s.particle_friction) << "\n";
  out << "wall_friction " << n(s.wall_friction) << "\n";
  out << "damping_alpha " << n(s.damping_alpha) << "\n";
  for (const Material& m : s.materials) {
    out << "material " << n(m.youngs_modulus_Pa) << ' ' << n(m.poisson_ratio) << ' '
        << n(m.density_kg_per_m3) << "\n";
  }
  const ContainerDef& k = s.container;
  out << "container " << n(k.floor_z_m) << ' ' << n(k.cylinder_radius_m) << ' ' << n(k.center_x_m)
      << ' ' << n(k.center_y_m) << ' ' << k.material << "\n";
  for (const BodyDef& b : s.bodies) {
    const std::string common = b.name + ' ' + n(b.mass_kg) + ' ' + std::to_string(b.material) +
                               ' ' + n(b.center_x_m) + ' ' + n(b.center_y_m) + ' ' +
                               n(b.reference_z_m) + ' ' + n(b.velocity_z_m_per_s);
    if (b.shape == BodyShape::kDisc) {
      const double load = b.load.empty() ? 0.0 : b.load.front().downward_force_N;
      out << "disc " << common << ' ' << n(b.outer_radius_m) << ' ' << n(b.inner_radius_m) << ' '
          << n(b.thickness_m) << ' ' << n(load) << "\n";
    } else {
      out << "cone_rod " << common << ' ' << n(b.rod_radius_m) << ' ' << n(b.rod_length_m) << ' '
          << n(b.cone_apex_angle_deg) << ' ' << n(b.tip_radius_m) << "\n";
    }
  }
  const LawCoefficients& l = c.laws;
  out << "exponential " << n(l.exponential.max_force_N) << ' ' << n(l.exponential.bulk_radius_m)
      << ' ' << n(l.exponential.critical_half_separation_m) << "\n";
  out << "suction " << n(l.suction_Pa) << "\n";
  out << "liquid_bridge " << n(l.bridge_surface_tension_N_per_m) << ' ' << n(l.bridge_volume_m3)
      << ' ' << n(l.bridge_contact_angle_rad) << ' ' << n(l.bridge_min_radius_m) << ' '
      << n(l.bridge_max_radius_m) << "\n";
  for (const ParticleDef& p : s.particles) {
    out << "particle " << n(p.position_m.x) << ' ' << n(p.position_m.y) << ' ' << n(p.position_m.z)
        << ' ' << n(p.velocity_m_per_s.x) << ' ' << n(p.velocity_m_per_s.y) << ' '
        << n(p.velocity_m_per_s.z) << ' ' << n(p.angular_velocity_rad_per_s.x) << ' '
        << n(p.angular_velocity_rad_per_s.y) << ' ' << n(p.angular_velocity_rad_per_s.z) << ' '
        << n(p.radius_m) << ' ' << p.material << "\n";
  }
  if (!out)
    throw std::runtime_error("cannot write " + path);
}

inline Configuration read_configuration(const std::string& path) {
  Configuration c;
  SceneDef& s = c.scene;
  s.materials.clear();
  const auto lines = read_token_lines(path);
  if (lines.empty() || lines[0].size() != 2 || lines[0][0] != kConfigurationMagic ||
      lines[0][1] != "1")
    throw std::runtime_error(path + ": not a golden configuration (version 1)");
  for (std::size_t k = 1; k < lines.size(); ++k) {
    const auto& t = lines[k];
    const std::string where = path + " line " + std::to_string(k + 1);
    const std::string& key = t[0];
    if (key == "time_step_s") {
      s.time_step_s = numbers_of(t, 1, 1, where)[0];
    } else if (key == "gravity_m_per_s2") {
      const auto v = numbers_of(t, 1, 3, where);
      s.gravity_m_per_s2 = {v[0], v[1], v[2]};
    } else if (key == "particle_friction") {
      s.particle_friction = numbers_of(t, 1, 1, where)[0];
    } else if (key == "wall_friction") {
      s.wall_friction = numbers_of(t, 1, 1, where)[0];
    } else if (key == "damping_alpha") {
      s.damping_alpha = numbers_of(t, 1, 1, where)[0];
    } else if (key == "material") {
      const auto v = numbers_of(t, 1, 3, where);
      s.materials.push_back(Material{v[0], v[1], v[2]});
    } else if (key == "container") {
      const auto v = numbers_of(t, 1, 5, where);
      s.container.has_floor = true;
      s.container.has_cylinder = true;
      s.container.floor_z_m = v[0];
      s.container.cylinder_radius_m = v[1];
      s.container.center_x_m = v[2];
      s.container.center_y_m = v[3];
      s.container.material = index_of(v[4], where);
    } else if (key == "disc" || key == "cone_rod") {
      const bool disc = key == "disc";
      if (t.size() < 2)
        throw std::runtime_error(where + ": body without a name");
      const auto v = numbers_of(t, 2, 10, where);
      BodyDef b;
      b.name = t[1];
      b.shape = disc ? BodyShape::kDisc : BodyShape::kConeRod;
      b.mass_kg = v[0];
      b.material = index_of(v[1], where);
      b.center_x_m = v[2];
      b.center_y_m = v[3];
      b.reference_z_m = v[4];
      b.velocity_z_m_per_s = v[5];
      if (disc) {
        b.outer_radius_m = v[6];
        b.inner_radius_m = v[7];
        b.thickness_m = v[8];
        if (v[9] != 0.0)
          b.load = {{0.0, v[9]}, {1e3, v[9]}};
      } else {
        b.rod_radius_m = v[6];
        b.rod_length_m = v[7];
        b.cone_apex_angle_deg = v[8];
        b.tip_radius_m = v[9];
      }
      s.bodies.push_back(b);
    } else if (key == "exponential") {
      const auto v = numbers_of(t, 1, 3, where);
      c.laws.exponential = ExponentialMoisture{v[0], v[1], v[2]};
    } else if (key == "suction") {
      c.laws.suction_Pa = numbers_of(t, 1, 1, where)[0];
    } else if (key == "liquid_bridge") {
      const auto v = numbers_of(t, 1, 5, where);
      c.laws.bridge_surface_tension_N_per_m = v[0];
      c.laws.bridge_volume_m3 = v[1];
      c.laws.bridge_contact_angle_rad = v[2];
      c.laws.bridge_min_radius_m = v[3];
      c.laws.bridge_max_radius_m = v[4];
    } else if (key == "particle") {
      const auto v = numbers_of(t, 1, 11, where);
      ParticleDef p;
      p.position_m = {v[0], v[1], v[2]};
      p.velocity_m_per_s = {v[3], v[4], v[5]};
      p.angular_velocity_rad_per_s = {v[6], v[7], v[8]};
      p.radius_m = v[9];
      p.material = index_of(v[10], where);
      s.particles.push_back(p);
    } else {
      throw std::runtime_error(where + ": unknown keyword '" + key + "'");
    }
  }
  return c;
}

// ---------------------------------------------------------------------------------------------
// The forces of one law.

// What one snapshot holds: per particle the force and torque sums (gravity included), per body
// the z force of the particles on it.
struct Snapshot {
  std::uint64_t step = 0;
  std::vector<Vec3> force_N;
  std::vector<Vec3> torque_N_m;
  std::vector<double> body_force_z_N;
};

struct LawRecord {
  Law law = Law::kDry;
  std::vector<Snapshot> snapshots;  // at step 0 and at kStepsAfter
};

inline Snapshot snapshot_of(const World& w) {
  Snapshot snap;
  snap.step = w.state().step;
  for (std::size_t i = 0; i < w.particle_count(); ++i) {
    snap.force_N.push_back(w.state().force_N[i]);
    snap.torque_N_m.push_back(w.state().torque_N_m[i]);
  }
  for (const BodyState& b : w.state().bodies)
    snap.body_force_z_N.push_back(b.contact_force_z_N);
  return snap;
}

inline SceneDef scene_for(const Configuration& c, Law law, int threads) {
  SceneDef scene = c.scene;
  scene.moisture = moisture_law(c, law);
  scene.threads = threads;
  return scene;
}

// The constructor evaluates the forces at t = 0; then kStepsAfter velocity-Verlet steps.
inline LawRecord evaluate(const SceneDef& scene, Law law) {
  World w(scene);
  LawRecord r;
  r.law = law;
  r.snapshots.push_back(snapshot_of(w));
  w.run_steps(kStepsAfter);
  r.snapshots.push_back(snapshot_of(w));
  return r;
}

inline LawRecord evaluate(const Configuration& c, Law law, int threads = 1) {
  return evaluate(scene_for(c, law, threads), law);
}

// Forces file (<law>.txt): '#' comment lines, the magic, `law NAME`, `particles N`,
// `bodies M`, then per snapshot `snapshot STEP`, N lines `fx fy fz tx ty tz` and M lines
// `body fz`.
inline void write_record(const LawRecord& r, const std::string& path, const std::string& comment) {
  std::ofstream out(path);
  if (!out)
    throw std::runtime_error("cannot write " + path);
  out << comment << kForcesMagic << " 1\n";
  out << "law " << law_name(r.law) << "\n";
  out << "particles " << r.snapshots.at(0).force_N.size() << "\n";
  out << "bodies " << r.snapshots.at(0).body_force_z_N.size() << "\n";
  for (const Snapshot& snap : r.snapshots) {
    out << "snapshot " << snap.step << "\n";
    for (std::size_t i = 0; i < snap.force_N.size(); ++i) {
      const Vec3 f = snap.force_N[i], t = snap.torque_N_m[i];
      out << number(f.x) << ' ' << number(f.y) << ' ' << number(f.z) << ' ' << number(t.x) << ' '
          << number(t.y) << ' ' << number(t.z) << "\n";
    }
    for (double fz : snap.body_force_z_N)
      out << "body " << number(fz) << "\n";
  }
  if (!out)
    throw std::runtime_error("cannot write " + path);
}

inline LawRecord read_record(const std::string& path, Law law) {
  const auto lines = read_token_lines(path);
  const auto fail = [&](const std::string& what) { throw std::runtime_error(path + ": " + what); };
  if (lines.size() < 4 || lines[0].size() != 2 || lines[0][0] != kForcesMagic || lines[0][1] != "1")
    fail("not a golden forces file (version 1)");
  if (lines[1].size() != 2 || lines[1][0] != "law" || lines[1][1] != law_name(law))
    fail(std::string("not the file of law ") + law_name(law));
  const std::size_t n = index_of(numbers_of(lines[2], 1, 1, path)[0], path);
  const std::size_t bodies = index_of(numbers_of(lines[3], 1, 1, path)[0], path);
  LawRecord r;
  r.law = law;
  std::size_t k = 4;
  while (k < lines.size()) {
    if (lines[k][0] != "snapshot")
      fail("line " + std::to_string(k) + ": 'snapshot' expected");
    Snapshot snap;
    snap.step = index_of(numbers_of(lines[k], 1, 1, path)[0], path);
    ++k;
    for (std::size_t i = 0; i < n; ++i, ++k) {
      if (k >= lines.size())
        fail("truncated");
      const auto v = numbers_of(lines[k], 0, 6, path);
      snap.force_N.push_back({v[0], v[1], v[2]});
      snap.torque_N_m.push_back({v[3], v[4], v[5]});
    }
    for (std::size_t b = 0; b < bodies; ++b, ++k) {
      if (k >= lines.size() || lines[k][0] != "body")
        fail("'body' expected");
      snap.body_force_z_N.push_back(numbers_of(lines[k], 1, 1, path)[0]);
    }
    r.snapshots.push_back(std::move(snap));
  }
  return r;
}

// ---------------------------------------------------------------------------------------------
// Comparison of a law's values with the committed ones.

// One quantity of one snapshot: the largest difference, where it is, and the scale it is
// measured against (the largest committed magnitude of that quantity in the snapshot).
struct QuantityDifference {
  std::uint64_t step = 0;
  std::string quantity;  // "force", "torque", "body force"
  std::string unit;
  double max_abs_difference = 0.0;
  double scale = 0.0;
  std::string where;          // "particle 17 z", "body cone"
  std::size_t values = 0;     // compared
  std::size_t differing = 0;  // not bit for bit the same
  double relative() const { return scale > 0.0 ? max_abs_difference / scale : max_abs_difference; }
};

struct Comparison {
  Law law = Law::kDry;
  std::string structure_error;  // counts or steps differ: nothing else is compared
  std::vector<QuantityDifference> quantities;

  double max_relative() const {
    double worst = 0.0;
    for (const auto& q : quantities)
      worst = std::max(worst, q.relative());
    return worst;
  }
  std::size_t differing() const {
    std::size_t d = 0;
    for (const auto& q : quantities)
      d += q.differing;
    return d;
  }
  std::size_t values() const {
    std::size_t d = 0;
    for (const auto& q : quantities)
      d += q.values;
    return d;
  }
  bool within(double relative_tolerance) const {
    return structure_error.empty() && max_relative() <= relative_tolerance;
  }
  // One line per quantity, e.g. "exponential step 20 force: max |diff| 1.2e-05 N at particle 17
  // z, 3.1e-07 of the largest |value| 38.2 N; 1700 of 1800 values differ in bits".
  std::string describe() const {
    std::string text;
    if (!structure_error.empty())
      return std::string(law_name(law)) + ": " + structure_error + "\n";
    char line[512];
    for (const auto& q : quantities) {
      std::snprintf(line, sizeof line,
                    "%s step %llu %s: max |diff| %.3g %s at %s, %.3g of the largest |value| %.6g "
                    "%s; %zu of %zu values differ in bits\n",
                    law_name(law), static_cast<unsigned long long>(q.step), q.quantity.c_str(),
                    q.max_abs_difference, q.unit.c_str(), q.where.c_str(), q.relative(), q.scale,
                    q.unit.c_str(), q.differing, q.values);
      text += line;
    }
    return text;
  }
};

inline bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

inline QuantityDifference compare_values(const std::vector<double>& want,
                                         const std::vector<double>& got,
                                         const std::vector<std::string>& names) {
  QuantityDifference q;
  q.values = want.size();
  for (double w : want)
    q.scale = std::max(q.scale, std::abs(w));
  q.max_abs_difference = -1.0;
  for (std::size_t k = 0; k < want.size(); ++k) {
    // A NaN counts as an infinite difference.
    const double d =
        std::isnan(got[k]) || std::isnan(want[k]) ? HUGE_VAL : std::abs(got[k] - want[k]);
    if (!same_bits(got[k], want[k]))
      ++q.differing;
    if (d > q.max_abs_difference) {
      q.max_abs_difference = d;
      q.where = names[k];
    }
  }
  q.max_abs_difference = std::max(q.max_abs_difference, 0.0);
  return q;
}

inline Comparison compare(const LawRecord& want, const LawRecord& got, const SceneDef& scene) {
  Comparison c;
  c.law = want.law;
  if (want.snapshots.size() != got.snapshots.size()) {
    c.structure_error = "snapshot count differs";
    return c;
  }
  for (std::size_t s = 0; s < want.snapshots.size(); ++s) {
    const Snapshot& a = want.snapshots[s];
    const Snapshot& b = got.snapshots[s];
    if (a.step != b.step || a.force_N.size() != b.force_N.size() ||
        a.body_force_z_N.size() != b.body_force_z_N.size()) {
      c.structure_error =
          "snapshot " + std::to_string(s) + ": step, particle or body count differs";
      return c;
    }
    std::vector<double> fa, fb, ta, tb;
    std::vector<std::string> names;
    const char* axis[3] = {"x", "y", "z"};
    for (std::size_t i = 0; i < a.force_N.size(); ++i) {
      const double va[3] = {a.force_N[i].x, a.force_N[i].y, a.force_N[i].z};
      const double vb[3] = {b.force_N[i].x, b.force_N[i].y, b.force_N[i].z};
      const double wa[3] = {a.torque_N_m[i].x, a.torque_N_m[i].y, a.torque_N_m[i].z};
      const double wb[3] = {b.torque_N_m[i].x, b.torque_N_m[i].y, b.torque_N_m[i].z};
      for (int k = 0; k < 3; ++k) {
        fa.push_back(va[k]);
        fb.push_back(vb[k]);
        ta.push_back(wa[k]);
        tb.push_back(wb[k]);
        names.push_back("particle " + std::to_string(i) + " " + axis[k]);
      }
    }
    std::vector<std::string> body_names;
    for (std::size_t j = 0; j < a.body_force_z_N.size(); ++j)
      body_names.push_back("body " +
                           (j < scene.bodies.size() ? scene.bodies[j].name : std::to_string(j)));
    QuantityDifference f = compare_values(fa, fb, names);
    f.quantity = "force";
    f.unit = "N";
    QuantityDifference t = compare_values(ta, tb, names);
    t.quantity = "torque";
    t.unit = "N m";
    QuantityDifference bf = compare_values(a.body_force_z_N, b.body_force_z_N, body_names);
    bf.quantity = "body force";
    bf.unit = "N";
    for (QuantityDifference* q : {&f, &t, &bf}) {
      q->step = a.step;
      c.quantities.push_back(*q);
    }
  }
  return c;
}

// ---------------------------------------------------------------------------------------------
// Contacts of each kind in a world's present state (geometry only, brute force over the pairs).
struct ContactCounts {
  std::size_t pairs = 0;       // particle-particle with overlap > 0
  std::size_t moist_gaps = 0;  // particle-particle apart but within the law's range
  std::size_t floor = 0;
  std::size_t cylinder = 0;
  std::vector<std::size_t> body;
};

inline ContactCounts count_contacts(const World& w) {
  ContactCounts c;
  const Model& m = w.model();
  const State& s = w.state();
  const std::size_t n = w.particle_count();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double overlap =
          m.radius_m[i] + m.radius_m[j] - norm(s.position_m[j] - s.position_m[i]);
      if (overlap > 0.0)
        ++c.pairs;
      else if (-overlap < m.moisture_range_m)
        ++c.moist_gaps;
    }
    if (floor_contact(m.scene.container, s.position_m[i], m.radius_m[i]).overlap_m > 0.0)
      ++c.floor;
    if (cylinder_contact(m.scene.container, s.position_m[i], m.radius_m[i]).overlap_m > 0.0)
      ++c.cylinder;
  }
  for (std::size_t b = 0; b < m.scene.bodies.size(); ++b) {
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (body_contact(m.scene.bodies[b], s.bodies[b].z_m, s.position_m[i], m.radius_m[i], 0.0)
              .overlap_m > 0.0)
        ++k;
    }
    c.body.push_back(k);
  }
  return c;
}

inline std::string describe_counts(const ContactCounts& c, const SceneDef& scene) {
  std::string text = "particle-particle " + std::to_string(c.pairs) + ", moist gaps " +
                     std::to_string(c.moist_gaps) + ", floor " + std::to_string(c.floor) +
                     ", cylinder " + std::to_string(c.cylinder);
  for (std::size_t b = 0; b < c.body.size(); ++b)
    text += ", " + scene.bodies[b].name + " " + std::to_string(c.body[b]);
  return text;
}

// A coefficient of one law, changed by a relative amount: what the golden test must catch.
// 1e-6 for the coefficients that scale forces; the exponential law's cutoff S_cr changes no
// force unless a gap crosses it, so it moves by 5 %.
struct Perturbation {
  Law law;
  const char* coefficient;
  double relative;
  void (*apply)(Configuration&, double relative);
};

inline std::vector<Perturbation> perturbations() {
  return {
      {Law::kDry, "granite Young's modulus (Hertz k_n, Mindlin k_t)", 1e-6,
       [](Configuration& c, double e) { c.scene.materials[0].youngs_modulus_Pa *= 1.0 + e; }},
      {Law::kDry, "damping alpha (eta_n, eta_t)", 1e-6,
       [](Configuration& c, double e) { c.scene.damping_alpha *= 1.0 + e; }},
      {Law::kDry, "particle friction", 1e-6,
       [](Configuration& c, double e) { c.scene.particle_friction *= 1.0 + e; }},
      {Law::kDry, "wall friction", 1e-6,
       [](Configuration& c, double e) { c.scene.wall_friction *= 1.0 + e; }},
      {Law::kExponential, "exponential F_max", 1e-6,
       [](Configuration& c, double e) { c.laws.exponential.max_force_N *= 1.0 + e; }},
      {Law::kExponential, "exponential S_cr", 0.05,
       [](Configuration& c, double e) {
         c.laws.exponential.critical_half_separation_m *= 1.0 + e;
       }},
      {Law::kSuction, "suction tau", 1e-6,
       [](Configuration& c, double e) { c.laws.suction_Pa *= 1.0 + e; }},
      {Law::kLiquidBridge, "liquid-bridge surface tension", 1e-6,
       [](Configuration& c, double e) { c.laws.bridge_surface_tension_N_per_m *= 1.0 + e; }},
      {Law::kLiquidBridge, "liquid-bridge volume", 1e-6,
       [](Configuration& c, double e) { c.laws.bridge_volume_m3 *= 1.0 + e; }},
  };
}

}  // namespace wetbase::golden
