#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim_core/material.hpp"
#include "sim_core/moisture.hpp"
#include "sim_core/vec3.hpp"

namespace wetbase::sim {

// Plain definition structs from which a World is created (all SI). Defaults are the report's.

struct ParticleDef {
  Vec3 position_m;
  Vec3 velocity_m_per_s;
  Vec3 angular_velocity_rad_per_s;
  double radius_m = 0.005;
  std::uint32_t material = 0;  // index into SceneDef::materials
};

enum class TangentialHistory { kRotated, kSummed };

// Vertical cylinder (inner surface, axis through (center_x, center_y)) standing on a floor plane.
// Either part can be switched off, e.g. a floor alone for single-sphere tests.
struct ContainerDef {
  bool has_floor = true;
  double floor_z_m = 0.0;
  bool has_cylinder = true;
  double cylinder_radius_m = 0.13;  // report LWD: 260 mm inner diameter
  double center_x_m = 0.0;
  double center_y_m = 0.0;
  std::uint32_t material = 1;  // steel
};

// Load history: piecewise linear in time, zero outside the points. Positive pushes down.
struct LoadPoint {
  double time_s = 0.0;
  double downward_force_N = 0.0;
};

enum class BodyShape : std::uint8_t {
  // Horizontal disc (annulus when inner_radius_m > 0) of given thickness: lid, surcharge, plate.
  // Particles touch its bottom and top faces, its rims and its outer and inner side.
  kDisc,
  // DCP cone-rod: a rod of rod_radius_m above a cone of apex angle cone_apex_angle_deg whose
  // tip is rounded by a sphere of tip_radius_m. Reference height = the cone tip.
  kConeRod,
};

// A rigid body that moves only vertically (1 degree of freedom) under gravity, particle contact
// forces and its load history.
struct BodyDef {
  std::string name;
  BodyShape shape = BodyShape::kDisc;
  double mass_kg = 15.0;
  std::uint32_t material = 1;  // steel
  double center_x_m = 0.0;
  double center_y_m = 0.0;
  double reference_z_m = 0.0;  // disc: bottom face; cone-rod: cone tip
  double velocity_z_m_per_s = 0.0;
  bool held = false;  // held bodies move at their set velocity, whatever the forces
  // Disc geometry.
  double outer_radius_m = 0.1;
  double inner_radius_m = 0.0;
  double thickness_m = 0.02;
  // Cone-rod geometry (report section 4.3: rod 20 mm diameter, 60 degree cone).
  double rod_radius_m = 0.010;
  double rod_length_m = 1.0;  // above the cone base
  double cone_apex_angle_deg = 60.0;
  double tip_radius_m = 0.001;
  // Loading.
  std::vector<LoadPoint> load;
};

// Health checks run every health_check_interval steps.
struct HealthDef {
  std::uint32_t check_interval_steps = 100;
  double max_overlap_fraction = 0.1;  // overlap / smaller radius that stops the run
  double max_speed_m_per_s = 50.0;    // a particle faster than this means blow-up
};

struct SceneDef {
  std::vector<Material> materials{kGranite, kSteel};
  std::vector<ParticleDef> particles;
  ContainerDef container;
  std::vector<BodyDef> bodies;
  MoistureLaw moisture = NoMoisture{};

  Vec3 gravity_m_per_s2{0.0, 0.0, -9.81};
  double particle_friction = kDefaultParticleFriction;
  double wall_friction = kDefaultWallFriction;  // particle-container and particle-body
  double damping_alpha = kDefaultDampingAlpha;
  // Tangential history: rotated into each new contact plane (the PFC memo, eq 2; PFC3D), or
  // summed as a plain vector (DEMP-3D, report 9.5.1), for comparing the two codes.
  TangentialHistory tangential_history = TangentialHistory::kRotated;

  // Time step: 0 = automatic (see stable_time_step). Reported by World::time_step_s().
  double time_step_s = 0.0;
  double time_step_safety = 1.0;  // multiplies the automatic step
  // Largest impact speed the automatic step must resolve (Hertz collision time). 2 m/s covers
  // a drop from the report's tallest suspension (about 0.2 m); raise it for faster impacts.
  double design_impact_speed_m_per_s = 2.0;

  // Verlet skin as a fraction of the smallest particle radius.
  double skin_fraction_of_min_radius = 0.4;
  int threads = 1;
  std::uint64_t seed = 1;
  HealthDef health;
};

}  // namespace wetbase::sim
