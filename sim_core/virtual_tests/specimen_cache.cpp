#include "sim_core/virtual_tests/specimen_cache.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "sim_core/hash.hpp"
#include "sim_core/version.hpp"
#include "sim_core/virtual_tests/phase_runner.hpp"

namespace wetbase::sim {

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
  h.text(std::string(test_name(def.kind)) + " specimen-protocol-1 " + kVersion);
  return h.h;
}

std::string specimen_cache_path(const std::string& cache_dir, std::uint64_t key) {
  char name[64];
  std::snprintf(name, sizeof name, "specimen-%016llx.ckpt", static_cast<unsigned long long>(key));
  return cache_dir + "/" + name;
}

std::optional<PhaseRecord> read_drop_record(const std::string& specimen_path) {
  std::ifstream in(specimen_path + ".phase");
  std::string ended;
  PhaseRecord r;
  in >> ended >> r.start_s >> r.simulated_s;
  const auto end = parse_phase_end(ended);
  if (!in || !end)
    return std::nullopt;
  r.name = "drop";
  r.kind = PhaseKind::kDrop;
  r.ended = *end;
  r.wall_s = 0.0;  // nothing spent on it in this run
  return r;
}

void write_drop_record(const std::string& specimen_path, const PhaseRecord& r) {
  const std::string path = specimen_path + ".phase";
  std::ofstream out(path + ".tmp");
  out.precision(17);
  out << phase_end_name(r.ended) << ' ' << r.start_s << ' ' << r.simulated_s << '\n';
  out.close();
  std::filesystem::rename(path + ".tmp", path);
}

namespace detail {

namespace {

// The cached specimen into the wet world, with the drop's record; false when there is none or
// it is refused (then the drop runs again).
bool load_cached_specimen(const RunControl& control, const std::string& path, World& wet,
                          ProcedureProgress& progress) {
  if (path.empty() || !std::filesystem::exists(path) || !std::filesystem::exists(path + ".phase"))
    return false;
  try {
    wet.load_checkpoint(path);
    const std::optional<PhaseRecord> r = read_drop_record(path);
    if (!r)
      throw std::runtime_error("unreadable phase record " + path + ".phase");
    progress.phases.push_back(*r);
    progress.specimen_from_cache = true;
    progress.specimen_checkpoint = path;
    if (control.on_log)
      control.on_log("drop: reusing the cached dry specimen " + path);
    return true;
  } catch (const std::runtime_error& e) {
    if (control.on_log)
      control.on_log(std::string("cached specimen refused, dropping again: ") + e.what());
    return false;
  }
}

// The settled dry world into the wet one: through the cache, else through a scratch file.
void hand_over(const RunControl& control, const std::string& path, std::uint64_t key,
               const World& dry, World& wet, ProcedureProgress& progress) {
  if (!path.empty()) {
    std::filesystem::create_directories(control.cache_dir);
    dry.save_checkpoint(path);
    write_drop_record(path, progress.phases.back());
    progress.specimen_checkpoint = path;
    wet.load_checkpoint(path);
    return;
  }
  const std::string tmp = control.checkpoint_dir.empty()
                              ? std::filesystem::temp_directory_path().string() +
                                    "/wetbase-specimen-" + std::to_string(key) + ".ckpt"
                              : control.checkpoint_dir + "/specimen.ckpt";
  std::filesystem::create_directories(std::filesystem::path(tmp).parent_path());
  dry.save_checkpoint(tmp);
  wet.load_checkpoint(tmp);
  std::filesystem::remove(tmp);
}

}  // namespace

// The dry specimen: loaded from the cache, or dropped, settled and cached. With resume_drop,
// the drop continues from the run's checkpoint (an interrupted drop of a long run).
void prepare_specimen(const ProcedureDef& def, const RunControl& control, PhaseRunner& runner,
                      World& wet, ProcedureProgress& progress, bool resume_drop) {
  World dry(procedure_scene(def, true));
  const std::uint64_t key = specimen_key(def, dry);
  const std::string path =
      control.cache_dir.empty() ? "" : specimen_cache_path(control.cache_dir, key);
  if (resume_drop) {
    dry.load_checkpoint(control.checkpoint_dir + "/" + checkpoint_file_name(progress.checkpoint));
  } else if (load_cached_specimen(control, path, wet, progress)) {
    return;
  }
  const PhaseSpec drop{
      "drop", PhaseKind::kDrop, def.specimen.drop_cap_s, def.specimen.drop_min_s, true, -1};
  // An interruption saves the dry world and the drop's progress (stage kDrop).
  progress.stage = Stage::kDrop;
  runner.run_phase(dry, drop, nullptr, nullptr);
  hand_over(control, path, key, dry, wet, progress);
}

}  // namespace detail

}  // namespace wetbase::sim
