#include "sim_core/virtual_tests/procedures.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "sim_core/hash.hpp"
#include "sim_core/virtual_tests/measure.hpp"
#include "sim_core/version.hpp"
#include "sim_core/virtual_tests/vtk.hpp"

namespace wetbase::sim {

namespace {

constexpr std::size_t kCompactor = 0;      // lid (LWD) or surcharge (DCP)
constexpr std::size_t kInstrument = 1;     // plate (LWD) or cone-rod (DCP)
constexpr double kParkedHeightM = 10.0;    // far above any bed: a parked body touches nothing
constexpr double kRimClearanceM = 0.5e-3;  // lid / surcharge radius = cylinder radius - this

// Stages, in order. LWD: compaction, lid removal, plate placement, load cycles, done.
// DCP: compaction, cone placement, blows, done.
// The hold comes last before done, so a finished run's progress (saved before the hold
// existed, with stage "done" = today's hold) resumes into it when given a hold_until_s.
enum LwdStage { kLwdCompaction, kLwdLidRemoval, kLwdPlacement, kLwdCycles, kLwdHold, kLwdDone };
enum DcpStage { kDcpCompaction, kDcpPlacement, kDcpBlows, kDcpHold, kDcpDone };
// Before compaction, both tests: the dry drop is running. Its checkpoints hold the dry world,
// whose particles and bodies are the wet world's (procedure_scene), so a resume continues it.
constexpr int kDropStage = -1;

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

void require(bool ok, const std::string& field, const std::string& range, double value) {
  if (!ok) {
    char got[48];
    std::snprintf(got, sizeof got, "%g", value);
    throw std::invalid_argument(field + " must be " + range + " (got " + got + ")");
  }
}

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

// The scene of a procedure: the generated loose particles and both bodies, parked. The dry drop
// and the wet test use the same particles and bodies, so the dry checkpoint loads into both.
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
    scene.bodies.push_back(
        parked_disc("lid", rim, def.compaction.thickness_m, def.compaction.mass_kg, 1));
    scene.bodies.push_back(parked_disc("plate", def.lwd.plate_radius_m, def.lwd.plate_thickness_m,
                                       def.lwd.plate_mass_kg, 1));
  } else {
    // The surcharge stands for 600 mm of loose granite: granite material, that thickness.
    scene.bodies.push_back(parked_disc("surcharge", rim, def.dcp.surcharge_depth_m,
                                       surcharge_mass_kg(def.dcp, sp.cylinder_radius_m), 0));
    BodyDef cone;
    cone.name = "cone";
    cone.shape = BodyShape::kConeRod;
    cone.mass_kg = def.dcp.cone_mass_kg;
    cone.material = 1;
    cone.reference_z_m = kParkedHeightM;
    cone.held = true;
    scene.bodies.push_back(cone);
  }
  if (dry) {
    scene.moisture = NoMoisture{};
    scene.particle_friction = kDefaultParticleFriction;
    scene.wall_friction = kDefaultWallFriction;
  }
  return scene;
}

// Key of the dry specimen: the generated particles (mixture, count, cylinder and seed), the
// container, the bodies it carries, the step, the drop's end rule and the engine version.
std::uint64_t specimen_key(const ProcedureDef& def, const World& w) {
  Fnv1a h;
  for (const ParticleDef& p : w.model().scene.particles) {
    h.bytes(&p.position_m, sizeof p.position_m);
    h.bytes(&p.radius_m, sizeof p.radius_m);
  }
  const double numbers[] = {w.model().scene.container.cylinder_radius_m,
                            w.time_step_s(),
                            def.specimen.drop_cap_s,
                            def.specimen.drop_min_s,
                            def.settle.window_s,
                            def.settle.height_rate_tol_m_per_s,
                            def.settle.speed_rate_tol_m_per_s2,
                            def.laws.damping_alpha,
                            def.laws.time_step_safety,
                            def.laws.design_impact_speed_m_per_s,
                            def.laws.skin_fraction_of_min_radius,
                            def.laws.tangential_history == TangentialHistory::kSummed ? 1.0 : 0.0,
                            def.laws.gravity_m_per_s2.z};
  h.bytes(numbers, sizeof numbers);
  for (const Material& m : def.laws.materials) {
    const double props[] = {m.youngs_modulus_Pa, m.poisson_ratio, m.density_kg_per_m3};
    h.bytes(props, sizeof props);
  }
  const std::string tag =
      std::string(def.kind == TestKind::kLwd ? "lwd" : "dcp") + " specimen-protocol-1 " + kVersion;
  h.text(tag);
  return h.h;
}

struct PhaseSpec {
  std::string name;
  double cap_s = 1.0;
  double min_s = 0.0;
  bool ends_when_settled = true;
  int watched_body = -1;          // must also be at rest; its lowest height is tracked
  double loading_window_s = 0.0;  // ... and its lowest height up to this time into the phase
};

class Runner {
 public:
  Runner(const ProcedureDef& def, const RunControl& control, ProcedureProgress& progress)
      : def_(def), control_(control), progress_(progress) {}

  // Runs (or continues) one phase. `start` changes the state once at the phase's beginning;
  // `model` re-applies what lives in the model (load histories), also after a resume.
  std::string run_phase(World& w, const PhaseSpec& spec, const std::function<void()>& start,
                        const std::function<void()>& model) {
    PhaseProgress& p = progress_.phase;
    SettleMonitor monitor(def_.settle, spec.watched_body);
    if (!p.active || p.name != spec.name) {
      if (start)
        start();
      p = PhaseProgress{};
      p.active = true;
      p.name = spec.name;
      p.start_s = w.time_s();
      if (spec.watched_body >= 0)
        p.reference_z_m = p.lowest_z_m = p.lowest_in_loading_z_m = body(w, spec.watched_body).z_m;
    } else {
      monitor.restore(p.monitor);
    }
    if (model)
      model();
    auto wall_start = Clock::now();
    auto last_report = wall_start;
    auto last_checkpoint = wall_start;
    // A checkpoint within the phase (on an interruption, or every checkpoint_every_wall_s):
    // the settle monitor and the wall time counted so far go into the progress it saves.
    const auto save_in_phase = [&] {
      p.monitor = monitor.memory();
      p.wall_s += seconds_since(wall_start);
      wall_start = Clock::now();
      bank_leg_wall_time();
      save(w);
      last_checkpoint = Clock::now();
    };
    std::uint64_t steps_at_report = w.state().step;
    const double dt = w.time_step_s();
    std::string ended;
    while (true) {
      const double elapsed = w.time_s() - p.start_s;
      if (spec.ends_when_settled && elapsed >= spec.min_s && monitor.sample(w)) {
        ended = "settled";
        break;
      }
      if (elapsed >= spec.cap_s - 0.5 * dt) {
        ended = spec.ends_when_settled ? "cap" : "duration";
        break;
      }
      if ((control_.stop_requested && control_.stop_requested->load(std::memory_order_relaxed)) ||
          (control_.stop_at_step > 0 && w.state().step >= control_.stop_at_step)) {
        save_in_phase();
        throw Interrupted("interrupted in phase '" + spec.name +
                          "' at t = " + std::to_string(w.time_s()) + " s" +
                          (control_.checkpoint_dir.empty() ? "" : "; checkpoint written"));
      }
      try {
        w.step();
      } catch (const SimulationError& e) {
        throw SimulationError("phase '" + spec.name + "': " + e.what());
      }
      if (spec.watched_body >= 0) {
        const double z = body(w, spec.watched_body).z_m;
        p.lowest_z_m = std::min(p.lowest_z_m, z);
        if (w.time_s() - p.start_s <= spec.loading_window_s)
          p.lowest_in_loading_z_m = std::min(p.lowest_in_loading_z_m, z);
      }
      const std::uint64_t step = w.state().step;
      if (step % history_every_ == 0)
        record_history(w, spec.name);
      if (control_.vtk_every_steps > 0 && !control_.vtk_dir.empty() &&
          step % control_.vtk_every_steps == 0) {
        write_frame(w);
      }
      if (control_.checkpoint_every_wall_s > 0.0 && (step & 255) == 0 &&
          seconds_since(last_checkpoint) >= control_.checkpoint_every_wall_s) {
        save_in_phase();  // and the phase goes on
      }
      if (control_.on_progress && (step & 255) == 0) {
        const double since = std::chrono::duration<double>(Clock::now() - last_report).count();
        if (since >= 0.5) {
          control_.on_progress({spec.name, w.time_s() - p.start_s, spec.cap_s, w.time_s(), dt,
                                static_cast<double>(step - steps_at_report) / since});
          last_report = Clock::now();
          steps_at_report = step;
        }
      }
    }
    p.active = false;
    const PhaseRecord record{spec.name, ended, p.start_s, w.time_s() - p.start_s,
                             p.wall_s + seconds_since(wall_start)};
    progress_.phases.push_back(record);
    if (control_.on_log) {
      char line[200];
      std::snprintf(line, sizeof line, "%-26s %-9s %8.4f s simulated %8.1f s wall",
                    spec.name.c_str(), ended.c_str(), record.simulated_s, record.wall_s);
      control_.on_log(line);
    }
    return ended;
  }

  // Boundary checkpoint: world state, then the progress naming it (two generations, so a crash
  // between the two writes leaves the previous pair intact).
  void save(const World& w) {
    if (control_.checkpoint_dir.empty())
      return;
    std::filesystem::create_directories(control_.checkpoint_dir);
    const std::string name =
        progress_.checkpoint_file == "state-a.ckpt" ? "state-b.ckpt" : "state-a.ckpt";
    w.save_checkpoint(control_.checkpoint_dir + "/" + name);
    const std::string previous = progress_.checkpoint_file;
    progress_.checkpoint_file = name;
    if (!control_.vtk_dir.empty()) {
      std::filesystem::create_directories(control_.vtk_dir);
      write_pvd(control_.vtk_dir + "/run.pvd", progress_.vtk_frames);
    }
    if (control_.save_progress)
      control_.save_progress(progress_);
    if (!previous.empty() && previous != name)
      std::filesystem::remove(control_.checkpoint_dir + "/" + previous);
  }

  // Adds this call of run_procedure's wall time to the progress, once, as it ends or is
  // interrupted, so that a resumed run reports the sum of its legs.
  void add_leg_wall_time() { progress_.wall_s += seconds_since(leg_start_); }
  // The same where the leg may go on (a checkpoint within a phase): counted once, from here on.
  void bank_leg_wall_time() {
    add_leg_wall_time();
    leg_start_ = Clock::now();
  }

  void set_history_every(std::uint64_t steps) {
    history_every_ = std::max<std::uint64_t>(1, steps);
  }

  void record_history(const World& w, const std::string& phase) {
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
    row.phase = phase;
    progress_.history.push_back(row);
  }

 private:
  static const BodyState& body(const World& w, int b) {
    return w.state().bodies[static_cast<std::size_t>(b)];
  }
  void write_frame(const World& w) {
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

  const ProcedureDef& def_;
  const RunControl& control_;
  ProcedureProgress& progress_;
  std::uint64_t history_every_ = 1;
  Clock::time_point leg_start_ = Clock::now();  // this call of run_procedure, or its last banking
};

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

// The dry specimen: loaded from the cache, or dropped, settled and cached. With resume_drop,
// the drop continues from the run's checkpoint (an interrupted drop of a long run).
void prepare_specimen(const ProcedureDef& def, const RunControl& control, Runner& runner,
                      World& wet, ProcedureProgress& progress, bool resume_drop) {
  World dry(procedure_scene(def, true));
  const std::uint64_t key = specimen_key(def, dry);
  char name[64];
  std::snprintf(name, sizeof name, "specimen-%016llx.ckpt", static_cast<unsigned long long>(key));
  const std::string path = control.cache_dir.empty() ? "" : control.cache_dir + "/" + name;
  const std::string record_path = path + ".phase";
  if (resume_drop) {
    dry.load_checkpoint(control.checkpoint_dir + "/" + progress.checkpoint_file);
  } else if (!path.empty() && std::filesystem::exists(path) &&
             std::filesystem::exists(record_path)) {
    try {
      wet.load_checkpoint(path);
      std::ifstream in(record_path);
      PhaseRecord r;
      in >> r.ended >> r.start_s >> r.simulated_s;
      if (!in)
        throw std::runtime_error("unreadable phase record " + record_path);
      r.name = "drop";
      r.wall_s = 0.0;  // nothing spent on it in this run
      progress.phases.push_back(r);
      progress.specimen_from_cache = true;
      progress.specimen_checkpoint = path;
      if (control.on_log)
        control.on_log("drop: reusing the cached dry specimen " + path);
      return;
    } catch (const std::runtime_error& e) {
      if (control.on_log)
        control.on_log(std::string("cached specimen refused, dropping again: ") + e.what());
    }
  }
  PhaseSpec drop{"drop", def.specimen.drop_cap_s, def.specimen.drop_min_s, true, -1};
  // An interruption saves the dry world and the drop's progress (stage kDropStage).
  progress.stage = kDropStage;
  runner.run_phase(dry, drop, nullptr, nullptr);
  if (!path.empty()) {
    std::filesystem::create_directories(control.cache_dir);
    dry.save_checkpoint(path);
    const PhaseRecord& r = progress.phases.back();
    std::ofstream out(record_path + ".tmp");
    out.precision(17);
    out << r.ended << ' ' << r.start_s << ' ' << r.simulated_s << '\n';
    out.close();
    std::filesystem::rename(record_path + ".tmp", record_path);
    progress.specimen_checkpoint = path;
    wet.load_checkpoint(path);
  } else {
    const std::string tmp = control.checkpoint_dir.empty()
                                ? std::filesystem::temp_directory_path().string() +
                                      "/wetbase-specimen-" + std::to_string(key) + ".ckpt"
                                : control.checkpoint_dir + "/specimen.ckpt";
    std::filesystem::create_directories(std::filesystem::path(tmp).parent_path());
    dry.save_checkpoint(tmp);
    wet.load_checkpoint(tmp);
    std::filesystem::remove(tmp);
  }
}

// Compaction impacts; returns when done (the stage counter advances as they finish).
void compact(const ProcedureDef& def, Runner& runner, World& w, ProcedureProgress& progress) {
  const CompactionDef& c = def.compaction;
  const double floor = w.model().scene.container.floor_z_m;
  while (progress.counter < c.max_impacts) {
    const int k = progress.counter + 1;
    PhaseSpec spec{"compaction impact " + std::to_string(k), c.impact_cap_s, c.impact_min_s,
                   c.impact_ends_when_settled, static_cast<int>(kCompactor)};
    runner.run_phase(
        w, spec, [&] { release_at(w, kCompactor, highest_top_m(w, 0.0) + c.lift_height_m); },
        nullptr);
    const double height = w.state().bodies[kCompactor].z_m - floor;
    progress.compaction_solid_fractions.push_back(solid_fraction_below(w, height));
    progress.compacted_fill_height_m = height;
    progress.compacted_solid_fraction = progress.compaction_solid_fractions.back();
    ++progress.counter;
    const auto& phi = progress.compaction_solid_fractions;
    const bool steady = phi.size() >= 2 && progress.counter >= c.min_impacts &&
                        std::abs(phi.back() - phi[phi.size() - 2]) < c.solid_fraction_tolerance;
    if (steady) {
      progress.phases.back().ended += ", compaction converged";
      break;
    }
    runner.save(w);
  }
}

double mean_of_last(const std::vector<double>& v, std::size_t n) {
  n = std::min(n, v.size());
  double sum = 0.0;
  for (std::size_t k = v.size() - n; k < v.size(); ++k)
    sum += v[k];
  return n ? sum / static_cast<double>(n) : 0.0;
}

// Delta of eq 3 from per-cycle values (seating first): the mean of the last 3 measured cycles.
double mean_of_measured_cycles(const std::vector<double>& per_cycle, int seating_cycles) {
  const std::size_t seating =
      std::min(per_cycle.size(), static_cast<std::size_t>(std::max(0, seating_cycles)));
  return mean_of_last({per_cycle.begin() + static_cast<std::ptrdiff_t>(seating), per_cycle.end()},
                      3);
}

}  // namespace

bool is_hold_phase(const std::string& phase_name) {
  return phase_name.starts_with("hold ");
}

std::optional<PresetFigures> preset_figures(TestKind kind, const std::string& preset) {
  // Copied, rounded, from the committed study outputs named in `source`;
  // tests/service/test_preset_figures.cpp recomputes every number from those files.
  const bool lwd = kind == TestKind::kLwd;
  PresetFigures f;
  f.quantity = lwd ? "deflection_um" : "dpi_mm_per_blow";
  if (preset == "quick") {
    f.seeds = 5;
    f.source = std::string("bench/results/accuracy-quick/accuracy-") + (lwd ? "lwd" : "dcp") +
               "-settle.json (seed spread, settle), accuracy-" + (lwd ? "lwd" : "dcp") +
               "-step.json (step); 2026-12-14";
    if (lwd) {
      f.mean = 192.0;
      f.seed_sd_percent = 17.0;
      f.step_error_percent = -16.8;
      f.step_error_standard_errors = 1.1;
      f.settle_error_percent = -5.5;
      f.settle_error_standard_errors = 0.6;
      f.wall_s_min = 15.8;
      f.wall_s_max = 17.8;
    } else {
      f.mean = 2.39;
      f.seed_sd_percent = 108.0;
      f.step_error_percent = 20.1;
      f.step_error_standard_errors = 0.2;
      f.settle_error_percent = 30.8;
      f.settle_error_standard_errors = 0.5;
      f.wall_s_min = 21.3;
      f.wall_s_max = 32.4;
    }
    return f;
  }
  if (preset == "standard") {
    f.seeds = 5;
    f.mean = lwd ? 314.7 : 6.04;
    f.seed_sd_percent = lwd ? 1.6 : 25.5;
    f.wall_s_min = lwd ? 221.7 : 111.2;
    f.wall_s_max = lwd ? 280.8 : 158.3;
    // Step and settle errors: the ladders at this size, 2 seeds per setting.
    f.step_error_percent = lwd ? 0.4 : 12.5;
    f.step_error_standard_errors = lwd ? 0.1 : 0.8;
    f.settle_error_percent = lwd ? 1.8 : 14.0;
    f.settle_error_standard_errors = lwd ? 1.1 : 0.9;
    const std::string test = lwd ? "lwd" : "dcp";
    f.source = "bench/results/preset-spread/standard-" + test +
               ".jsonl (seed spread, wall; bench/preset-spread.sh), "
               "bench/results/accuracy-standard/accuracy-" +
               test + "-step.json and -settle.json (step, settle; 2 seeds per setting); 2026-12-14";
    return f;
  }
  if (preset == "report") {
    // Seeds 1-3 of each.
    f.seeds = 3;
    f.mean = lwd ? 421.7 : 7.94;
    f.seed_sd_percent = lwd ? 6.0 : 20.3;
    f.wall_s_min = lwd ? 10800.9 : 9516.8;
    f.wall_s_max = lwd ? 16829.6 : 27874.3;
    f.source = std::string("bench/results/report/report-") +
               (lwd ? "lwd-dry-s1.json, -s2.json and -s3.json (2026-12-14, 1-2 threads on shared "
                      "machines"
                    : "dcp-dry-s1.json, -s2.json and -s3.json (2026-12-14 and -17, 1-2 threads on "
                      "shared machines; seed 3's wall includes 1 h 51 min stopped with SIGSTOP") +
               "; the protocol's phases); step and settle errors of the whole protocol not "
               "measured at this size" +
               (lwd ? " (load cycles branched from formed specimens, bench/results/report-branch/: "
                      "Delta at 0.5 and 2 us within one cycle's chaotic spread; settle tolerances "
                      "x0.5 and x2 move the next cycle by -0.8 and -2.2 %, Delta by -0.25 and "
                      "-0.70 %, on the 5 % bed)"
                    : " (one blow branched from seed 2's formed specimen, "
                      "bench/results/report-branch/: the penetration at 0.5 and 2 us within the "
                      "blow's chaotic spread, 3.9 %; settle tolerances x2 move the next blow by "
                      "+4.7 %, not resolved)");
    return f;
  }
  return std::nullopt;
}

double surcharge_mass_kg(const DcpDef& dcp, double cylinder_radius_m) {
  return dcp.surcharge_depth_m * dcp.surcharge_solid_fraction * dcp.surcharge_density_kg_per_m3 *
         std::numbers::pi * cylinder_radius_m * cylinder_radius_m;
}

double lwd_modulus_MPa(const LwdDef& lwd, double deflection_um) {
  const double sigma_MPa =
      lwd.pulse.peak_force_N / (std::numbers::pi * lwd.plate_radius_m * lwd.plate_radius_m) / 1e6;
  return 2.0 * lwd.plate_radius_m * sigma_MPa *
         (1.0 - lwd.soil_poisson_ratio * lwd.soil_poisson_ratio) * 1e6 * lwd.plate_rigidity_factor /
         deflection_um;
}

std::vector<LoadPoint> pulse_load(const TriangularPulse& p, double start_s) {
  return {
      {start_s, 0.0}, {start_s + p.rise_s, p.peak_force_N}, {start_s + p.rise_s + p.fall_s, 0.0}};
}

void validate_procedure(const ProcedureDef& def) {
  const SpecimenDef& s = def.specimen;
  require(s.particle_count >= 10 && s.particle_count <= 2000000, "particles", "in [10, 2000000]",
          s.particle_count);
  require(s.cylinder_radius_m > 0 && s.cylinder_radius_m <= 1.0, "cylinder_diameter_mm",
          "in (0, 2000]", 2e3 * s.cylinder_radius_m);
  require(s.start_solid_fraction > 0 && s.start_solid_fraction <= 0.5, "start_solid_fraction",
          "in (0, 0.5]", s.start_solid_fraction);
  require(s.fines_fraction >= 0 && s.fines_fraction < 1, "fines_fraction", "in [0, 1)",
          s.fines_fraction);
  require(s.drop_cap_s > 0 && s.drop_cap_s <= 100, "drop_cap_s", "in (0, 100]", s.drop_cap_s);
  if (const auto& lb = def.liquid_bridge) {
    // The report ran 5-14 %; beyond about 30 % the water no longer forms pendular bridges.
    require(lb->moisture_fraction > 0 && lb->moisture_fraction <= 0.3, "moisture_pct",
            "in (0, 30] % of the dry mass", 100.0 * lb->moisture_fraction);
    require(lb->surface_tension_N_per_m >= 0 && lb->surface_tension_N_per_m <= 1e4,
            "surface_tension_N_per_m", "in [0, 1e4] (gamma* = 7.56)", lb->surface_tension_N_per_m);
    require(lb->contact_angle_rad >= 0 && lb->contact_angle_rad <= 50 * std::numbers::pi / 180,
            "contact_angle_deg", "in [0, 50] (the closed forms the law is checked against)",
            lb->contact_angle_rad * 180 / std::numbers::pi);
  }
  const CompactionDef& c = def.compaction;
  require(c.mass_kg > 0 && std::isfinite(c.mass_kg), "compaction.mass_kg", "> 0", c.mass_kg);
  require(c.lift_height_m >= 0 && c.lift_height_m <= 1, "compaction.lift_height_mm", "in [0, 1000]",
          1e3 * c.lift_height_m);
  require(c.max_impacts >= 1 && c.max_impacts <= 100, "compaction.impacts", "in [1, 100]",
          c.max_impacts);
  require(c.impact_cap_s > 0 && c.impact_cap_s <= 100, "compaction.impact_s", "in (0, 100]",
          c.impact_cap_s);
  require(def.laws.particle_friction >= 0 && def.laws.particle_friction <= 2, "friction",
          "in [0, 2]", def.laws.particle_friction);
  require(def.laws.threads >= 1 && def.laws.threads <= 256, "threads", "in [1, 256]",
          def.laws.threads);
  require(def.laws.materials.size() >= 2, "materials",
          "at least 2 (0: particles, 1: steel of the container and instruments)",
          static_cast<double>(def.laws.materials.size()));
  require(def.history_interval_s > 0, "history_interval_s", "> 0", def.history_interval_s);
  require(def.hold_until_s >= 0 && def.hold_until_s <= 100, "hold_until_s", "in [0, 100] s",
          def.hold_until_s);
  if (def.kind == TestKind::kLwd) {
    const LwdDef& l = def.lwd;
    require(l.plate_radius_m > 0 && l.plate_radius_m < s.cylinder_radius_m, "plate_diameter_mm",
            "in (0, cylinder diameter)", 2e3 * l.plate_radius_m);
    require(l.plate_mass_kg > 0, "plate_mass_kg", "> 0", l.plate_mass_kg);
    require(l.pulse.peak_force_N > 0 && l.pulse.rise_s > 0 && l.pulse.fall_s > 0,
            "lwd.peak_force_kN", "> 0 with rise and fall > 0", l.pulse.peak_force_N / 1e3);
    require(l.seating_cycles >= 0 && l.seating_cycles <= 20, "lwd.seating_cycles", "in [0, 20]",
            l.seating_cycles);
    require(l.min_measured_cycles >= 1 && l.min_measured_cycles <= l.max_measured_cycles,
            "lwd.min_measured_cycles", "in [1, max_measured_cycles]", l.min_measured_cycles);
    require(l.max_measured_cycles <= 100, "lwd.max_measured_cycles", "<= 100",
            l.max_measured_cycles);
  } else {
    const DcpDef& d = def.dcp;
    require(d.cone_mass_kg > 0, "cone_mass_kg", "> 0", d.cone_mass_kg);
    require(d.blows >= 1 && d.blows <= 100, "dcp.blows", "in [1, 100]", d.blows);
    require(d.pulse.peak_force_N > 0 && d.pulse.rise_s > 0 && d.pulse.fall_s > 0,
            "dcp.peak_force_kN", "> 0 with rise and fall > 0", d.pulse.peak_force_N / 1e3);
    require(d.surcharge_depth_m >= 0, "surcharge_depth_mm", ">= 0", 1e3 * d.surcharge_depth_m);
  }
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

ProcedureDef procedure_preset(TestKind kind, const std::string& preset) {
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
  if (preset == "report") {
    // Tables 11 and 12: class5, LWD 14,662 particles in 260 mm, DCP 17,476 in 150 mm; 1 us.
    def.specimen.mixture_name = "class5";
    def.specimen.mixture = class5_mixture();
    def.specimen.particle_count = kind == TestKind::kLwd ? 14662 : 17476;
    def.specimen.cylinder_radius_m = kind == TestKind::kLwd ? 0.13 : 0.075;
    def.laws.time_step_s = 1e-6;
    def.specimen.start_solid_fraction = 0.1;
    def.specimen.fines_fraction = 0.35;  // Table 2: 35 % below 4.75 mm, implicit
  } else if (preset == "quick" || preset == "standard") {
    // A small scene that runs in under two minutes on two cores (docs/validation.md):
    // 20 mm spheres (Table 15's coarsest class, rounded) in Table 17's smallest set-up
    // (130 mm cylinder, 100 mm plate), the LWD stress and plate mass per area of the report,
    // compact loose start, and phases that end when settled.
    def.specimen.mixture_name = "mono20";
    def.specimen.mixture = {{1.0, 0.010, 0.1, 0}};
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
    throw std::invalid_argument("preset: unknown '" + preset +
                                "' (allowed: quick, standard, report)");
  }
  if (preset == "standard") {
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
        (7850.0 * std::numbers::pi * std::pow(def.specimen.cylinder_radius_m, 2));
    def.lwd.plate_thickness_m =
        def.lwd.plate_mass_kg / (7850.0 * std::numbers::pi * std::pow(def.lwd.plate_radius_m, 2));
  } else {
    def.compaction.mass_kg = surcharge_mass_kg(def.dcp, def.specimen.cylinder_radius_m);
    def.compaction.thickness_m = def.dcp.surcharge_depth_m;
  }
  return def;
}

std::optional<HoldSummary> summarize_hold(const std::vector<HistoryRow>& history) {
  std::vector<const HistoryRow*> rows;
  for (const HistoryRow& h : history) {
    if (is_hold_phase(h.phase))
      rows.push_back(&h);
  }
  if (rows.empty())
    return std::nullopt;
  HoldSummary s;
  s.rows = rows.size();
  s.start_s = rows.front()->time_s;
  s.end_s = rows.back()->time_s;
  s.kinetic_energy_start_J = rows.front()->kinetic_energy_J;
  const std::size_t quarter = std::max<std::size_t>(1, rows.size() / 4);
  double first = 0.0, last = 0.0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const HistoryRow& h = *rows[k];
    s.finite = s.finite && std::isfinite(h.kinetic_energy_J) && std::isfinite(h.mean_height_m) &&
               std::isfinite(h.mean_speed_m_per_s) && !std::isinf(h.instrument_z_m);
    s.kinetic_energy_max_J = std::max(s.kinetic_energy_max_J, h.kinetic_energy_J);
    s.largest_mean_speed_m_per_s = std::max(s.largest_mean_speed_m_per_s, h.mean_speed_m_per_s);
    if (k < quarter)
      first += h.kinetic_energy_J;
    if (k >= rows.size() - quarter)
      last += h.kinetic_energy_J;
  }
  s.kinetic_energy_first_quarter_J = first / static_cast<double>(quarter);
  s.kinetic_energy_last_quarter_J = last / static_cast<double>(quarter);
  s.mean_height_change_mm = 1e3 * (rows.back()->mean_height_m - rows.front()->mean_height_m);
  s.instrument_height_change_mm =
      1e3 * (rows.back()->instrument_z_m - rows.front()->instrument_z_m);
  return s;
}

TestResult run_procedure(const ProcedureDef& def, const RunControl& control,
                         const ProcedureProgress* resume) {
  validate_procedure(def);
  ProcedureProgress progress = resume ? *resume : ProcedureProgress{};
  Runner runner(def, control, progress);
  World w(procedure_scene(def, false));
  runner.set_history_every(
      static_cast<std::uint64_t>(std::llround(def.history_interval_s / w.time_step_s())));
  const bool lwd = def.kind == TestKind::kLwd;
  const bool resume_drop = resume && progress.stage == kDropStage;
  if (resume && (control.checkpoint_dir.empty() || progress.checkpoint_file.empty()))
    throw std::invalid_argument("resume: no checkpoint recorded in the progress");
  if (resume && !resume_drop) {
#ifndef WETBASE_DRY_ONLY
    if (def.liquid_bridge) {  // the bridges as sized when moisture went on
      const auto [lo, hi] =
          std::minmax_element(w.model().radius_m.begin(), w.model().radius_m.end());
      w.set_moisture(liquid_bridge_law(def.liquid_bridge->surface_tension_N_per_m,
                                       progress.bridges.bridge_volume_m3,
                                       def.liquid_bridge->contact_angle_rad, *lo, *hi));
    }
#endif
    w.load_checkpoint(control.checkpoint_dir + "/" + progress.checkpoint_file);
  } else {
    prepare_specimen(def, control, runner, w, progress, resume_drop);
#ifndef WETBASE_DRY_ONLY
    if (def.liquid_bridge) {
      w.set_moisture(liquid_bridge_law(*def.liquid_bridge, w.state().position_m, w.model().radius_m,
                                       w.model().mass_kg, progress.bridges));
      if (control.on_log) {
        char line[200];
        std::snprintf(line, sizeof line,
                      "liquid bridges: V_br %.4g mm^3, S_cr %.4g mm, N_b %zu (%d iterations)",
                      1e9 * progress.bridges.bridge_volume_m3,
                      1e3 * progress.bridges.critical_half_separation_m, progress.bridges.bridges,
                      progress.bridges.iterations);
        control.on_log(line);
      }
    }
#endif
    // Moisture and the sweep point's friction act from here on (the wet world's laws); the
    // forces are re-evaluated with them before the first wet step.
    w.refresh_forces();
    progress.phases.push_back(
        {"moisture on (" + def.moisture_model + ")", "instant", w.time_s(), 0.0, 0.0});
    progress.stage = 0;
    progress.counter = 0;
    runner.save(w);
  }

  const double floor = w.model().scene.container.floor_z_m;
  if (progress.stage == 0) {  // compaction, both tests
    compact(def, runner, w, progress);
    progress.stage = 1;
    progress.counter = 0;
    if (lwd)
      park(w, kCompactor);
    runner.save(w);
  }
  if (lwd) {
    const LwdDef& l = def.lwd;
    if (progress.stage == kLwdLidRemoval) {
      runner.run_phase(
          w,
          {"settle after lid removal", def.compaction.settle_after_removal_cap_s, 0.02, true, -1},
          nullptr, nullptr);
      progress.stage = kLwdPlacement;
      runner.save(w);
    }
    if (progress.stage == kLwdPlacement) {
      runner.run_phase(
          w, {"plate placement", l.placement_cap_s, 0.02, true, static_cast<int>(kInstrument)},
          [&] {
            release_at(w, kInstrument, highest_top_m(w, l.plate_radius_m) + l.placement_gap_m);
          },
          nullptr);
      progress.stage = kLwdCycles;
      progress.counter = 0;
      runner.save(w);
    }
    if (progress.stage == kLwdCycles) {
      const double min_s = l.pulse.rise_s + l.pulse.fall_s + def.settle.window_s;
      while (true) {
        const int c = progress.counter;
        const bool seating = c < l.seating_cycles;
        const std::string name =
            (seating ? "seating cycle " + std::to_string(c + 1)
                     : "load cycle " + std::to_string(c + 1 - l.seating_cycles));
        runner.run_phase(
            w,
            {name, l.cycle_cap_s, min_s, l.cycle_ends_when_settled, static_cast<int>(kInstrument),
             l.pulse.rise_s + l.pulse.fall_s + def.settle.window_s},
            nullptr, [&] {
              w.mutable_body_def(kInstrument).load = pulse_load(l.pulse, progress.phase.start_s);
            });
        const BodyState& plate = w.state().bodies[kInstrument];
        // run_phase keeps the reference and lowest height of the finished phase.
        progress.peak_deflections_m.push_back(progress.phase.reference_z_m -
                                              progress.phase.lowest_z_m);
        progress.loading_peak_deflections_m.push_back(progress.phase.reference_z_m -
                                                      progress.phase.lowest_in_loading_z_m);
        progress.permanent_sets_m.push_back(progress.phase.reference_z_m - plate.z_m);
        ++progress.counter;
        const int measured = progress.counter - l.seating_cycles;
        bool done = false;
        if (measured >= l.min_measured_cycles) {
          const auto& d = progress.peak_deflections_m;
          const double change = std::abs(d.back() - d[d.size() - 2]) / d[d.size() - 2];
          if (change < l.peak_change_tolerance) {
            progress.phases.back().ended += ", deflection converged";
            done = true;
          }
        }
        if (measured >= l.max_measured_cycles)
          done = true;
        if (done)
          break;
        runner.save(w);
      }
      progress.stage = kLwdHold;
      runner.save(w);
    }
  } else {
    const DcpDef& d = def.dcp;
    if (progress.stage == kDcpPlacement) {
      runner.run_phase(
          w, {"cone placement", d.placement_cap_s, 0.02, true, static_cast<int>(kInstrument)},
          [&] { release_at(w, kInstrument, w.state().bodies[kCompactor].z_m); }, nullptr);
      progress.initial_penetration_m =
          progress.phase.reference_z_m - w.state().bodies[kInstrument].z_m;
      progress.lowest_tip_above_floor_m = progress.phase.lowest_z_m - floor;
      progress.stage = kDcpBlows;
      progress.counter = 0;
      runner.save(w);
    }
    if (progress.stage == kDcpBlows) {
      while (progress.counter < d.blows) {
        runner.run_phase(
            w,
            {"blow " + std::to_string(progress.counter + 1), d.blow_cap_s,
             std::max(d.blow_min_s, d.pulse.rise_s + d.pulse.fall_s + def.settle.window_s), true,
             static_cast<int>(kInstrument)},
            nullptr, [&] {
              w.mutable_body_def(kInstrument).load = pulse_load(d.pulse, progress.phase.start_s);
            });
        progress.penetrations_m.push_back(progress.phase.reference_z_m -
                                          w.state().bodies[kInstrument].z_m);
        progress.lowest_tip_above_floor_m =
            std::min(progress.lowest_tip_above_floor_m, progress.phase.lowest_z_m - floor);
        ++progress.counter;
        if (progress.counter < d.blows)
          runner.save(w);
      }
      progress.stage = kDcpHold;
      runner.save(w);
    }
  }
  const int hold_stage = lwd ? static_cast<int>(kLwdHold) : static_cast<int>(kDcpHold);
  // A finished run (stage done) given a later hold_until_s continues into the hold as well.
  if (progress.stage >= hold_stage) {
    // Segments end on a checkpoint each, so a killed long run loses at most one. They are
    // counted from the phase records, not progress.counter: a run finished before the hold
    // existed resumes here with its cycle counter.
    const double dt = w.time_step_s();
    while (w.time_s() < def.hold_until_s - 0.5 * dt) {
      const auto done = std::count_if(progress.phases.begin(), progress.phases.end(),
                                      [](const PhaseRecord& r) { return is_hold_phase(r.name); });
      const std::string name = "hold " + std::to_string(done + 1);
      // A resumed segment keeps its start, hence its end.
      const bool resumed = progress.phase.active && progress.phase.name == name;
      const double start_s = resumed ? progress.phase.start_s : w.time_s();
      runner.run_phase(w,
                       {name, std::min(kHoldSegmentS, def.hold_until_s - start_s), 0.0, false,
                        static_cast<int>(kInstrument)},
                       nullptr, nullptr);
      runner.save(w);
    }
    progress.stage = hold_stage + 1;  // done
  }
  runner.add_leg_wall_time();
  runner.save(w);

  TestResult r;
  r.kind = def.kind;
  r.preset = def.preset;
  r.particles = w.particle_count();
  r.dt_s = w.time_step_s();
  r.simulated_s = w.time_s();
  r.wall_s = progress.wall_s;
  r.phases = progress.phases;
  r.seed = def.specimen.seed;
  r.threads = def.laws.threads;
  r.state_hash = w.state_hash();
  r.engine_version = kVersion;
  r.specimen_from_cache = progress.specimen_from_cache;
  if (def.liquid_bridge)
    r.bridges = progress.bridges;
#ifndef WETBASE_DRY_ONLY
  if (const auto* e = std::get_if<ExponentialMoisture>(&w.model().scene.moisture))
    r.exponential_decay_length_m = e->bulk_radius_m;
#endif
  r.hold = summarize_hold(progress.history);
  r.compaction_solid_fractions = progress.compaction_solid_fractions;
  r.solid_fraction = progress.compacted_solid_fraction;
  r.fill_height_mm = 1e3 * progress.compacted_fill_height_m;
  r.gradation = mixture_gradation(def.specimen.mixture, def.specimen.fines_fraction,
                                  def.specimen.fines_passing_fraction);
  if (lwd) {
    for (std::size_t k = 0; k < progress.peak_deflections_m.size(); ++k) {
      r.peak_deflections_um.push_back(1e6 * progress.peak_deflections_m[k]);
      r.permanent_set_um.push_back(1e6 * progress.permanent_sets_m[k]);
    }
    r.deflection_um =
        1e6 * mean_of_measured_cycles(progress.peak_deflections_m, def.lwd.seating_cycles);
    r.modulus_MPa = lwd_modulus_MPa(def.lwd, r.deflection_um);
    for (double d : progress.loading_peak_deflections_m)
      r.loading_peak_deflections_um.push_back(1e6 * d);
    r.loading_deflection_um =
        1e6 * mean_of_measured_cycles(progress.loading_peak_deflections_m, def.lwd.seating_cycles);
    r.loading_modulus_MPa = lwd_modulus_MPa(def.lwd, r.loading_deflection_um);
    const auto last_cycle =
        std::find_if(r.phases.rbegin(), r.phases.rend(),
                     [](const PhaseRecord& p) { return !is_hold_phase(p.name); });
    r.converged =
        last_cycle != r.phases.rend() && last_cycle->ended.find("converged") != std::string::npos;
  } else {
    for (double p : progress.penetrations_m)
      r.penetrations_mm.push_back(1e3 * p);
    r.initial_penetration_mm = 1e3 * progress.initial_penetration_m;
    r.dpi_mm_per_blow = 1e3 * mean_of_last(progress.penetrations_m, progress.penetrations_m.size());
    r.boundary_affected = progress.lowest_tip_above_floor_m <
                          def.dcp.boundary_diameters * 2.0 * w.model().max_radius_m;
  }
  return r;
}

}  // namespace wetbase::sim
