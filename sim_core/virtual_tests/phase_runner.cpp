#include "sim_core/virtual_tests/phase_runner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "sim_core/virtual_tests/measure.hpp"
#include "sim_core/virtual_tests/vtk.hpp"

namespace wetbase::sim::detail {

namespace {

BodyDef parked_disc(const std::string& name, double radius_m, double thickness_m, double mass_kg,
                    std::uint32_t material) {
  BodyDef b;
  b.name = name;
  b.shape = BodyShape::kDisc;
  b.outer_radius_m = radius_m;
  b.thickness_m = thickness_m;
  b.mass_kg = mass_kg;
  b.material = material;
  b.reference_z_m = kParkedHeightM;
  b.held = true;
  return b;
}

BodyDef parked_cone(double mass_kg) {
  BodyDef cone;
  cone.name = "cone";
  cone.shape = BodyShape::kConeRod;
  cone.mass_kg = mass_kg;
  cone.material = kSteelMaterial;
  cone.reference_z_m = kParkedHeightM;
  cone.held = true;
  return cone;
}

const BodyState& body(const World& w, int b) {
  return w.state().bodies[static_cast<std::size_t>(b)];
}

}  // namespace

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

SceneDef procedure_scene(const ProcedureDef& def, bool dry) {
  const SpecimenDef& sp = def.specimen;
  SceneDef scene = def.laws;
  scene.seed = sp.seed;
  scene.container = ContainerDef{};
  scene.container.cylinder_radius_m = sp.cylinder_radius_m;
  scene.bodies.clear();
  GenerateDef gen;
  gen.classes = sp.mixture;
  gen.count = sp.particle_count;
  gen.cylinder_radius_m = sp.cylinder_radius_m;
  gen.solid_fraction = sp.start_solid_fraction;
  std::mt19937_64 rng(sp.seed);
  scene.particles = generate_in_cylinder(gen, rng).particles;
  const double rim = sp.cylinder_radius_m - kRimClearanceM;
  if (def.kind == TestKind::kLwd) {
    scene.bodies.push_back(parked_disc("lid", rim, def.compaction.thickness_m,
                                       def.compaction.mass_kg, kSteelMaterial));
    scene.bodies.push_back(parked_disc("plate", def.lwd.plate_radius_m, def.lwd.plate_thickness_m,
                                       def.lwd.plate_mass_kg, kSteelMaterial));
  } else {
    // The surcharge stands for 600 mm of loose granite: granite material, that thickness.
    scene.bodies.push_back(parked_disc("surcharge", rim, def.dcp.surcharge_depth_m,
                                       surcharge_mass_kg(def.dcp, sp.cylinder_radius_m),
                                       kGraniteMaterial));
    scene.bodies.push_back(parked_cone(def.dcp.cone_mass_kg));
  }
  if (dry) {
    scene.moisture = NoMoisture{};
    scene.particle_friction = kDefaultParticleFriction;
    scene.wall_friction = kDefaultWallFriction;
  }
  return scene;
}

void park(World& w, std::size_t b) {
  BodyState& s = w.mutable_state().bodies[b];
  s.held = true;
  s.z_m = kParkedHeightM;
  s.velocity_z_m_per_s = 0.0;
}

void release_at(World& w, std::size_t b, double z_m) {
  BodyState& s = w.mutable_state().bodies[b];
  s.held = false;
  s.z_m = z_m;
  s.velocity_z_m_per_s = 0.0;
}

struct PhaseRunner::Timers {
  Clock::time_point wall_start = Clock::now();
  Clock::time_point last_report = wall_start;
  Clock::time_point last_checkpoint = wall_start;
  std::uint64_t steps_at_report = 0;
};

PhaseEnd PhaseRunner::run_phase(World& w, const PhaseSpec& spec, const std::function<void()>& start,
                                const std::function<void()>& model) {
  SettleMonitor monitor(def_.settle, spec.watched_body);
  begin_phase(w, spec, start, monitor);
  if (model)
    model();
  Timers t;
  t.steps_at_report = w.state().step;
  PhaseEnd end = PhaseEnd::kSettled;
  while (!phase_ends(w, spec, monitor, end)) {
    if ((control_.stop_requested && control_.stop_requested->load(std::memory_order_relaxed)) ||
        (control_.stop_at_step > 0 && w.state().step >= control_.stop_at_step)) {
      save_in_phase(w, monitor, t);
      throw Interrupted("interrupted in phase '" + spec.name +
                        "' at t = " + std::to_string(w.time_s()) + " s" +
                        (control_.checkpoint_dir.empty() ? "" : "; checkpoint written"));
    }
    step_once(w, spec);
    after_step(w, spec, monitor, t);
  }
  end_phase(w, spec, end, t);
  return end;
}

void PhaseRunner::begin_phase(World& w, const PhaseSpec& spec, const std::function<void()>& start,
                              SettleMonitor& monitor) {
  PhaseProgress& p = progress_.phase;
  if (p.active && p.name == spec.name) {  // resumed within it
    monitor.restore(p.monitor);
    return;
  }
  if (start)
    start();
  p = PhaseProgress{};
  p.active = true;
  p.name = spec.name;
  p.start_s = w.time_s();
  if (spec.watched_body >= 0)
    p.reference_z_m = p.lowest_z_m = p.lowest_in_loading_z_m = body(w, spec.watched_body).z_m;
}

bool PhaseRunner::phase_ends(const World& w, const PhaseSpec& spec, SettleMonitor& monitor,
                             PhaseEnd& end) {
  const double elapsed = w.time_s() - progress_.phase.start_s;
  if (spec.ends_when_settled && elapsed >= spec.min_s && monitor.sample(w)) {
    end = PhaseEnd::kSettled;
    return true;
  }
  if (elapsed >= spec.cap_s - 0.5 * w.time_step_s()) {
    end = spec.ends_when_settled ? PhaseEnd::kCap : PhaseEnd::kDuration;
    return true;
  }
  return false;
}

void PhaseRunner::step_once(World& w, const PhaseSpec& spec) {
  try {
    w.step();
  } catch (const SimulationError& e) {
    throw SimulationError("phase '" + spec.name + "': " + e.what());
  }
  if (spec.watched_body >= 0) {
    PhaseProgress& p = progress_.phase;
    const double z = body(w, spec.watched_body).z_m;
    p.lowest_z_m = std::min(p.lowest_z_m, z);
    if (w.time_s() - p.start_s <= spec.loading_window_s)
      p.lowest_in_loading_z_m = std::min(p.lowest_in_loading_z_m, z);
  }
}

void PhaseRunner::after_step(World& w, const PhaseSpec& spec, const SettleMonitor& monitor,
                             Timers& t) {
  const std::uint64_t step = w.state().step;
  if (step % history_every_ == 0)
    record_history(w, spec);
  if (control_.vtk_every_steps > 0 && !control_.vtk_dir.empty() &&
      step % control_.vtk_every_steps == 0) {
    write_frame(w);
  }
  if (control_.checkpoint_every_wall_s > 0.0 && (step & 255) == 0 &&
      seconds_since(t.last_checkpoint) >= control_.checkpoint_every_wall_s) {
    save_in_phase(w, monitor, t);  // and the phase goes on
  }
  if (control_.on_progress && (step & 255) == 0) {
    const double since = seconds_since(t.last_report);
    if (since >= 0.5) {
      const PhaseProgress& p = progress_.phase;
      control_.on_progress({spec.name, w.time_s() - p.start_s, spec.cap_s, w.time_s(),
                            w.time_step_s(),
                            static_cast<double>(step - t.steps_at_report) / since});
      t.last_report = Clock::now();
      t.steps_at_report = step;
    }
  }
}

// A checkpoint within the phase (on an interruption, or every checkpoint_every_wall_s): the
// settle monitor and the wall time counted so far go into the progress it saves.
void PhaseRunner::save_in_phase(const World& w, const SettleMonitor& monitor, Timers& t) {
  PhaseProgress& p = progress_.phase;
  p.monitor = monitor.memory();
  p.wall_s += seconds_since(t.wall_start);
  t.wall_start = Clock::now();
  bank_leg_wall_time();
  save(w);
  t.last_checkpoint = Clock::now();
}

void PhaseRunner::end_phase(const World& w, const PhaseSpec& spec, PhaseEnd end, const Timers& t) {
  PhaseProgress& p = progress_.phase;
  p.active = false;
  const PhaseRecord record{spec.name,
                           spec.kind,
                           end,
                           SeriesEnd::kNone,
                           p.start_s,
                           w.time_s() - p.start_s,
                           p.wall_s + seconds_since(t.wall_start)};
  progress_.phases.push_back(record);
  if (control_.on_log) {
    char line[200];
    std::snprintf(line, sizeof line, "%-26s %-9s %8.4f s simulated %8.1f s wall", spec.name.c_str(),
                  phase_end_name(end), record.simulated_s, record.wall_s);
    control_.on_log(line);
  }
}

void PhaseRunner::save(const World& w) {
  if (control_.checkpoint_dir.empty())
    return;
  std::filesystem::create_directories(control_.checkpoint_dir);
  const CheckpointSlot previous = progress_.checkpoint;
  const CheckpointSlot next = next_checkpoint_slot(previous);
  w.save_checkpoint(control_.checkpoint_dir + "/" + checkpoint_file_name(next));
  progress_.checkpoint = next;
  if (!control_.vtk_dir.empty()) {
    std::filesystem::create_directories(control_.vtk_dir);
    write_pvd(control_.vtk_dir + "/run.pvd", progress_.vtk_frames);
  }
  if (control_.save_progress)
    control_.save_progress(progress_);
  if (previous != CheckpointSlot::kNone && previous != next)
    std::filesystem::remove(control_.checkpoint_dir + "/" + checkpoint_file_name(previous));
}

void PhaseRunner::set_history_every(std::uint64_t steps) {
  history_every_ = std::max<std::uint64_t>(1, steps);
}

void PhaseRunner::record_history(const World& w, const PhaseSpec& spec) {
  HistoryRow row;
  row.time_s = w.time_s();
  const auto& s = w.state();
  const BedMeans bed = bed_means(w);
  row.mean_height_m = bed.height_m;
  row.mean_speed_m_per_s = bed.speed_m_per_s;
  const double floor = w.model().scene.container.floor_z_m;
  const BodyState& c = s.bodies[kCompactor];
  const BodyState& ins = s.bodies[kInstrument];
  row.compactor_z_m = c.held && c.z_m >= kParkedHeightM ? NAN : c.z_m - floor;
  row.compactor_velocity_m_per_s = c.velocity_z_m_per_s;
  row.instrument_z_m = ins.held && ins.z_m >= kParkedHeightM ? NAN : ins.z_m - floor;
  row.instrument_velocity_m_per_s = ins.velocity_z_m_per_s;
  row.load_N = ins.load_N + c.load_N;
  row.kinetic_energy_J = w.kinetic_energy_J();
  // Solid fraction below the disc resting on the bed: plate, else lid / surcharge.
  double below = NAN;
  if (def_.kind == TestKind::kLwd && !std::isnan(row.instrument_z_m))
    below = row.instrument_z_m;
  else if (!std::isnan(row.compactor_z_m))
    below = row.compactor_z_m;
  row.solid_fraction = below > 0 ? solid_fraction_below(w, below) : NAN;
  row.phase = spec.name;
  row.phase_kind = spec.kind;
  progress_.history.push_back(row);
}

void PhaseRunner::write_frame(const World& w) {
  char name[64];
  std::snprintf(name, sizeof name, "particles-%010llu.vtu",
                static_cast<unsigned long long>(w.state().step));
  std::filesystem::create_directories(control_.vtk_dir);
  write_vtu(w, control_.vtk_dir + "/" + name);
  // A resumed run rewrites frames after its checkpoint under the same names.
  auto& frames = progress_.vtk_frames;
  while (!frames.empty() && frames.back().time_s >= w.time_s())
    frames.pop_back();
  frames.push_back({w.time_s(), name});
}

}  // namespace wetbase::sim::detail
